// Sky colour helpers for every pass that sees the sky: the normalised phase functions of the
// atmosphere model (scene/atmosphere.py) and sky_dome(dir), a rough fit of the sky from the Frame
// uniforms alone, for shaders that bind no LUT (the objects' environment light). The sky pass and
// the water reflection apply the phases per pixel to the model's LUT (shaders/atmosphere.wgsl
// sky_model) instead: sky_dome's isotropic Mie spreads the sun's haze over the whole dome.
#include "frame.wgsl"

const SKY_PI: f32 = 3.14159265;
const SKY_MIE_G: f32 = 0.76;   // scene/atmosphere.py MIE_G

// Both integrate to 1 over the sphere; c is the cosine between view and light directions.
fn phase_rayleigh(c: f32) -> f32 {
    return 3.0 / (16.0 * SKY_PI) * (1.0 + c * c);
}

fn phase_mie(c: f32, g: f32) -> f32 {
    let g2 = g * g;
    let x = max(1.0 + g2 - 2.0 * g * c, 1e-6);
    return 3.0 / (8.0 * SKY_PI) * (1.0 - g2) * (1.0 + c * c) / ((2.0 + g2) * x * sqrt(x));   // x^1.5
}

// The sky without the sun's disc (what a rough reflector such as the sea sees): the model's
// azimuth-mean zenith and horizon colours, blended with the exponent fitted at 15 degrees
// (sky_zenith.w), plus the Mie aureole around the sun (strength in sky_horizon.w).
fn sky_dome(dir: vec3f) -> vec3f {
    // Below the horizon the haze over the far sea keeps the horizon's colour.
    let up = clamp(dir.z, 1e-4, 1.0);
    let c = mix(frame.sky_horizon.rgb, frame.sky_zenith.rgb, pow(up, frame.sky_zenith.w));
    let mu = dot(dir, frame.sun_dir.xyz);
    let aureole = max(phase_mie(mu, SKY_MIE_G) - 1.0 / (4.0 * SKY_PI), 0.0) * frame.sky_horizon.w;
    return c + frame.sun_color.rgb * aureole * (1.0 - 0.7 * up);
}

// sky_dome plus the sun's disc (angular radius 0.27 degrees), capped to stay in rgba16float.
fn sky_radiance(dir: vec3f) -> vec3f {
    let mu = dot(dir, frame.sun_dir.xyz);
    let disc = smoothstep(0.999987, 0.999990, mu) * min(2.0e4, 1.0 / (0.00465 * 0.00465));
    return sky_dome(dir) + frame.sun_color.rgb * disc;
}
