// High cloud plane: one plane far above, density from a texture traced toward the key light with
// 8 samples at a fixed texture-space step, for every direction above the horizon, into a layer
// smaller than the screen that the sky pass lays over its radiance.
#include "fullscreen.wgsl"
#include "atmosphere.wgsl"
#include "high_cloud.wgsl"

#bindings

struct CloudOut {
    @location(0) layer: vec4f,   // premultiplied colour, alpha
    @location(1) cover: f32,     // the share of a star behind it that is hidden
}

@fragment
fn fs_main(in: FullscreenOut) -> CloudOut {
    let dir = normalize(in.view_vec);
    // uv and its derivatives before any branch (derivatives need uniform control flow); the
    // clamp keeps rays at the horizon finite (their alpha is faded to 0 below). A layer pixel
    // spans 1/scale screen pixels: the footprint is reckoned per screen pixel, as if full size.
    let uv = high_cloud_uv(frame.cam_pos.xyz, dir, settings.height, settings.tile,
                           vec2f(settings.wind_x, settings.wind_y) * frame.cam.w);
    let sx = dpdx(uv) * settings.scale;
    let sy = dpdy(uv) * settings.scale;
    let f = high_cloud_prefilter(sx, sy, f32(textureDimensions(density_tex).x), settings.prefilter,
                                 settings.prefilter_far);
    var out: CloudOut;
    out.layer = vec4f(0.0);
    out.cover = 0.0;
    if (dir.z <= 1e-3) { return out; }
    // CryEngine's DistanceClouds shading: opacity T(uv), 8 taps toward the light, c = 2^-(A sum),
    // colour = lerp(sky_mul sky, sun_mul sun, c), alpha = opacity^saturation. The plane's
    // tangent space is the world's x, y: the light's direction projects onto it.
    let k = high_cloud_trace(density_tex, wrap_sampler, uv, sx * f, sy * f, sky.key_dir.xy, settings.step, 8,
                             settings.attenuation);
    let color = mix(settings.sky_mul * sky.sky_high.rgb, settings.sun_mul * sky.key_high.rgb, k.y);
    let fade = smoothstep(0.0, settings.horizon_fade, dir.z);
    let a = pow(k.x, settings.alpha_saturation) * fade;
    out.layer = vec4f(color * a, a);
    out.cover = (1.0 - exp(-settings.star_cover * k.x)) * fade;
    return out;
}
