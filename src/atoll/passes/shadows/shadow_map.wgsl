// Depth-only light views (sun cascades, terrain VSM, point-light cube faces): the geometry's own
// vertex stage, seen through one light view-projection chosen by a dynamic offset.
#include "geometry.wgsl"

struct LightView {
    view_proj: mat4x4f,
    position_radius: vec4f,   // point lights: xyz position, w radius (unused by the sun)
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
