// The vertex stage every geometry pass shares (prepass, main, later reflection and shadows):
// identical maths and @invariant positions, so the main pass's depth EQUAL test never flickers.
#include "frame.wgsl"

struct VertexIn {
    @location(0) position: vec3f,
    @location(1) normal: vec3f,
    @location(2) material: vec4f,   // sand, grass, rock weights; w: water
}

struct GeometryOut {
    @invariant @builtin(position) clip: vec4f,
    @location(0) world: vec3f,
    @location(1) normal: vec3f,
    @location(2) material: vec4f,
    @location(3) view_z: f32,       // distance along the camera's forward axis
}

// The vertex's world position: the one place where vertex animation (vegetation wind) belongs,
// so the prepass, the main pass and the shadow maps all move geometry the same way.
fn vertex_world(v: VertexIn) -> vec3f {
    return v.position;
}

fn transform(v: VertexIn) -> GeometryOut {
    var out: GeometryOut;
    let world = vertex_world(v);
    let p = vec4f(world, 1.0);
    out.clip = frame.view_proj * p;
    out.world = world;
    out.normal = v.normal;
    out.material = v.material;
    out.view_z = -(frame.view * p).z;
    return out;
}

// Clip position of a vertex seen from a light (shadow maps): same world position as `transform`.
fn light_clip(v: VertexIn, light_view_proj: mat4x4f) -> vec4f {
    return light_view_proj * vec4f(vertex_world(v), 1.0);
}
