// Bright pass at 1/4 size: a 4x4 box of the HDR scene (four bilinear taps, one per 2x2 quad, so
// no pixel is skipped and small highlights do not flicker as they move), exposed, then what
// lies above the threshold, hue kept: c * max(Y - T, 0) / Y. Y is capped first (fireflies).
#include "fullscreen.wgsl"
#include "color.wgsl"
#bindings

fn bright(c_in: vec3f) -> vec3f {
    var c = c_in;
    var y = luminance(c);
    if (!(y < 1e30) || y <= 0.0) { return vec3f(0.0); }   // NaN, Inf or black
    if (y > settings.cap) { c *= settings.cap / y; y = settings.cap; }
    return c * (max(y - settings.threshold, 0.0) / y);
}

// A fragment pass (on lavapipe cheaper than compute with a storage write).
@fragment
fn fs_main(in: FullscreenOut) -> @location(0) vec4f {
    let id = vec2u(in.position.xy);
    let size = scaled_size(textureDimensions(hdr), settings.scale);   // bloom_bright's
    let texel = 1.0 / vec2f(textureDimensions(hdr));
    let uv = (vec2f(id.xy) + 0.5) / vec2f(size);
    let exposure = textureLoad(adapted, vec2u(0u), 0).g * frame.post.x;
    var acc = vec3f(0.0);
    for (var k = 0u; k < 4u; k++) {
        let o = vec2f(f32(k & 1u), f32(k >> 1u)) * 2.0 - 1.0;   // +-1 pixel: the centres of the 2x2 quads
        acc += bright(textureSampleLevel(hdr, lin, uv + o * texel, 0.0).rgb * exposure);
    }
    return vec4f(acc * 0.25, 1.0);
}
