// Vegetation in the HDR main pass: depth EQUAL against the prepass (identical vertex maths),
// two-sided leaves with translucency, AO from the vertex colours and the AO target, the sun's
// shadow from the deferred shadow mask.
#include "foliage.wgsl"
#include "snow.wgsl"
#include "terrain_albedo.wgsl"

@group(0) @binding(1) var ao: texture_2d<f32>;
@group(0) @binding(2) var shadow_mask: texture_2d<f32>;

@vertex
fn vs_mesh(m: MeshIn, @builtin(instance_index) i: u32) -> FoliageOut {
    return plant_vertex(plant_in(m, i), frame.view_proj);
}

@vertex
fn vs_impostor(@builtin(vertex_index) index: u32, @builtin(instance_index) i: u32) -> FoliageOut {
    return impostor_toward_camera(index, i, frame.view_proj, 1.0);
}

fn screen_terms(clip: vec4f) -> vec2f {
    let px = vec2i(clip.xy);
    let a = textureLoad(ao, px, 0);
    return vec2f(textureLoad(shadow_mask, px, 0).r, min(a.r, a.g));
}

const LEAF_TRANSLUCENCY = 0.7;   // bark 0
const GRASS_GROUND_M = vec2f(12.0, 40.0);   // grass blades fade into the ground's grass over this (edge-on: 1.5x the distance)

fn tinted(albedo: vec3f, tint: f32) -> vec3f {
    // per-instance colour variation: drier, yellower plants here and there
    return albedo * mix(vec3f(0.9, 1.0, 0.9), vec3f(1.15, 1.05, 0.75), tint);
}

// The one shading of a plant pixel, for the mesh and its impostor alike (the impostor passes
// the atlas's albedo, normal, baked AO and translucency where the mesh has its texture and
// vertex attributes, each tinted per instance; `normal` may face either way: the side facing the
// camera is taken here): two-sided, snow on
// top, the screen's shadow mask and AO. `to_up`: how far the normal of the side seen turns
// toward up (grass blades).
fn plant_shade(tinted_albedo: vec3f, normal: vec3f, world: vec3f, clip: vec4f, baked_ao: f32,
               translucency: f32, to_up: f32) -> vec3f {
    let v = normalize(frame.cam_pos.xyz - world);
    // tested against the view vector, so it does not depend on the winding
    var n = normalize(normal);
    if (dot(n, v) < 0.0) {
        n = -n;
    }
    n = normalize(mix(n, vec3f(0.0, 0.0, 1.0), to_up));
    let st = screen_terms(clip);
    let albedo = snow_apply(tinted_albedo, n, world);
    return foliage_light(albedo, n, frame.sun_dir.xyz, v, frame.sun_color.rgb,
                         frame.ambient.rgb, st.x, st.y * baked_ao, translucency);
}

@fragment
fn fs_mesh(in: FoliageOut) -> @location(0) vec4f {
    let tex = leaf_sample(in);
    if (tex.a < veg.detail.w || !mesh_kept(in)) {
        discard;
    }
    let bark = in.uv.z > 3.5;
    // Grass blades shade mostly like the ground they stand on (their normal 70 % toward up): seen
    // edge-on at grazing angles a card's own normal is horizontal and turns the tuft into a
    // dark streak; a lawn reads as its canopy, not as single blades. Farther, and sooner the more
    // edge-on they are seen, they take the ground's own grass colour, normal and light (the
    // blades' dry tint read as yellow streaks along a raised grass distance).
    let grass = abs(in.uv.z - 3.0) < 0.5;
    var albedo = tinted(tex.rgb, in.tint);
    var to_up = 0.0;
    var ao = in.color.a;
    if (grass) {
        let to_eye = frame.cam_pos.xyz - in.world;
        let edge_on = 1.0 - abs(to_eye.z) / max(length(to_eye), 1e-4);
        let f = smoothstep(GRASS_GROUND_M.x, GRASS_GROUND_M.y, length(to_eye) * (0.5 + edge_on));
        albedo = mix(albedo, ground_grass_albedo(in.world), f);
        to_up = mix(0.7, 1.0, f);
        ao = mix(ao, 1.0, f);
    }
    let c = plant_shade(albedo, in.normal, in.world, in.clip, ao, select(LEAF_TRANSLUCENCY, 0.0, bark), to_up);
    return vec4f(c, 1.0);
}

// The impostor pixel's colour at `world` (the card's point, or the mesh's surface from the atlas
// depth); false where the alpha test or the switch drops it.
fn impostor_color(in: FoliageOut, world: vec3f, extra: vec4f) -> vec3f {
    let tex = impostor_sample(in);
    let nt = textureSample(impostor_normal, leaf_sampler, in.uv.xy);
    // atlas normals are in the plant's frame at yaw 0: turn them with the instance
    let n = rotate_z(nt.xyz * 2.0 - 1.0, cos(in.uv.z), sin(in.uv.z));
    return plant_shade(tinted(tex.rgb, in.tint), n, world, in.clip, extra.r, nt.a * LEAF_TRANSLUCENCY, 0.0);
}

fn impostor_dropped(in: FoliageOut) -> bool {
    return impostor_sample(in).a < veg.detail.w || !impostor_kept(in);
}

@fragment
fn fs_impostor(in: FoliageOut) -> @location(0) vec4f {
    if (impostor_dropped(in)) {
        discard;
    }
    let extra = textureSample(impostor_extra, leaf_sampler, in.uv.xy);
    return vec4f(impostor_color(in, in.world, extra), 1.0);
}

struct ImpostorPixel {
    @location(0) color: vec4f,
    @builtin(frag_depth) depth: f32,
}

@fragment
fn fs_impostor_depth(in: FoliageOut) -> ImpostorPixel {
    if (impostor_dropped(in)) {
        discard;
    }
    let extra = textureSample(impostor_extra, leaf_sampler, in.uv.xy);
    let world = impostor_world(in, extra);
    return ImpostorPixel(vec4f(impostor_color(in, world, extra), 1.0), impostor_depth(world, frame.view_proj));
}
