// Point-light cube faces into the unfolded 2D atlas: the geometry's own vertex stage seen through
// one face's view-projection; the fragment stores linear distance / radius as its depth, so the
// shadow mask compares distances (as CryEngine's cube lookups do) with a bias in metres.
// light.position_radius: xyz the light, w its radius (distance 1.0 in the atlas)
#include "light_depth.wgsl"
#bindings

@fragment
fn fs_main(in: LightOut) -> @builtin(frag_depth) f32 {
    return clamp(distance(in.world, light.position_radius.xyz) / light.position_radius.w, 0.0, 1.0);
}
