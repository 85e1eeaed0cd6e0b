// The deferred shadow mask: per pixel, the world position from linear depth, then one shadow
// factor per light: R the sun (cascades with blended seams, darkened by the terrain VSM), G, B, A
// the point lights (cube atlas). 1 = lit. Light tables arrive as copies of the shadow passes'
// table textures in storage buffers (256 bytes per table row = 16 vec4s). Not uniforms: lavapipe
// specialises shaders on small uniform buffers that decide branches, and for these tables (filled
// by GPU copies) it kept a new variant every frame, ~0.55 MB a frame (benchmarks/soak.py);
// storage measured no slower here (sync 9.8 vs 10.8 ms at 320x180).
#include "fullscreen.wgsl"
#include "shadow_sampling.wgsl"

#bindings

const CASCADES: i32 = 5;
const SUN_ROW: i32 = 16;     // vec4s per sun table row
const POINT_ROW: i32 = 32;   // vec4s per point table row

fn table_matrix(base: i32, which: u32) -> mat4x4f {
    if (which == 0u) {
        return mat4x4f(sun_table[base], sun_table[base + 1], sun_table[base + 2], sun_table[base + 3]);
    }
    if (which == 1u) {
        return mat4x4f(point_table[base], point_table[base + 1], point_table[base + 2], point_table[base + 3]);
    }
    return mat4x4f(vsm_table[base], vsm_table[base + 1], vsm_table[base + 2], vsm_table[base + 3]);
}

// Cascade k's clip position of P (xyz) and how far out in its box it lies (w: 0 at the centre,
// 1 at the kernel margin, above 1 outside the box or its depth range, or when k is unused).
fn cascade_clip(k: i32, p: vec3f, n: vec3f) -> vec4f {
    let info = sun_table[k * SUN_ROW + 4];
    let res = f32(textureDimensions(sun_maps).x);
    let b = slope_normal_bias(n, frame.sun_dir.xyz, info.y, settings.normal_offset, settings.slope_bias);
    let c = table_matrix(k * SUN_ROW, 0u) * vec4f(p + b.xyz, 1.0);
    let margin = 2.0 * (settings.pcf_radius + 1.5) / res;
    var edge = max(abs(c.x), abs(c.y)) / (1.0 - margin);
    if (info.x < 0.5 || c.z < 0.0 || c.z > 1.0) { edge = 2.0; }
    return vec4f(c.xyz, edge);
}

// The view-depth slice (0..CASCADES-1) that ends beyond view_m, from the table's slice far ends.
fn depth_slice(view_m: f32) -> i32 {
    var k = 0;
    for (var j = 0; j < CASCADES - 1; j++) {
        k += select(0, 1, view_m > sun_table[j * SUN_ROW + 4].w && sun_table[j * SUN_ROW + 4].x > 0.5);
    }
    return k;
}

// The sun through the cascades: the smallest cascade whose box contains P; across the outer
// `blend` of that box the next cascade (after the last: lit) takes over for a growing share of
// pixels, picked by a per-pixel threshold, so the seam dissolves into the PCF noise instead of a
// line. One filtered lookup per pixel whatever the branch: lavapipe runs every branch's texture
// taps, so taps are counted (0 when nothing is looked up) rather than branched around.
// *which = the smallest containing cascade, or -1.
// `terrain`: the terrain VSM's factor; where it is 0 the mask is 0 whatever the cascades say, so
// nothing is looked up there.
fn sun_cascades(p: vec3f, n: vec3f, view_m: f32, rot: vec2f, pixel: vec2u, terrain: f32,
                which: ptr<function, i32>) -> f32 {
    *which = -1;
    var pick = -1;
    var c = vec3f(0.0);
    let threshold = fract(52.9829189 * fract(dot(vec2f(pixel) + vec2f(19.0, 47.0), vec2f(0.06711056, 0.00583715))));
    // Start one cascade before the slice P's view depth lies in: a smaller box than that
    // one hardly ever reaches this far, so the search takes 1-2 box tests instead of up to 5.
    for (var k = max(depth_slice(view_m) - 1, 0); k < CASCADES; k++) {
        let ck = cascade_clip(k, p, n);
        if (ck.w > 1.0) { continue; }
        *which = k;
        pick = k;
        c = ck.xyz;
        let t = clamp((ck.w - (1.0 - settings.blend)) / max(settings.blend, 1e-4), 0.0, 1.0);
        if (t > threshold) {
            pick = -1;           // past the last cascade: lit
            if (k + 1 < CASCADES) {
                let cn = cascade_clip(k + 1, p, n);
                if (cn.w <= 1.0) {
                    pick = k + 1;
                    c = cn.xyz;
                } else {
                    pick = k;    // the next box does not reach here: stay
                }
            }
        }
        break;
    }
    let k = max(pick, 0);
    let info = sun_table[k * SUN_ROW + 4];
    let res = f32(textureDimensions(sun_maps).x);
    let bias_m = settings.receiver_bias * info.y + slope_normal_bias(n, frame.sun_dir.xyz, info.y, 0.0,
        settings.slope_bias).w + settings.sun_bias_per_m * distance(p, frame.cam_pos.xyz);
    // Far cascades cover few pixels per texel: half the taps there.
    let taps = select(0, select(8, 4, f32(k) >= settings.far_cascade), pick >= 0 && terrain > 0.0);
    let lit = pcf_array(sun_maps, shadow_cmp, clip_to_uv(c.xy), k, c.z - bias_m / info.z,
                        vec2f(settings.pcf_radius / res), rot, taps);
    return select(1.0, lit, pick >= 0);
}

fn vsm_moments(uv: vec2f) -> vec2f {
    return {{VSM_TAP}}(uv);
}

// One filtered tap where rg32float filters (float32-filterable), else four loads mixed by hand.
fn vsm_moments_filtered(uv: vec2f) -> vec2f {
    return textureSampleLevel(vsm, vsm_sampler, uv, 0.0).xy;
}

fn vsm_moments_bilinear(uv: vec2f) -> vec2f {
    let size = vec2i(textureDimensions(vsm));
    let x = uv * vec2f(size) - 0.5;
    let i = vec2i(floor(x));
    let t = x - floor(x);
    let a = textureLoad(vsm, clamp(i, vec2i(0), size - 1), 0).xy;
    let b = textureLoad(vsm, clamp(i + vec2i(1, 0), vec2i(0), size - 1), 0).xy;
    let c = textureLoad(vsm, clamp(i + vec2i(0, 1), vec2i(0), size - 1), 0).xy;
    let d = textureLoad(vsm, clamp(i + vec2i(1, 1), vec2i(0), size - 1), 0).xy;
    return mix(mix(a, b, t.x), mix(c, d, t.x), t.y);
}

fn terrain_vsm(p: vec3f) -> f32 {
    let info = vsm_table[4];
    if (info.x < 0.5) { return 1.0; }
    let c = table_matrix(0, 2u) * vec4f(p, 1.0);
    if (max(abs(c.x), abs(c.y)) >= 1.0 || c.z < 0.0 || c.z > 1.0) { return 1.0; }
    let min_var = (info.w / info.z) * (info.w / info.z);
    let bias = settings.vsm_bias_m + settings.vsm_bias_per_m * distance(p, frame.cam_pos.xyz);
    let z = c.z - bias / info.z;
    return vsm_visibility(vsm_moments(clip_to_uv(c.xy)), z, min_var, settings.vsm_bleed);
}

fn point_shadow(l: i32, p: vec3f, n: vec3f, rot: vec2f) -> f32 {
    let base = l * POINT_ROW;
    let info = point_table[base + 25];
    let light = point_table[base + 24];
    let to_p = p - light.xyz;
    let dist = length(to_p);
    let inside = info.x > 0.5 && dist < light.w && dist > 1e-4;
    let face = cube_face(to_p);
    let texel_m = 2.0 * dist / max(info.y, 1.0);     // a face texel's size at this distance
    let q = p + n * (settings.normal_offset * texel_m);
    let lit = cube_atlas_shadow(point_atlas, shadow_cmp, table_matrix(base + 4 * i32(face), 1u), light,
                                info.yw, l, face, q, settings.point_bias_m + settings.point_bias_per_m * dist,
                                settings.pcf_radius, rot,
                                select(0, 8, inside));
    return select(1.0, lit, inside);
}

// The receiver's geometric normal from the depth buffer: per axis the neighbour with the
// smaller depth step, so an edge against the sky or a far wall does not tilt it.
fn depth_normal(px: vec2i, p: vec3f, d: f32, size: vec2u) -> vec3f {
    let s = vec2i(size) - 1;
    let xl = clamp(px - vec2i(1, 0), vec2i(0), s);
    let xr = clamp(px + vec2i(1, 0), vec2i(0), s);
    let yu = clamp(px - vec2i(0, 1), vec2i(0), s);
    let yd = clamp(px + vec2i(0, 1), vec2i(0), s);
    let dl = textureLoad(linear_depth, xl, 0).x;
    let dr = textureLoad(linear_depth, xr, 0).x;
    let du = textureLoad(linear_depth, yu, 0).x;
    let dd = textureLoad(linear_depth, yd, 0).x;
    // The neighbour picked before its position is built: one position per axis (an `if` with a
    // position on each side would build both on lavapipe). p - q is exactly -(q - p).
    let rx = abs(dr - d) < abs(dl - d);
    let ry = abs(dd - d) < abs(du - d);
    let qx = world_position(pixel_uv(vec2u(select(xl, xr, rx)), size), select(dl, dr, rx)) - p;
    let qy = world_position(pixel_uv(vec2u(select(yu, yd, ry)), size), select(du, dd, ry)) - p;
    let dx = select(-qx, qx, rx);
    let dy = select(-qy, qy, ry);
    var n = cross(dy, dx);
    let len = length(n);
    if (len < 1e-12) { return vec3f(0.0, 0.0, 1.0); }
    n = n / len;
    // Face the camera.
    return select(n, -n, dot(n, frame.cam_pos.xyz - p) < 0.0);
}

// A full-screen triangle at the far plane with the depth test GREATER (Fullscreen near_only):
// sky pixels are rejected before this runs and keep the target's clear to 1. lavapipe bins
// fragments into tiles shared over its threads, so both get the same mix of sky and ground
// (the compute version needed its workgroup rows interleaved for that).
@fragment
fn fs_main(in: FullscreenOut) -> @location(0) vec4f {
    let id = vec2u(in.position.xy);
    let size = textureDimensions(linear_depth);
    let d = textureLoad(linear_depth, id.xy, 0).x;
    // without a prepass depth (pass tests on crafted inputs) every pixel runs
    if (is_sky(d)) { return vec4f(1.0); }
    let p = world_position(pixel_uv(id.xy, size), d);
    // The normal costs four more depth loads: only when a normal offset is asked for.
    var n = vec3f(0.0, 0.0, 1.0);
    if (settings.normal_offset + settings.slope_bias > 0.0) {
        n = depth_normal(vec2i(id.xy), p, d, size);
    }
    let rot = pcf_rotation(id.xy);
    var which = -1;
    let terrain = terrain_vsm(p);
    let sun = min(sun_cascades(p, n, d * frame.cam.y, rot, id.xy, terrain, &which), terrain);
    // Lights in table order until the first unused row: the default island pays for one lamp.
    var out = vec4f(sun, 1.0, 1.0, 1.0);
    // Only the lamps whose sphere holds P are looked up, in a loop over their bits: a loop ends
    // for a whole group of pixels once none has a lamp left (an `if` would run for all), so the
    // lamp costs only over its screen footprint (~7 % of the beach view).
    var lamps = 0u;
    for (var l = 0; l < 3; l++) {
        if (point_table[l * POINT_ROW + 25].x < 0.5) { break; }
        let light = point_table[l * POINT_ROW + 24];
        lamps |= select(0u, 1u << u32(l), distance(p, light.xyz) < light.w);
    }
    while (lamps != 0u) {
        let l = i32(firstTrailingBit(lamps));
        lamps &= lamps - 1u;
        let f = point_shadow(l, p, n, rot);
        out = select(out, vec4f(out.x, f, out.z, out.w), l == 0);
        out = select(out, vec4f(out.x, out.y, f, out.w), l == 1);
        out = select(out, vec4f(out.x, out.y, out.z, f), l == 2);
    }
    if (settings.show_cascade > 0.5) {
        out.w = f32(which + 1) / 8.0;
    }
    return out;
}
