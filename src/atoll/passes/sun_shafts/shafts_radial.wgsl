// One radial pass toward the sun: 8 bilinear taps along uv -> sun, i * step * (sun - uv), weights
// 1 - i/8, out = 2 * sum / 8 (gain 1.125 on a constant mask), times the distance attenuation
// saturate(1 - attenuation * |sun - uv| in screen heights)^2 where `atten_on` (the first pass).
// `r` (and the composite's `c`) are storage buffers, not uniforms: they change every frame (the
// sun's screen position), and lavapipe specialises shaders on the values of small uniform buffers
// that decide branches, keeping a compiled variant per frame (see motion_blur.wgsl).
struct Radial { sun_uv: vec2f, step: f32, attenuation: f32, aspect: f32, atten_on: f32, _a: f32, _b: f32 }
// A full-screen fragment pass into a texture of src's size, not compute: lavapipe writes an
// rgba16float render target faster than a compute shader's textureStore (0.87-0.9 of the time).
#include "hdr_filter.wgsl"
#bindings

@fragment
fn fs_main(in: VOut) -> @location(0) vec4f {
    let size = textureDimensions(src);
    let uv = (vec2f(vec2u(in.position.xy)) + 0.5) / vec2f(size);
    let to_sun = r.sun_uv - uv;
    let dir = to_sun * r.step;
    var acc = vec4f(0.0);
    for (var i = 0; i < 8; i++) {
        acc += textureSampleLevel(src, lin, uv + f32(i) * dir, 0.0) * (1.0 - f32(i) / 8.0);
    }
    // a select, not an if on the uniform: lavapipe compiles (and keeps) a shader variant for the
    // values of uniforms that control flow depends on, a new one every frame here (~0.7 MB a frame)
    let t = saturate(1.0 - r.attenuation * length(to_sun * vec2f(r.aspect, 1.0)));
    let atten = select(1.0, t * t, r.atten_on > 0.5);   // squared: no crease (a visible ring) where it reaches 0
    return acc * (2.0 / 8.0) * atten;
}
