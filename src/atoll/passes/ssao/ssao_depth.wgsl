// SSAO's downscaled linear depth ($ZTargetScaled): each texel the mean of its 2x2 block, so a tap
// on a plane reads the plane's depth at the block centre (no half-pixel bias).
#include "fullscreen.wgsl"
#bindings

@fragment
fn fs_main(in: FullscreenOut) -> @location(0) vec4f {
    let id = vec2u(in.position.xy);
    let full = vec2i(textureDimensions(linear_depth)) - 1;
    let p = vec2i(id.xy) * 2;
    let d = textureLoad(linear_depth, min(p, full), 0).r
          + textureLoad(linear_depth, min(p + vec2i(1, 0), full), 0).r
          + textureLoad(linear_depth, min(p + vec2i(0, 1), full), 0).r
          + textureLoad(linear_depth, min(p + vec2i(1, 1), full), 0).r;
    return vec4f(0.25 * d, 0.0, 0.0, 1.0);
}
