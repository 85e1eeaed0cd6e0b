// Radial blur toward a centre: b = (c - uv)(aspect, 1) attenuated by saturate(a - |b| r a).
#include "hdr_filter.wgsl"
#bindings

@fragment
fn fs_main(in: VOut) -> @location(0) vec4f {
    let size = vec2f(textureDimensions(source));
    let uv = in.position.xy / size;
    let aspect = vec2f(size.x / size.y, 1.0);
    var b = (vec2f(settings.center_x, settings.center_y) - uv) * aspect;
    b *= clamp(settings.amount - length(b) * settings.radius * settings.amount, 0.0, 1.0);
    let c = textureLoad(source, vec2i(in.position.xy), 0);
    let step = 0.25 * b / aspect;               // taps cover a quarter of b, in uv
    if (length(step * size) < 0.25) { return c; }   // under a quarter pixel: nothing to smear
    let n = max(i32(settings.taps), 1);
    var sum = c.rgb;
    for (var i = 1; i <= n; i++) {
        sum += textureSampleLevel(source, lin, uv + step * (f32(i) / f32(n)), 0.0).rgb;
    }
    return vec4f(sum / f32(n + 1), c.a);
}
