// Terrain VSM, step 1: the terrain from the sun over the whole island, writing the depth moments
// (z, z^2) of the nearest surface; z is the light box's clip depth (0 toward the sun, 1 away).
#include "geometry.wgsl"
#include "light_view.wgsl"
#bindings

struct LightOut {
    @builtin(position) clip: vec4f,
    @location(0) depth: f32,
}

@vertex
fn vs_main(v: VertexIn) -> LightOut {
    var out: LightOut;
    out.clip = light_clip(v, light.view_proj);
    out.depth = out.clip.z;   // orthographic: w = 1
    return out;
}

@fragment
fn fs_main(in: LightOut) -> @location(0) vec4f {
    return vec4f(in.depth, in.depth * in.depth, 0.0, 1.0);
}
