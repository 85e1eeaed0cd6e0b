// Radial blur toward a centre: b = (c - uv)(aspect, 1) attenuated by saturate(a - |b| r a).
struct Params { amount: f32, center_x: f32, center_y: f32, radius: f32, taps: f32 }

@group(0) @binding(1) var<uniform> params: Params;
#include "hdr_filter.wgsl"

@fragment
fn fs_main(in: VOut) -> @location(0) vec4f {
    let size = vec2f(textureDimensions(source));
    let uv = in.position.xy / size;
    let aspect = vec2f(size.x / size.y, 1.0);
    var b = (vec2f(params.center_x, params.center_y) - uv) * aspect;
    b *= clamp(params.amount - length(b) * params.radius * params.amount, 0.0, 1.0);
    let c = textureLoad(source, vec2i(in.position.xy), 0);
    let step = 0.25 * b / aspect;               // taps cover a quarter of b, in uv
    if (length(step * size) < 0.25) { return c; }   // under a quarter pixel: nothing to smear
    let n = max(i32(params.taps), 1);
    var sum = c.rgb;
    for (var i = 1; i <= n; i++) {
        sum += textureSampleLevel(source, lin, uv + step * (f32(i) / f32(n)), 0.0).rgb;
    }
    return vec4f(sum / f32(n + 1), c.a);
}
