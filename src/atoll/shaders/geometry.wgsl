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

fn transform(v: VertexIn) -> GeometryOut {
    var out: GeometryOut;
    let p = vec4f(v.position, 1.0);
    out.clip = frame.view_proj * p;
    out.world = v.position;
    out.normal = v.normal;
    out.material = v.material;
    out.view_z = -(frame.view * p).z;
    return out;
}
