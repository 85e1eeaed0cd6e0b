// Point-light cube faces into the unfolded 2D atlas: the geometry's own vertex stage seen through
// one face's view-projection; the fragment stores linear distance / radius as its depth, so the
// shadow mask compares distances (as CryEngine's cube lookups do) with a bias in metres.
#include "geometry.wgsl"

struct LightView {
    view_proj: mat4x4f,
    position_radius: vec4f,   // xyz: the light, w: its radius (distance 1.0 in the atlas)
}

@group(0) @binding(1) var<uniform> light: LightView;

struct LightOut {
    @builtin(position) clip: vec4f,
    @location(0) world: vec3f,
}

@vertex
fn vs_main(v: VertexIn) -> LightOut {
    var out: LightOut;
    out.clip = light_clip(v, light.view_proj);
    out.world = vertex_world(v);
    return out;
}

@fragment
fn fs_main(in: LightOut) -> @builtin(frag_depth) f32 {
    return clamp(distance(in.world, light.position_radius.xyz) / light.position_radius.w, 0.0, 1.0);
}
