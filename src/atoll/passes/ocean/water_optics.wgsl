// Water optics shared by the ocean shader and its tests (docs/water.md#ocean, CE5 WaterPS).
const WATER_PI: f32 = 3.14159265;

// F = lerp(0.02, 1, (1 - N.V)^5 / (40 - 39 gloss)): 0.02 looking straight down, ~0.22 grazing at gloss 0.9.
fn water_fresnel(n_dot_v: f32, gloss: f32) -> f32 {
    return mix(0.02, 1.0, pow(1.0 - clamp(n_dot_v, 0.0, 1.0), 5.0) / (40.0 - 39.0 * gloss));
}

// Schlick's Fresnel of flat water (F0 = 0.02) seen at cos(angle) = n_dot_v: 1 at grazing.
fn flat_fresnel(n_dot_v: f32) -> f32 {
    return 0.02 + 0.98 * pow(1.0 - clamp(n_dot_v, 0.0, 1.0), 5.0);
}

// Chromatic refraction (the report's section on the ocean; docs/water.md#ocean): one screen
// offset, scaled per channel R x1.025, G x1.0, B x0.985.
// Columns: the R, G and B sample positions; with a zero offset (flat normal) they coincide.
fn refraction_uvs(uv: vec2f, offset: vec2f) -> mat3x2f {
    return mat3x2f(uv + offset * 1.025, uv + offset, uv + offset * 0.985);
}

// Sun highlight: two Phong lobes on R.L with exponents 4e and e/2 (e = 255 gloss), each
// normalised by e'/(2 pi) + 1/pi, times N.L.
fn sun_highlight(n: vec3f, v: vec3f, l: vec3f, gloss: f32) -> f32 {
    let e = gloss * 255.0;
    let rl = max(dot(reflect(-v, n), l), 0.0);
    let sharp = (4.0 * e / (2.0 * WATER_PI) + 1.0 / WATER_PI) * pow(rl, 4.0 * e);
    let broad = (0.5 * e / (2.0 * WATER_PI) + 1.0 / WATER_PI) * pow(rl, 0.5 * e);
    return (sharp + broad) * max(dot(n, l), 0.0);
}

// Light left after `metres` of water, per channel (red goes first).
fn water_transmittance(metres: f32, density: f32) -> vec3f {
    return exp(-vec3f(0.2, 0.065, 0.05) * density * max(metres, 0.0));
}

// Refraction mask: a tap whose scene point (linear depth d_tap) lies in front of the water
// surface (d_water) belongs to a nearer object; the tap falls back to the undisplaced uv.
fn masked_tap(uv: vec2f, tap: vec2f, d_tap: f32, d_water: f32) -> vec2f {
    return select(tap, uv, d_tap < d_water);
}
