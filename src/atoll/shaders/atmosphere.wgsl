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

// Where `dir` falls in the LUT: azimuth across (the sampler repeats it), v = sqrt(elevation /
// 90 deg) down within a block, clamped half a texel inside it so bilinear filtering never mixes
// two blocks (0 sun Rayleigh, 1 sun Mie, 2 moon Rayleigh, 3 moon Mie). Returns (u, v in block 0,
// one block's height in v): block k is at v + k * that.
fn sky_lut_coords(dir: vec3f, size: vec2u) -> vec3f {
    let h = f32(size.y) / 4.0;
    let u = atan2(dir.y, dir.x) / (2.0 * SKY_PI);
    let el = asin(clamp(dir.z, 0.0, 1.0));
    let t = clamp(sqrt(el / (0.5 * SKY_PI)) * h, 0.5, h - 0.5);
    return vec3f(u, t / f32(size.y), 0.25);
}

// The model's sky radiance in `dir` (below the horizon: the horizon's), phases applied here.
// The direction is mapped once for the four blocks (this runs on every fog and sky pixel).
fn sky_model(lut: texture_2d<f32>, samp: sampler, st: SkyState, dir: vec3f, g: f32) -> vec3f {
    let q = sky_lut_coords(dir, textureDimensions(lut));
    let cs = dot(dir, st.sun_dir.xyz);
    let cm = dot(dir, st.moon_dir.xyz);
    let sr = textureSampleLevel(lut, samp, q.xy, 0.0).rgb;
    let sm = textureSampleLevel(lut, samp, q.xy + vec2f(0.0, q.z), 0.0).rgb;
    let mr = textureSampleLevel(lut, samp, q.xy + vec2f(0.0, 2.0 * q.z), 0.0).rgb;
    let mm = textureSampleLevel(lut, samp, q.xy + vec2f(0.0, 3.0 * q.z), 0.0).rgb;
    return sr * phase_rayleigh(cs) + sm * phase_mie(cs, g) + mr * phase_rayleigh(cm) + mm * phase_mie(cm, g);
}

// A table over the upper hemisphere without trigonometry (hemi-octahedral): dir -> the square
// [0, 1]^2, the zenith at the centre and the horizon on the border, scale-invariant in dir (no
// normalize needed). `n` texels a side; the border texels' centres lie on the horizon itself, so
// a horizontal direction reads its own colour, not one half a texel above it.
fn hemi_table_uv(dir: vec3f, n: f32) -> vec2f {
    let p = dir.xy / (abs(dir.x) + abs(dir.y) + max(dir.z, 0.0) + 1e-20);
    let q = vec2f(p.x + p.y, p.x - p.y) * 0.5 + 0.5;
    return (q * (n - 1.0) + 0.5) / n;
}

// The direction at texel `t` of an n x n hemi_table_uv table (unit length).
fn hemi_table_dir(t: vec2u, n: f32) -> vec3f {
    let q = vec2f(t) / (n - 1.0) * 2.0 - 1.0;
    let p = vec2f(q.x + q.y, q.x - q.y) * 0.5;
    return normalize(vec3f(p, max(1.0 - abs(p.x) - abs(p.y), 0.0)));
}

// One texel of a hemi_table_uv table of the model (the sky's and the fog's per-frame tables).
fn sky_table_texel(lut: texture_2d<f32>, samp: sampler, st: SkyState, t: vec2u, n: f32, g: f32) -> vec4f {
    return vec4f(sky_model(lut, samp, st, hemi_table_dir(t, n), g), 1.0);
}

fn hash33(p: vec3f) -> vec3f {
    var q = fract(p * vec3f(0.1031, 0.1030, 0.0973));
    q += dot(q, q.yxz + 33.33);
    return fract((q.xxy + q.yxx) * q.zyx);
}

// Stars that turn with sidereal time (st.stars: world -> celestial), a spot of `px` radians, and
// fade out as the sky brightens (sky_lum: the sky's luminance in that direction).
fn sky_stars(st: SkyState, dir: vec3f, px: f32, sky_lum: f32) -> vec3f {
    // the fade's second factor first: no star shows in a sky this bright (the whole day)
    if (sky_lum >= 1.0 / 60.0) { return vec3f(0.0); }
    let cel = vec3f(dot(st.stars[0].xyz, dir), dot(st.stars[1].xyz, dir), dot(st.stars[2].xyz, dir));
    let density = 180.0;
    let cell = floor(cel * density);
    let h = hash33(cell);
    if (h.x < 0.985) { return vec3f(0.0); }
    let centre = normalize((cell + 0.25 + 0.5 * hash33(cell + 17.0)) / density);
    let a = length(cross(cel, centre));
    let spot = exp(-(a * a) / (px * px * 0.6));
    let mag = pow(h.y, 6.0) * 0.6 + 0.01;
    let tint = mix(vec3f(0.75, 0.85, 1.0), vec3f(1.0, 0.85, 0.65), h.z);
    let through = exp(-0.25 / max(dir.z, 0.03));                   // extinction toward the horizon
    // drowned by a bright sky: a star shows once it outshines the sky around it by a margin, so
    // the brightest come out first in the blue hour and a moonlit sky hides the faint ones
    let fade = clamp(mag / max(sky_lum * 200.0, 1e-6) - 0.5, 0.0, 1.0) * clamp(1.0 - sky_lum * 60.0, 0.0, 1.0);
    return tint * mag * spot * through * fade;
}


// The moon as the reflection sees it (no texture): its disc lit by its phase, and its corona
// C / (1.05 + m k) as the sky pass draws it (passes/sky/sky.wgsl moon()).
fn sky_moon_simple(st: SkyState, dir: vec3f, glow: f32, k_inner: f32, k_outer: f32) -> vec3f {
    let m = st.moon_dir.xyz;
    let cosd = dot(dir, m);
    let gm = 1.0 - cosd;
    var c = st.moon_light.rgb * glow * (1.0 / (1.05 + gm * k_inner) + 0.25 / (1.05 + gm * k_outer));
    let r = sqrt(max(1.0 - cosd * cosd, 0.0)) / max(cosd, 1e-4) / st.moon_disc.w;   // 0..1 across the disc
    let disc = select(0.0, clamp((1.0 - r) * 8.0, 0.0, 1.0), cosd > 0.0);
    c += st.moon_disc.rgb * 0.8 * (st.moon_dir.w + 0.02) * disc;
    return c * smoothstep(-0.02, 0.02, m.z);
}
