// Sky at the far plane: where linear depth is 1 the view vector is the sky direction.
// Radiance = the model (LUT x phases, from this frame's sky_view table) + sun disc + moon + corona + stars, under the high clouds' layer.
#include "fullscreen.wgsl"
#include "atmosphere.wgsl"

#bindings

// What can show this frame (SkyPass._shows: the sun's and the moon's discs above the horizon, a
// sky dark enough for stars anywhere): a pipeline per combination, chosen on the CPU. lavapipe runs an `if`'s body
// for every pixel, so the stars' and the moon's maths cost every pixel by day (the sun's by night) unless compiled out.
const SKY_SUN: bool = {{SUN}};
const SKY_MOON: bool = {{MOON}};
const SKY_STARS: bool = {{STARS}};

// Limb-darkened sun disc; `px` is the angular size of a pixel (anti-aliased edge).
fn sun_disc(dir: vec3f, px: f32) -> vec3f {
    let mu = dot(dir, sky.sun_dir.xyz);
    let radius = acos(sky.sun_dir.w);
    // the edge below is 0 from half a pixel outside the disc: skip the acos everywhere else
    if (mu < cos(radius + px)) { return vec3f(0.0); }
    let a = acos(clamp(mu, -1.0, 1.0));
    let edge = clamp((radius - a) / px + 0.5, 0.0, 1.0);
    if (edge <= 0.0) { return vec3f(0.0); }
    let r = min(a / radius, 1.0);
    let limb = 1.0 - 0.6 * (1.0 - sqrt(1.0 - r * r));
    return sky.sun_disc.rgb * limb * edge;
}

// The moon: its texture on a sphere facing us, lit by the sun (Lommel-Seeliger), and its corona.
fn moon(dir: vec3f, px: f32, up_hint: vec3f) -> vec3f {
    let m = sky.moon_dir.xyz;
    // No early return while the moon is down: a branch on these uniforms alone made lavapipe
    // compile a new variant of the shader as the moon moved (test_robust's soak: ~1 a frame).
    let glow_m = 1.0 - dot(dir, m);
    let corona = sky.moon_light.rgb * settings.moon_glow
        * (1.0 / (1.05 + glow_m * settings.glow_inner) + 0.25 / (1.05 + glow_m * settings.glow_outer));
    var c = corona * smoothstep(-0.02, 0.02, m.z);
    let cosd = dot(dir, m);
    if (cosd <= 0.0) { return c; }
    let right = normalize(cross(m, up_hint));
    let up = cross(right, m);
    let t = sky.moon_disc.w;
    let p = vec2f(dot(dir, right), dot(dir, up)) / (cosd * t);   // -1..1 across the disc
    let r2 = dot(p, p);
    let edge = clamp((1.0 - sqrt(r2)) * t / px + 0.5, 0.0, 1.0);
    if (edge <= 0.0) { return c; }
    let z = sqrt(max(1.0 - r2, 0.0));
    let n = p.x * right + p.y * up - z * m;                        // the surface normal, toward us
    let cos_i = max(dot(n, sky.sun_dir.xyz), 0.0);
    let cos_e = z;
    let lit = 2.0 * cos_i / max(cos_i + cos_e, 1e-4);              // Lommel-Seeliger, 1 at full moon
    let tex = textureSampleLevel(moon_tex, lut_sampler, vec2f(0.5 + 0.5 * p.x, 0.5 - 0.5 * p.y), 0.0);
    let albedo = tex.rgb * 2.0;
    c += sky.moon_disc.rgb * albedo * (lit + settings.earthshine) * edge * tex.a * settings.moon;
    return c;
}

// A full-screen fragment pass, not compute: lavapipe stores a render target's rgba16float far
// faster than a compute shader's textureStore (the pass took 0.7-0.85 of the time).
@fragment
fn fs_main(in: FullscreenOut) -> @location(0) vec4f {
    let pix = vec2u(in.position.xy);
    let size = textureDimensions(linear_depth);
    let d = textureLoad(linear_depth, pix, 0).r;
    if (!is_sky(d)) {
        return vec4f(0.0);   // geometry pixels: the main pass shades them
    }
    let dir = normalize(view_vector(pixel_uv(pix, size)));
    // Angular size of a pixel: the far plane's width over its distance, per pixel.
    let px = length(frame.far_corners[1].xyz - frame.far_corners[0].xyz) / (frame.cam.y * f32(size.x));
    var c = textureSampleLevel(sky_view, layer_sampler, hemi_table_uv(dir, f32(textureDimensions(sky_view).x)), 0.0).rgb;
    let lum = luminance_sky(c);
    let above = smoothstep(-0.01, 0.0, dir.z);    // the sea's haze hides what sets below the horizon
    if (SKY_SUN) { c += sun_disc(dir, px) * above; }
    if (SKY_MOON) {
        let up_hint = select(vec3f(0.0, 0.0, 1.0), vec3f(0.0, 1.0, 0.0), abs(sky.moon_dir.z) > 0.999);
        c += moon(dir, px, up_hint) * above;
    }
    // the high clouds over it all (premultiplied); a star behind them shows 1 - max(alpha, cover)
    let uv = (vec2f(pix) + 0.5) / vec2f(size);
    let cloud = textureSampleLevel(cloud_layer, layer_sampler, uv, 0.0);
    let cover = textureSampleLevel(cloud_cover, layer_sampler, uv, 0.0).r;
    var stars = vec3f(0.0);
    if (SKY_STARS) { stars = sky_stars(sky, dir, px, lum) * settings.stars * above; }
    c = c * (1.0 - cloud.a) + cloud.rgb + stars * (1.0 - max(cloud.a, cover));
    return vec4f(c, 0.0);
}

fn luminance_sky(c: vec3f) -> f32 {
    return dot(c, vec3f(0.2126, 0.7152, 0.0722));
}
