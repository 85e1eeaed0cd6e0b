// The ocean surface: a projected grid on the water plane displaced by the FFT waves, shaded with
// reflection, masked chromatic refraction, Fresnel, sun highlights, absorption and soft shores.
// Writes the HDR colour, linear depth and hardware depth of the water surface.
#include "depth.wgsl"
#include "water.wgsl"
#include "atmosphere.wgsl"
#include "water_optics.wgsl"
#include "snow.wgsl"

struct Ocean {
    under: f32,           // 1: the camera is below the water plane
    first_row: f32,       // the first grid row drawn: placed as row 0 (ocean.py clamped_rows)
    grid_x: f32,          // the grid's vertices across and down this output (ocean.py grid_size)
    grid_y: f32,
}
#bindings

struct OceanOut {
    @builtin(position) clip: vec4f,
    @location(0) world: vec3f,
    @location(1) view_z: f32,
}

struct WaterOut {
    @location(0) color: vec4f,
    @location(1) depth: vec4f,
}

// Projected grid (CE5's low-spec GetGridVertexPos): a screen-space grid vertex unprojected onto
// the plane. P = eye + ray t has linear depth t (ray = eye -> far corner), so t = dz / ray.z.
// Rays that miss (above the horizon) stay on the plane far out along their heading.
fn plane_point(ndc: vec2f) -> vec3f {
    let ray = view_vector(vec2f(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5));
    let dz = WATER_LEVEL - frame.cam_pos.z;
    let t = dz / select(ray.z, 1e-9, abs(ray.z) < 1e-9);
    if (t > 0.0 && t < 0.9) {
        return vec3f(frame.cam_pos.xy + ray.xy * t, WATER_LEVEL);
    }
    return vec3f(frame.cam_pos.xy + ray.xy * 0.9, WATER_LEVEL);
}

@vertex
fn vs_main(@builtin(vertex_index) vi: u32) -> OceanOut {
    let gx = u32(ocean.grid_x);
    var row = vi / gx;
    if (row == u32(ocean.first_row)) {
        row = 0u;   // the rows above it lie on one line per column with it: one strip spans them
    }
    let cell = vec2f(f32(vi % gx), f32(row)) / vec2f(ocean.grid_x - 1.0, ocean.grid_y - 1.0);
    // A margin beyond the screen edges: horizontal wave motion must not uncover them.
    let ndc = vec2f(mix(-1.15, 1.15, cell.x), mix(1.15, -1.3, cell.y));
    var p = plane_point(ndc);
    let dist = length(p - frame.cam_pos.xyz);
    // No displacement at the camera (CE5: a = saturate(0.5 |P - cam|), squared); none far away
    // either, where the grid is too coarse to carry the waves.
    let a = clamp(0.5 * dist, 0.0, 1.0);
    let fade = clamp(1.0 - dist / settings.fade_distance, 0.0, 1.0);
    let d = textureSampleLevel(wave_disp, wrap_s, p.xy / OCEAN_TILE, 0.0).xyz;
    p += d * (settings.waves * a * a * fade);
    var out: OceanOut;
    out.clip = frame.view_proj * vec4f(p, 1.0);
    out.world = p;
    out.view_z = -(frame.view * vec4f(p, 1.0)).z;
    return out;
}

fn wave_normal(world: vec2f, dist: f32) -> vec3f {
    // The FFT tile and a finer copy rotated against it (breaks the tiling, adds detail);
    // flattened with distance where the pixel covers many waves.
    let s0 = textureSampleLevel(wave_slope, wrap_s, world / OCEAN_TILE, 0.0).xy;
    let rot = mat2x2f(0.8, 0.6, -0.6, 0.8);
    let s1 = transpose(rot) * textureSampleLevel(wave_slope, wrap_s, rot * world / (OCEAN_TILE * 0.23) + 0.37, 0.0).xy;
    let fade = clamp(1.0 - dist / settings.fade_distance, 0.0, 1.0);
    let s = (s0 * settings.waves + s1 * settings.detail) * fade;
    return normalize(vec3f(-s, 1.0));
}

fn scene_depth_at(uv: vec2f) -> f32 {
    let size = vec2f(textureDimensions(scene_depth));
    return textureLoad(scene_depth, vec2i(clamp(uv, vec2f(0.0), vec2f(0.9999)) * size), 0).r;
}

// What the water itself scatters toward the eye (deep water colour), lit by sun and sky.
fn inscatter() -> vec3f {
    return vec3f(0.02, 0.055, 0.066) * (frame.sun_color.rgb * max(frame.sun_dir.z, 0.0) + frame.ambient.rgb);
}

@fragment
fn fs_main(in: OceanOut) -> WaterOut {
    let uv = in.clip.xy * frame.screen.zw;
    let eye = frame.cam_pos.xyz;
    let to_eye = eye - in.world;
    let dist = length(to_eye);
    let v = to_eye / dist;
    let under = ocean.under > 0.5;
    var n = wave_normal(in.world.xy, dist);
    let ray_len = length(view_vector(uv));
    let d_water = in.view_z * frame.cam.z;
    var out: WaterOut;
    out.depth = vec4f(d_water, 0.0, 0.0, 1.0);

    if (under) {
        // Seen from below: the world above through the surface (Snell's window), total internal
        // reflection outside it, then the water between the eye and the surface.
        n = -n;
        let c = max(dot(n, v), 0.0);
        let k = 1.0 - 1.333 * 1.333 * (1.0 - c * c);
        let above = textureSampleLevel(refraction, clamp_s, uv + n.xy * settings.refraction_bump, 0.0).rgb;
        var col = inscatter();
        if (k > 0.0) {
            col = mix(above, inscatter(), water_fresnel(sqrt(k), settings.gloss));
        }
        let t = water_transmittance(dist, settings.density);
        out.color = vec4f(col * t + inscatter() * (1.0 - t), 1.0);
        return out;
    }

    // Soft shore: the water fades in over its first metres of thickness along the view ray.
    let d_behind = textureLoad(scene_depth, vec2i(in.clip.xy), 0).r;
    let soft = clamp(settings.soft_shore * (d_behind - d_water) * ray_len, 0.0, 1.0);
    let depth_scale = clamp(1.0 - 0.15 * sqrt(in.view_z), 0.0, 1.0);
    let offset = n.xy * settings.refraction_bump * soft * depth_scale;
    let uvs = refraction_uvs(uv, offset);
    // Refraction mask: a tap whose scene point lies in front of the water (an object nearer
    // than the surface) falls back to the undisplaced position, so it cannot bleed in.
    // Written out per channel, not as a loop over c: only constant indices, nothing left for
    // lavapipe to unroll (an indexed vector it cannot unroll lives in memory).
    let mask = settings.refraction_mask > 0.5;
    let dz_r = scene_depth_at(uvs[0]);
    let dz_g = scene_depth_at(uvs[1]);
    let dz_b = scene_depth_at(uvs[2]);
    let uv_r = select(uvs[0], masked_tap(uv, uvs[0], dz_r, d_water), mask);
    let uv_g = select(uvs[1], masked_tap(uv, uvs[1], dz_g, d_water), mask);
    let uv_b = select(uvs[2], masked_tap(uv, uvs[2], dz_b, d_water), mask);
    // The water's thickness: behind the green tap's scene point unless that lies in front of it.
    let behind = select(d_behind, dz_g, dz_g >= d_water);
    var refr = vec3f(textureSampleLevel(refraction, clamp_s, uv_r, 0.0).r,
                     textureSampleLevel(refraction, clamp_s, uv_g, 0.0).g,
                     textureSampleLevel(refraction, clamp_s, uv_b, 0.0).b);
    // Absorption and scattering along the view path through the water.
    let thickness = max(behind - d_water, 0.0) * ray_len;
    let t = water_transmittance(thickness, settings.density);
    refr = refr * t + inscatter() * (1.0 - t);

    let refl = textureSampleLevel(reflection, clamp_s, uv + n.xy * settings.reflection_bump, 0.0).rgb;
    // Far out the waves fade (wave_normal) and the view grazes the plane: CE5's gloss-limited
    // Fresnel gives way to the flat plane's Schlick term, which reaches 1 at the horizon, so the
    // far sea mirrors the horizon's haze and meets the sky without a step (docs/water.md#horizon).
    // The same within 1.5 degrees of the horizon, however near: there the view grazes every wave.
    let far = max(clamp(dist / settings.fade_distance, 0.0, 1.0), 1.0 - smoothstep(0.0, 0.025, v.z));
    let f = mix(water_fresnel(dot(n, v), settings.gloss), flat_fresnel(v.z), far);
    let l = frame.sun_dir.xyz;
    let m = sky.moon_dir.xyz;
    // Each lobe pair only while its light is up (uniform branches: skipped for the whole draw).
    var sun = vec3f(0.0);
    if (l.z >= 0.0) {
        sun = frame.sun_color.rgb * sun_highlight(n, v, l, settings.gloss);
    }
    if (m.z >= 0.0 && any(sky.moon_light.rgb > vec3f(0.0))) {
        sun += sky.moon_light.rgb * sun_highlight(n, v, m, settings.gloss);
    }
    sun *= settings.specular;
    var water = mix(refr, refl + sun, f * soft);
    // --frozen-sea (shaders/snow.wgsl): an ice sheet lit by sun and sky instead of open water.
    let ice_light = frame.sun_color.rgb * max(l.z, 0.0) + frame.ambient.rgb;
    water = snow_frozen_sea(water, in.world, ice_light);
    out.color = vec4f(water, 1.0);
    return out;
}

// Camera under water: the opaque scene behind the water volume, dimmed by its distance (drawn
// before the surface, which then covers what lies above the water).
@vertex
fn vs_under(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {
    let xy = vec2f(f32((i << 1u) & 2u), f32(i & 2u)) * 2.0 - 1.0;
    return vec4f(xy, 1.0, 1.0);
}

@fragment
fn fs_under(@builtin(position) frag: vec4f) -> WaterOut {
    let uv = frag.xy * frame.screen.zw;
    let d = textureLoad(scene_depth, vec2i(frag.xy), 0).r;
    let t = water_transmittance(d * length(view_vector(uv)), settings.density);
    let scene = textureLoad(refraction, vec2i(frag.xy), 0).rgb;
    var out: WaterOut;
    out.color = vec4f(scene * t + inscatter() * (1.0 - t), 1.0);
    out.depth = vec4f(d, 0.0, 0.0, 1.0);
    return out;
}
