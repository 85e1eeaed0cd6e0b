// 1/4 -> 1/8 size: one bilinear tap at the corner of four texels averages a 2x2 box.
#include "fullscreen.wgsl"
#bindings

// A fragment pass (on lavapipe cheaper than compute with a storage write).
@fragment
fn fs_main(in: FullscreenOut) -> @location(0) vec4f {
    let id = vec2u(in.position.xy);
    let size = scaled_size(vec2u(frame.screen.xy), settings.scale * 0.5);   // bloom_far's
    let uv = (vec2f(id.xy) + 0.5) / vec2f(size);
    return vec4f(textureSampleLevel(src, lin, uv, 0.0).rgb, 1.0);
}
