// The atmosphere model's state for this frame (scene/atmosphere.py SkyState, packed by
// atmosphere.pack_sky_state) and the LUT lookup that turns the model into radiance.
#include "sky_color.wgsl"

struct SkyState {
    sun_dir: vec4f,      // xyz: toward the sun; w: cos of the sun disc's angular radius
    sun_disc: vec4f,     // rgb: radiance of the sun's disc at sea level (capped for rgba16float)
    moon_dir: vec4f,     // xyz: toward the moon; w: lit fraction of its disc
    moon_disc: vec4f,    // rgb: radiance of the full moon's surface at sea level; w: tan(drawn radius)
    moon_light: vec4f,   // rgb: moonlight E/pi at sea level (night gain applied)
    key_dir: vec4f,      // toward the light that shades clouds (the sun, the moon at night)
    key_high: vec4f,     // rgb: that light at the high cloud plane
    key_low: vec4f,      // rgb: that light at the low clouds
    sky_high: vec4f,     // rgb: sky light at the high cloud plane
    sky_low: vec4f,      // rgb: sky light at the low clouds
    stars: array<vec4f, 3>,  // rows of the world -> celestial rotation
}

// Where `dir` falls in block `block` (0 sun Rayleigh, 1 sun Mie, 2 moon Rayleigh, 3 moon Mie) of
// the LUT: azimuth across (the sampler repeats it), v = sqrt(elevation / 90 deg) down, clamped
// half a texel inside the block so bilinear filtering never mixes two blocks.
fn sky_lut_uv(dir: vec3f, block: f32, size: vec2u) -> vec2f {
    let h = f32(size.y) / 4.0;
    let u = atan2(dir.y, dir.x) / (2.0 * SKY_PI);
    let el = asin(clamp(dir.z, 0.0, 1.0));
    let t = clamp(sqrt(el / (0.5 * SKY_PI)) * h, 0.5, h - 0.5);
    return vec2f(u, (block * h + t) / f32(size.y));
}

// The model's sky radiance in `dir` (below the horizon: the horizon's), phases applied here.
fn sky_model(lut: texture_2d<f32>, samp: sampler, st: SkyState, dir: vec3f, g: f32) -> vec3f {
    let size = textureDimensions(lut);
    let cs = dot(dir, st.sun_dir.xyz);
    let cm = dot(dir, st.moon_dir.xyz);
    let sr = textureSampleLevel(lut, samp, sky_lut_uv(dir, 0.0, size), 0.0).rgb;
    let sm = textureSampleLevel(lut, samp, sky_lut_uv(dir, 1.0, size), 0.0).rgb;
    let mr = textureSampleLevel(lut, samp, sky_lut_uv(dir, 2.0, size), 0.0).rgb;
    let mm = textureSampleLevel(lut, samp, sky_lut_uv(dir, 3.0, size), 0.0).rgb;
    return sr * phase_rayleigh(cs) + sm * phase_mie(cs, g) + mr * phase_rayleigh(cm) + mm * phase_mie(cm, g);
}
