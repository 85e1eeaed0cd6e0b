// Objects seen from a light (sun cascades, point-light cube faces): the same world positions as
// the camera passes; the point-light variant writes distance / radius as its depth.
#include "objects_geometry.wgsl"

struct LightView {
    view_proj: mat4x4f,
    position_radius: vec4f,
}

@group(0) @binding(1) var<uniform> light: LightView;

struct LightOut {
    @builtin(position) clip: vec4f,
    @location(0) world: vec3f,
}

@vertex
fn vs_main(v: ObjectVertex, @builtin(instance_index) i: u32) -> LightOut {
    var out: LightOut;
    out.world = object_world(v, i);
    out.clip = light.view_proj * vec4f(out.world, 1.0);
    return out;
}

@fragment
fn fs_point(in: LightOut) -> @builtin(frag_depth) f32 {
    return clamp(distance(in.world, light.position_radius.xyz) / light.position_radius.w, 0.0, 1.0);
}
