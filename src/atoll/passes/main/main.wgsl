// HDR main pass: sun diffuse + hemispheric ambient on the terrain's materials.
#include "geometry.wgsl"
#include "noise.wgsl"
#include "sky_color.wgsl"
#include "point_lights.wgsl"
#include "snow.wgsl"
#include "terrain_albedo.wgsl"

// ao: R SSAO, G terrain AO (1 = open); shadow_mask: R sun, G/B/A point lights (1 = lit);
// point_lights: the scene's lamps (scene/lights.py pack_lights); detail_normals: the terrain's
// detail normal layers (sand, grass, rock: rg = tangent x, y); detail_albedo: its albedo factors
// (dry sand, wet sand, grass, forest floor, rock: rgb x2 = factor, mean 1)
#bindings

// The detail texel footprint: world-space derivatives taken once; the planes are picked per
// pixel, so they sample at an explicit level (from the footprint, as implicit derivatives would).
struct DetailGrad {
    dx: vec3f,
    dy: vec3f,
}

// The coarse scale is 4.7x the fine one, shifted and turned 37 degrees: neither tile's repeat
// lines up with the other's.
const COARSE_ROT = mat2x2f(0.7986, 0.6018, -0.6018, 0.7986);
const COARSE_LOD = 2.2327;   // log2(4.7)

// The fine scale's mip level of a plane with world footprint gx, gy (texels per tile: 256).
fn detail_lod(gx: vec2f, gy: vec2f) -> f32 {
    let texels = 256.0 / settings.detail_scale;
    return max(0.5 * log2(max(dot(gx, gx), dot(gy, gy)) * texels * texels), 0.0);
}

fn detail_xy(uv: vec2f, lod: f32, layer: i32) -> vec2f {
    let k = 1.0 / settings.detail_scale;
    let a = textureSampleLevel(detail_normals, detail_sampler, uv * k, layer, lod).rg * 2.0 - 1.0;
    let b = textureSampleLevel(detail_normals, detail_mip_sampler, uv * (k / 4.7) + 0.37, layer,
                               max(lod - COARSE_LOD, 0.0)).rg * 2.0 - 1.0;
    return a * 0.6 + b * 0.4;
}

fn albedo_factor(uv: vec2f, lod: f32, layer: i32) -> vec3f {
    let k = 1.0 / settings.detail_scale;
    let a = textureSampleLevel(detail_albedo, detail_mip_sampler, uv * k, layer, lod).rgb;
    let b = textureSampleLevel(detail_albedo, detail_mip_sampler, COARSE_ROT * uv * (k / 4.7) + 0.61, layer,
                               max(lod - COARSE_LOD, 0.0)).rgb;
    return 4.0 * a * b;   // each x2 (0.5 = 1): their product keeps a mean near 1
}

// One projection plane's detail: the normal's tangent bend (xy) and the albedo factor of the
// strongest ground layer.
struct PlaneDetail {
    bend: vec2f,
    tint: vec3f,
}

fn plane_detail(p: vec3f, k: i32, d: DetailGrad, nl: i32, l1: i32) -> PlaneDetail {
    let uv = plane_uv(p, k);
    let lod = detail_lod(plane_uv(d.dx, k), plane_uv(d.dy, k));
    return PlaneDetail(detail_xy(uv, lod, nl), albedo_factor(uv, lod, l1));
}

// A plane's tangent bend in world space.
fn plane_bend(b: vec2f, k: i32) -> vec3f {
    return select(select(vec3f(0.0, b), vec3f(b.x, 0.0, b.y), k == 1), vec3f(b, 0.0), k == 2);
}

struct Detail {
    normal: vec3f,
    tint: vec3f,
}

// The base normal bent by the detail normals of the dominant material and the albedo factor of
// the strongest ground layer, projected on the two planes the base colour uses (no streaks down
// cliffs), faded with distance to the plain normal and a factor of 1.
fn terrain_detail(n: vec3f, m: vec4f, g: GroundWeights, pl: Planes, p: vec3f, d: DetailGrad) -> Detail {
    let fade = 1.0 - smoothstep(0.5 * settings.detail_distance, settings.detail_distance, distance(p, frame.cam_pos.xyz));
    let nl = select(select(0, 1, m.y > m.x), 2, m.z > max(m.x, m.y));
    // The strongest of the five layers (0..3 in g.a, 4 rock), by selects (no local arrays).
    let a = g.a;
    let i01 = select(0, 1, a.y > a.x);
    let i23 = select(2, 3, a.w > a.z);
    let l4 = select(i01, i23, max(a.z, a.w) > max(a.x, a.y));
    let l1 = select(l4, 4, g.rock > max(max(a.x, a.y), max(a.z, a.w)));
    // The planes that weigh, none once faded out: a loop, so groups of pixels past the detail
    // distance or facing one plane skip those taps (an `if` would run them for all).
    var bend = vec3f(0.0);
    var tint = vec3f(0.0);
    for (var i = 0; i < select(0, plane_count(pl), fade > 0.0); i++) {
        let k = select(pl.major, pl.minor, i == 1);
        let w = select(pl.w.x, pl.w.y, i == 1);
        let q = plane_detail(p, k, d, nl, l1);
        bend += plane_bend(q.bend, k) * w;
        tint += q.tint * w;
    }
    let k = settings.detail_strength * fade;
    let f = settings.detail_albedo * fade;
    return Detail(normalize(n + bend * k), mix(vec3f(1.0), tint, f));
}

@vertex
fn vs_main(v: VertexIn) -> GeometryOut {
    return transform(v);   // the very same maths as the prepass: depth EQUAL holds per pixel
}

@fragment
fn fs_main(in: GeometryOut) -> @location(0) vec4f {
    let grad = DetailGrad(dpdx(in.world), dpdy(in.world));
    let n0 = normalize(in.normal);
    let planes = terrain_planes(n0);
    let nz = terrain_noise(in.world, planes);
    let g = ground_weights(in.material, in.world, nz.x);
    let detail = terrain_detail(n0, in.material, g, planes, in.world, grad);
    let n = detail.normal;
    let l = frame.sun_dir.xyz;
    let v = normalize(frame.cam_pos.xyz - in.world);
    let shadow = textureLoad(shadow_mask, vec2i(in.clip.xy), 0);
    // AO darkens ambient light only. min, not R * G: where both see the same occluder (the canopy,
    // once vegetation is geometry) it must not count twice.
    let ao_texel = textureLoad(ao, vec2i(in.clip.xy), 0);
    let occlusion = min(ao_texel.r, ao_texel.g);
    // Water is drawn after the opaque pass (passes/ocean): everything here is terrain.
    let albedo = snow_apply(terrain_base(g, nz) * detail.tint, n, in.world);
    let diffuse = frame.sun_color.rgb * max(dot(n, l), 0.0) * shadow.r
        + point_lights_diffuse(point_lights, n, in.world, shadow);
    let ambient = frame.ambient.rgb * (0.55 + 0.45 * n.z) * occlusion;
    var color = albedo * (diffuse + ambient);
    // Wet sand is glossy: a sun highlight and the sky at grazing angles (Schlick, water's F0).
    let wet = g.a.y;
    if (wet > 0.0) {
        let h = normalize(l + v);
        let fresnel = 0.02 + 0.98 * pow(1.0 - max(dot(n, v), 0.0), 5.0);
        let lobe = pow(max(dot(n, h), 0.0), 90.0) * 12.0 * fresnel;
        color += wet * (frame.sun_color.rgb * lobe * max(dot(n, l), 0.0) * shadow.r
                        + frame.ambient.rgb * fresnel * occlusion * 0.8);
    }
    return vec4f(color, 1.0);
}
