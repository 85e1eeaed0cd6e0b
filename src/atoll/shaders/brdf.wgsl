// Cook-Torrance for metals: Beckmann D, Cook-Torrance geometry G, Schlick F; analytic and through
// the lookup textures of scene/brdf.py (D's exp by (N.H, m), F's power by V.H). Same formulas as
// the numpy version there; the LUT constants below must match it.
const BRDF_PI: f32 = 3.14159265;
const BRDF_M_MIN: f32 = 0.1;

fn beckmann_d(nh: f32, m: f32) -> f32 {
    let nh2 = max(nh * nh, 1e-6);
    return exp(-(1.0 - nh2) / (nh2 * m * m)) / (BRDF_PI * m * m * nh2 * nh2);
}

fn ct_geometry(nh: f32, nv: f32, nl: f32, vh: f32) -> f32 {
    let k = 2.0 * nh / max(vh, 1e-6);
    return min(1.0, min(k * nv, k * nl));
}

fn schlick_f(f0: vec3f, vh: f32) -> vec3f {
    return f0 + (1.0 - f0) * pow(1.0 - clamp(vh, 0.0, 1.0), 5.0);
}

// f = D G F / (4 N.L N.V); multiply by N.L and the light for outgoing radiance.
fn cook_torrance(nl: f32, nv: f32, nh: f32, vh: f32, m: f32, f0: vec3f) -> vec3f {
    let l = max(nl, 1e-4);
    let v = max(nv, 1e-4);
    return beckmann_d(nh, m) * ct_geometry(nh, v, l, vh) * schlick_f(f0, vh) / (4.0 * l * v);
}

// --- the same through the lookup textures (bilinear, texel-centre coordinates)
fn beckmann_d_lut(lut: texture_2d<f32>, samp: sampler, nh: f32, m: f32) -> f32 {
    let size = vec2f(textureDimensions(lut));
    let u = sqrt(clamp(1.0 - nh, 0.0, 1.0));
    let w = sqrt(clamp((m - BRDF_M_MIN) / (1.0 - BRDF_M_MIN), 0.0, 1.0));
    let uv = (vec2f(u, w) * (size - 1.0) + 0.5) / size;
    let e = textureSampleLevel(lut, samp, uv, 0.0).r;
    let nh2 = max(nh * nh, 1e-6);
    return e / (BRDF_PI * m * m * nh2 * nh2);
}

// A 256 x 1 2D texture: WGSL has no textureSampleLevel for 1D textures.
fn schlick_f_lut(lut: texture_2d<f32>, samp: sampler, f0: vec3f, vh: f32) -> vec3f {
    let n = f32(textureDimensions(lut).x);
    let p = textureSampleLevel(lut, samp, vec2f((clamp(vh, 0.0, 1.0) * (n - 1.0) + 0.5) / n, 0.5), 0.0).r;
    return f0 + (1.0 - f0) * p;
}

fn cook_torrance_lut(dl: texture_2d<f32>, fl: texture_2d<f32>, samp: sampler,
                     nl: f32, nv: f32, nh: f32, vh: f32, m: f32, f0: vec3f) -> vec3f {
    let l = max(nl, 1e-4);
    let v = max(nv, 1e-4);
    return beckmann_d_lut(dl, samp, nh, m) * ct_geometry(nh, v, l, vh) * schlick_f_lut(fl, samp, f0, vh) / (4.0 * l * v);
}

// Gloss (specular map alpha) to Beckmann roughness.
fn gloss_to_m(gloss: f32) -> f32 {
    return mix(0.7, 0.12, clamp(gloss, 0.0, 1.0));
}
