// High cloud plane: one plane far above, density from a texture traced toward the key light with
// 8 samples at a fixed texture-space step; premultiplied over the sky (far-plane pixels only).
#include "fullscreen.wgsl"
#include "atmosphere.wgsl"

#bindings

// uv and its screen derivatives (the pixel's footprint on the plane): every tap is prefiltered
// to that footprint by the trilinear mip chain.
fn density(uv: vec2f, dx: vec2f, dy: vec2f) -> f32 {
    return textureSampleGrad(density_tex, wrap_sampler, uv, dx, dy).r;
}

// CryEngine's DistanceClouds shading: opacity T(uv), 8 taps toward the light, c = 2^-(A sum),
// colour = lerp(sky_mul sky, sun_mul sun, c), alpha = opacity^saturation.
fn cloud(uv: vec2f, dx: vec2f, dy: vec2f, to_light: vec2f) -> vec4f {
    let opacity = density(uv, dx, dy);
    var sum = 0.0;
    for (var i = 0; i < 8; i++) {
        sum += density(uv + f32(i) * to_light * settings.step, dx, dy);
    }
    let c = exp2(-settings.attenuation * sum);
    let color = mix(settings.sky_mul * sky.sky_high.rgb, settings.sun_mul * sky.key_high.rgb, c);
    let alpha = pow(opacity, settings.alpha_saturation);
    return vec4f(color, alpha);
}

@fragment
fn fs_main(in: FullscreenOut) -> @location(0) vec4f {
    let d = textureLoad(linear_depth, vec2u(in.position.xy), 0).r;
    let dir = normalize(in.view_vec);
    // uv and its derivatives before any branch (derivatives need uniform control flow); the
    // clamp keeps rays at the horizon finite (their alpha is faded to 0 below).
    let t = (settings.height - frame.cam_pos.z) / max(dir.z, 1e-3);
    let hit = frame.cam_pos.xy + dir.xy * t;
    let uv = hit / settings.tile + vec2f(settings.wind_x, settings.wind_y) * frame.cam.w / settings.tile;
    let dx = dpdx(uv) * settings.prefilter;
    let dy = dpdy(uv) * settings.prefilter;
    if (!is_sky(d) || dir.z <= 1e-3) { return vec4f(0.0); }
    // The plane's tangent space is the world's x, y: the light's direction projects onto it.
    let k = cloud(uv, dx, dy, sky.key_dir.xy);
    let a = k.a * smoothstep(0.0, settings.horizon_fade, dir.z);
    return vec4f(k.rgb * a, a);
}
