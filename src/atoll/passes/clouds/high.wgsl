// High cloud plane: one plane far above, density from a texture traced toward the key light with
// 8 samples at a fixed texture-space step; premultiplied over the sky (far-plane pixels only).
#include "fullscreen.wgsl"
#include "atmosphere.wgsl"

struct Params {
    height: f32,
    tile: f32,
    step: f32,
    attenuation: f32,
    alpha_saturation: f32,
    sun_mul: f32,
    sky_mul: f32,
    wind_x: f32,
    wind_y: f32,
    horizon_fade: f32,
}

@group(0) @binding(1) var linear_depth: texture_2d<f32>;
@group(0) @binding(2) var density_tex: texture_2d<f32>;
@group(0) @binding(3) var wrap_sampler: sampler;
@group(0) @binding(4) var<uniform> sky: SkyState;
@group(0) @binding(5) var<uniform> params: Params;

fn density(uv: vec2f) -> f32 {
    return textureSampleLevel(density_tex, wrap_sampler, uv, 0.0).r;
}

// CryEngine's DistanceClouds shading: opacity T(uv), 8 taps toward the light, c = 2^-(A sum),
// colour = lerp(sky_mul sky, sun_mul sun, c), alpha = opacity^saturation.
fn cloud(uv: vec2f, to_light: vec2f) -> vec4f {
    let opacity = density(uv);
    var sum = 0.0;
    for (var i = 0; i < 8; i++) {
        sum += density(uv + f32(i) * to_light * params.step);
    }
    let c = exp2(-params.attenuation * sum);
    let color = mix(params.sky_mul * sky.sky_high.rgb, params.sun_mul * sky.key_high.rgb, c);
    let alpha = pow(opacity, params.alpha_saturation);
    return vec4f(color, alpha);
}

@fragment
fn fs_main(in: FullscreenOut) -> @location(0) vec4f {
    let d = textureLoad(linear_depth, vec2u(in.position.xy), 0).r;
    let dir = normalize(in.view_vec);
    if (!is_sky(d) || dir.z <= 1e-3) { return vec4f(0.0); }
    let t = (params.height - frame.cam_pos.z) / dir.z;
    let hit = frame.cam_pos.xy + dir.xy * t;
    let uv = hit / params.tile + vec2f(params.wind_x, params.wind_y) * frame.cam.w / params.tile;
    // The plane's tangent space is the world's x, y: the light's direction projects onto it.
    let k = cloud(uv, sky.key_dir.xy);
    let a = k.a * smoothstep(0.0, params.horizon_fade, dir.z);
    return vec4f(k.rgb * a, a);
}
