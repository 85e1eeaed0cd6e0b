// High cloud plane: one plane far above, density from a texture traced toward the key light with
// 8 samples at a fixed texture-space step; premultiplied over the sky (far-plane pixels only).
#include "fullscreen.wgsl"
#include "atmosphere.wgsl"
#include "high_cloud.wgsl"

#bindings

// CryEngine's DistanceClouds shading: opacity T(uv), 8 taps toward the light, c = 2^-(A sum),
// colour = lerp(sky_mul sky, sun_mul sun, c), alpha = opacity^saturation.
fn cloud(uv: vec2f, dx: vec2f, dy: vec2f, to_light: vec2f) -> vec4f {
    let k = high_cloud_trace(density_tex, wrap_sampler, uv, dx, dy, to_light, settings.step, 8, settings.attenuation);
    let color = mix(settings.sky_mul * sky.sky_high.rgb, settings.sun_mul * sky.key_high.rgb, k.y);
    return vec4f(color, pow(k.x, settings.alpha_saturation));
}

@fragment
fn fs_main(in: FullscreenOut) -> @location(0) vec4f {
    let d = textureLoad(linear_depth, vec2u(in.position.xy), 0).r;
    let dir = normalize(in.view_vec);
    // uv and its derivatives before any branch (derivatives need uniform control flow); the
    // clamp keeps rays at the horizon finite (their alpha is faded to 0 below).
    let uv = high_cloud_uv(frame.cam_pos.xyz, dir, settings.height, settings.tile,
                           vec2f(settings.wind_x, settings.wind_y) * frame.cam.w);
    let dx = dpdx(uv) * settings.prefilter;
    let dy = dpdy(uv) * settings.prefilter;
    if (!is_sky(d) || dir.z <= 1e-3) { return vec4f(0.0); }
    // The plane's tangent space is the world's x, y: the light's direction projects onto it.
    let k = cloud(uv, dx, dy, sky.key_dir.xy);
    let a = k.a * smoothstep(0.0, settings.horizon_fade, dir.z);
    return vec4f(k.rgb * a, a);
}
