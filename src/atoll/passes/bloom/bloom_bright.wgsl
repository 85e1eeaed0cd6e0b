// Bright pass at 1/4 size: a 4x4 box of the HDR scene (four bilinear taps, one per 2x2 quad, so
// no pixel is skipped and small highlights do not flicker as they move), exposed, then what
// lies above the threshold, hue kept: c * max(Y - T, 0) / Y. Y is capped first (fireflies).
#include "frame.wgsl"
#include "color.wgsl"

struct Params { threshold: f32, cap: f32, sigma_near: f32, sigma_far: f32, far_weight: f32 }

@group(0) @binding(1) var<uniform> params: Params;
@group(0) @binding(2) var hdr: texture_2d<f32>;
@group(0) @binding(3) var adapted: texture_2d<f32>;
@group(0) @binding(4) var lin: sampler;
@group(0) @binding(5) var dst: texture_storage_2d<rgba16float, write>;

fn bright(c_in: vec3f) -> vec3f {
    var c = c_in;
    var y = luminance(c);
    if (!(y < 1e30) || y <= 0.0) { return vec3f(0.0); }   // NaN, Inf or black
    if (y > params.cap) { c *= params.cap / y; y = params.cap; }
    return c * (max(y - params.threshold, 0.0) / y);
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(dst);
    if (any(id.xy >= size)) { return; }
    let texel = 1.0 / vec2f(textureDimensions(hdr));
    let uv = (vec2f(id.xy) + 0.5) / vec2f(size);
    let exposure = textureLoad(adapted, vec2u(0u), 0).g * frame.post.x;
    var acc = vec3f(0.0);
    for (var k = 0u; k < 4u; k++) {
        let o = vec2f(f32(k & 1u), f32(k >> 1u)) * 2.0 - 1.0;   // +-1 pixel: the centres of the 2x2 quads
        acc += bright(textureSampleLevel(hdr, lin, uv + o * texel, 0.0).rgb * exposure);
    }
    textureStore(dst, id.xy, vec4f(acc * 0.25, 1.0));
}
