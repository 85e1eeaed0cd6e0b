// Depth-only light views of the terrain and sea: the geometry's own vertex stage (so vertex
// animation moves shadows too), seen through one light view-projection.
#include "geometry.wgsl"
#include "light_view.wgsl"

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
