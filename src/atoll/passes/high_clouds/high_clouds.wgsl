// High cloud plane: one plane far above, density from a texture traced toward the key light with
// 8 samples at a fixed texture-space step; premultiplied over the sky (far-plane pixels only).
#include "fullscreen.wgsl"
#include "atmosphere.wgsl"
#include "high_cloud.wgsl"

struct SkyStars {
    brightness: f32,   // the sky pass's `stars` setting (0: it drew none)
    mie_g: f32,        // and its Mie g (the sky's luminance the stars faded by)
}
#bindings

@fragment
fn fs_main(in: FullscreenOut) -> @location(0) vec4f {
    let d = textureLoad(linear_depth, vec2u(in.position.xy), 0).r;
    let dir = normalize(in.view_vec);
    // uv and its derivatives before any branch (derivatives need uniform control flow); the
    // clamp keeps rays at the horizon finite (their alpha is faded to 0 below).
    let uv = high_cloud_uv(frame.cam_pos.xyz, dir, settings.height, settings.tile,
                           vec2f(settings.wind_x, settings.wind_y) * frame.cam.w);
    let f = high_cloud_prefilter(dpdx(uv), dpdy(uv), f32(textureDimensions(density_tex).x), settings.prefilter,
                                 settings.prefilter_far);
    let dx = dpdx(uv) * f;
    let dy = dpdy(uv) * f;
    if (!is_sky(d) || dir.z <= 1e-3) { return vec4f(0.0); }
    // CryEngine's DistanceClouds shading: opacity T(uv), 8 taps toward the light, c = 2^-(A sum),
    // colour = lerp(sky_mul sky, sun_mul sun, c), alpha = opacity^saturation. The plane's
    // tangent space is the world's x, y: the light's direction projects onto it.
    let k = high_cloud_trace(density_tex, wrap_sampler, uv, dx, dy, sky.key_dir.xy, settings.step, 8,
                             settings.attenuation);
    let color = mix(settings.sky_mul * sky.sky_high.rgb, settings.sun_mul * sky.key_high.rgb, k.y);
    let fade = smoothstep(0.0, settings.horizon_fade, dir.z);
    let a = pow(k.x, settings.alpha_saturation) * fade;
    var out = vec4f(color * a, a);
    if (stars.brightness > 0.0) {
        // the stars the sky pass drew here (same function, same inputs: its pixel's direction
        // computed as it does), hidden beyond the alpha
        let size = vec2u(frame.screen.xy);
        let sdir = normalize(view_vector(pixel_uv(vec2u(in.position.xy), size)));
        let px = length(frame.far_corners[1].xyz - frame.far_corners[0].xyz) / (frame.cam.y * f32(size.x));
        let lum = dot(sky_model(sky_lut, lut_sampler, sky, sdir, stars.mie_g), vec3f(0.2126, 0.7152, 0.0722));
        let cover = (1.0 - exp(-settings.star_cover * k.x)) * fade;
        out = vec4f(out.rgb - sky_stars(sky, sdir, px, lum) * stars.brightness * max(cover - a, 0.0), a);
    }
    return out;
}
