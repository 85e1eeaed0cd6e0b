// Stage 1 of the average luminance: each texel of a 64x64 grid sums ln(Y + 1e-6) over its block
// of the HDR scene (every pixel, so the mean is exact), and counts the pixels it took.
#include "color.wgsl"
#include "exposure.wgsl"

#bindings

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let grid = textureDimensions(dst);
    if (any(id.xy >= grid)) { return; }
    let size = textureDimensions(hdr);
    let lo = id.xy * size / grid;               // blocks tile the image without gaps or overlap
    let hi = (id.xy + 1u) * size / grid;
    var sum = 0.0;
    var n = 0.0;
    for (var y = lo.y; y < hi.y; y++) {
        for (var x = lo.x; x < hi.x; x++) {
            let l = luminance(textureLoad(hdr, vec2u(x, y), 0).rgb);
            if (is_finite(l)) {                 // a NaN or Inf pixel is left out, not propagated
                sum += log(max(l, 0.0) + 1e-6);
                n += 1.0;
            }
        }
    }
    textureStore(dst, id.xy, vec4f(sum, n, 0.0, 0.0));
}
