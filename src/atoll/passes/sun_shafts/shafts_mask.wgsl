// Sun-shaft mask at 1/4 size: the report's test "depth equals 1" on four taps of each 4x4 block.
// r: sky brightness (luminance of the tone-mapped sky, what the rays carry), g: sky fraction
// (light passes), b: geometry fraction (light blocked).
#include "color.wgsl"
#include "fullscreen.wgsl"
#bindings

// A fragment pass (on lavapipe cheaper than compute with a storage write).
@fragment
fn fs_main(in: FullscreenOut) -> @location(0) vec4f {
    let id = vec2u(in.position.xy);
    let size = scaled_size(textureDimensions(depth), settings.scale);   // shafts_mask's
    let full = vec2f(textureDimensions(depth));
    let last = vec2i(full) - 1;
    let centre = (vec2f(id.xy) + 0.5) / vec2f(size) * full;
    var bright = 0.0;
    var sky = 0.0;
    for (var k = 0u; k < 4u; k++) {
        let o = vec2f(f32(k & 1u), f32(k >> 1u)) * 2.0 - 1.0;
        let p = clamp(vec2i(floor(centre + o)), vec2i(0), last);
        if (textureLoad(depth, p, 0).r >= 1.0) {
            sky += 0.25;
            bright += 0.25 * luminance(textureLoad(scene, p, 0).rgb);
        }
    }
    return vec4f(bright, sky, 1.0 - sky, 0.0);
}
