// Placeholder sky radiance: a zenith-to-horizon gradient with the sun's disc and halo.
// The [sky] issue replaces this with single scattering; callers only see sky_radiance(dir).
#include "frame.wgsl"

// The sky without the sun's disc (what a rough reflector such as the placeholder sea sees).
fn sky_dome(dir: vec3f) -> vec3f {
    // Below the horizon the haze over the far sea keeps the horizon's colour.
    let up = clamp(dir.z, 0.0, 1.0);
    let c = mix(frame.sky_horizon.rgb, frame.sky_zenith.rgb, pow(up, 0.45));
    let mu = dot(dir, frame.sun_dir.xyz);
    return c + frame.sun_color.rgb * pow(max(mu, 0.0), 8.0) * 0.04;
}

fn sky_radiance(dir: vec3f) -> vec3f {
    let c = sky_dome(dir);
    let mu = dot(dir, frame.sun_dir.xyz);
    let halo = pow(max(mu, 0.0), 48.0) * 0.25 + pow(max(mu, 0.0), 6.0) * 0.05;
    let disc = smoothstep(0.99996, 0.99999, mu) * 400.0;   // angular radius about 0.27 deg
    return c + frame.sun_color.rgb * (halo + disc);
}
