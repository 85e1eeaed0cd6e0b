// Snow accumulation (docs/geometry.md#snow), shared by every pass that shades a surface.
//
// How to use it (terrain, rocks, roofs, plants):
//     #include "snow.wgsl"
//     let albedo = snow_apply(my_albedo, n, world_position);   // n: unit world normal, Z up
// snow_apply whitens the albedo by snow_coverage(n, p, snow_amount()); light it as usual afterwards.
// The amount is frame-wide (`atoll render --snow AMOUNT`, Settings.snow, 0 = none, up to 10) and
// lives in frame.post.y; frame.post.z > 0.5 asks for a frozen sea (snow_frozen_sea below).
//
// Coverage, CE5's DeferredSnow form: top = N.z^(10 / amount), a larger amount reaches steeper
// slopes; c = saturate((top - 0.2 - 0.3 (noise - 0.5)) 10): flat up-facing ground is fully white at
// any amount > 0, vertical and down-facing surfaces get none, and value noise over the world
// position breaks the edge of the snow line into irregular patches (the "frost variation");
// it fades out from 1.2 m down to 0.2 m above sea level (z = 0), CE5's "height fade above water".
#include "frame.wgsl"
#include "noise.wgsl"

const SNOW_ALBEDO = vec3f(0.86, 0.89, 0.94);
const ICE_ALBEDO = vec3f(0.62, 0.72, 0.80);

fn snow_amount() -> f32 {
    return frame.post.y;
}

// 0..1 snow cover of a surface with unit normal n at world position p.
fn snow_coverage(n: vec3f, p: vec3f, amount: f32) -> f32 {
    if (amount <= 0.0) { return 0.0; }
    let top = pow(max(n.z, 0.0), 10.0 / min(amount, 10.0));
    let breakup = fbm2(p.xy * 0.23 + vec2f(p.z * 0.31, 0.0)) - 0.5;
    let above_water = smoothstep(0.2, 1.2, p.z);   // no snow on the sea floor or at the waterline
    return clamp((top - 0.2 - 0.3 * breakup) * 10.0, 0.0, 1.0) * above_water;
}

// The albedo under this frame's snow (unchanged when there is none).
fn snow_apply(albedo: vec3f, n: vec3f, p: vec3f) -> vec3f {
    let c = snow_coverage(n, p, snow_amount());
    let sparkle = 0.96 + 0.04 * value_noise2(p.xy * 9.0);
    return mix(albedo, SNOW_ALBEDO * sparkle, c);
}

fn snow_frozen_sea_on() -> bool {
    return frame.post.z > 0.5;
}

// The sea as ice: a pale, faintly cracked sheet lit by `light` (sun + sky on a flat surface),
// with a little of the water's reflection `color` left on top. Unchanged without the option.
fn snow_frozen_sea(color: vec3f, p: vec3f, light: vec3f) -> vec3f {
    if (!snow_frozen_sea_on()) { return color; }
    let cracks = smoothstep(0.02, 0.06, abs(value_noise2(p.xy * 0.08) - 0.5));
    let ice = mix(ICE_ALBEDO * 0.7, ICE_ALBEDO, cracks) * (0.9 + 0.1 * fbm2(p.xy * 0.02));
    let frost = snow_coverage(vec3f(0.0, 0.0, 1.0), p, snow_amount()) * 0.5;   // snow dusting the ice
    return mix(ice, SNOW_ALBEDO, frost) * light + color * 0.08;
}
