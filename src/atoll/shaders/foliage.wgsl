// Vegetation shared by every pass that draws it (prepass, sun shadows, main): the per-instance
// vertex maths with wind (wind.wgsl), the impostor quads, the near/far switch, the alpha test
// and the two-sided + translucent foliage lighting. Group 0 belongs to the calling pass (frame
// uniforms at binding 0); group 1 is the vegetation's own data (draw/vegetation.py).
#include "frame.wgsl"
#include "wind.wgsl"
#include "foliage_light.wgsl"

const SPECIES = 5u;   // scene/vegetation.py SPECIES: palm, bush, fern, grass, tree

struct Vegetation {
    wind: vec4f,       // xy: unit wind direction, z: strength, w: detail frequency
    detail: vec4f,     // x: leaf-edge amplitude (m), y: branch amplitude (m), z: cross-fade half band (m), w: alpha cut-off
    size: array<vec4f, 5>,   // per species: x switch distance m, y max distance m, z impostor height m, w impostor half-width m
    bend: array<vec4f, 5>,   // per species: x main bend scale (per m of plant height), y renormalise, z has impostor (1, or 1 + the atlas row of its raised views), w atlas row
    atlas: vec4f,      // x: side views per species, y: rows, z: atlas columns (the side views, then from above), w: sin of half the raised views' elevation (where they take over)
}

@group(1) @binding(0) var<uniform> veg: Vegetation;
@group(1) @binding(1) var leaf_tex: texture_2d_array<f32>;
@group(1) @binding(2) var leaf_sampler: sampler;
@group(1) @binding(3) var impostor_albedo: texture_2d<f32>;
@group(1) @binding(4) var impostor_normal: texture_2d<f32>;
@group(1) @binding(7) var impostor_extra: texture_2d<f32>;   // r: baked AO, g: depth toward the bake camera

// The plants, uploaded once, and this frame's per-view lists of plant indices (culled on the GPU,
// draw/vegetation_cull.py, or by the numpy reference): an instance is list[instance_index], the
// draw's first_instance pointing at its list.
struct Plant {
    pos_scale: vec4f,
    yaw_phase: vec4f,
}

@group(1) @binding(5) var<storage, read> plants: array<Plant>;
@group(1) @binding(6) var<storage, read> plant_list: array<u32>;

struct MeshIn {
    @location(0) position: vec3f,
    @location(1) normal: vec3f,
    @location(2) uv: vec3f,
    @location(3) color: vec4f,
}

struct PlantIn {
    @location(0) position: vec3f,
    @location(1) normal: vec3f,
    @location(2) uv: vec3f,           // u, v, texture layer
    @location(3) color: vec4f,        // r leaf-edge stiffness, g branch phase, b branch stiffness, a baked AO
    @location(4) pos_scale: vec4f,    // instance: base xyz, scale
    @location(5) yaw_phase: vec4f,    // instance: yaw, phase, species, tint
}

struct InstanceIn {
    @location(4) pos_scale: vec4f,
    @location(5) yaw_phase: vec4f,
}

fn instance_at(instance: u32) -> InstanceIn {
    let p = plants[plant_list[instance]];
    return InstanceIn(p.pos_scale, p.yaw_phase);
}

fn plant_in(m: MeshIn, instance: u32) -> PlantIn {
    let p = plants[plant_list[instance]];
    return PlantIn(m.position, m.normal, m.uv, m.color, p.pos_scale, p.yaw_phase);
}

struct FoliageOut {
    @invariant @builtin(position) clip: vec4f,
    @location(0) world: vec3f,
    @location(1) normal: vec3f,
    @location(2) uv: vec3f,           // mesh: leaf texture uv + layer; impostor: atlas uv, z = yaw
    @location(3) color: vec4f,
    @location(4) view_z: f32,
    @location(5) @interpolate(flat) fade: vec2f,   // x: near->far switch (0 mesh, 1 impostor), y: faded out (1)
    @location(6) @interpolate(flat) tint: f32,
    // impostor: the world offset per unit of the atlas's depth (xyz) and that depth's zero (w);
    // the mesh: zero
    @location(7) @interpolate(flat) depth_axis: vec4f,
}

fn species_of(yaw_phase: vec4f) -> u32 {
    return min(u32(yaw_phase.z + 0.5), SPECIES - 1u);
}

// Which drawing of the instance its distance to the camera keeps (the same in every pass): x the
// near->far switch (0 mesh, 1 impostor), y the fade-out (1 gone). Each plant switches whole at
// its own distance within +-band (a hash of its phase): a still camera shows every plant either
// as its mesh or as its impostor, never a per-pixel stipple of both, and the switches spread
// over the band instead of a ring that pops at once.
fn instance_fade(base: vec3f, s: u32, yaw_phase: vec4f) -> vec2f {
    let dist = distance(base, frame.cam_pos.xyz);
    let band = veg.detail.z;
    let h = fract(yaw_phase.y * 1013.0 + yaw_phase.w * 0.618034);   // the phase's low digits: not the sway's
    var t = 0.0;
    if (veg.bend[s].z > 0.5) {
        t = step(mix(-band, band, h), dist - veg.size[s].x);
    }
    let out = step(mix(-2.0 * band, 0.0, h), dist - veg.size[s].y);
    return vec2f(t, out);
}

fn rotate_z(p: vec3f, c: f32, s: f32) -> vec3f {
    return vec3f(c * p.x - s * p.y, s * p.x + c * p.y, p.z);
}

fn object_phase(base: vec3f, phase: f32) -> f32 {
    return phase + dot(base, vec3f(0.13));
}

// World position of a plant vertex: scale and yaw, detail bending, then main bending.
fn plant_world(position: vec3f, normal: vec3f, stiff: vec3f, pos_scale: vec4f, yaw_phase: vec4f) -> vec3f {
    let s = species_of(yaw_phase);
    let c = cos(yaw_phase.x);
    let sn = sin(yaw_phase.x);
    let scale = pos_scale.w;
    var rel = rotate_z(position * scale, c, sn);
    let n = rotate_z(normal, c, sn);
    let t = frame.cam.w;
    let strength = veg.wind.z;
    let phase = object_phase(pos_scale.xyz, yaw_phase.y);
    rel = wind_detail(rel, n, stiff, phase, t, strength, veg.wind.w, veg.detail.x * scale, veg.detail.y * scale);
    let gust = wind_gust(veg.wind.xy, strength, t, yaw_phase.y);
    rel = wind_main(rel, gust, veg.bend[s].x / scale, veg.bend[s].y);
    return pos_scale.xyz + rel;
}

fn plant_vertex(v: PlantIn, view_proj: mat4x4f) -> FoliageOut {
    var out: FoliageOut;
    let world = plant_world(v.position, v.normal, v.color.rgb, v.pos_scale, v.yaw_phase);
    let p = vec4f(world, 1.0);
    out.clip = view_proj * p;
    out.world = world;
    out.normal = rotate_z(v.normal, cos(v.yaw_phase.x), sin(v.yaw_phase.x));
    out.uv = v.uv;
    out.color = v.color;
    out.view_z = -(frame.view * p).z;
    out.fade = instance_fade(v.pos_scale.xyz, species_of(v.yaw_phase), v.yaw_phase);
    out.tint = v.yaw_phase.w;
    out.depth_axis = vec4f(0.0);
    return out;
}

// Impostor: an upright quad turned toward `toward` (camera, or the sun in shadow maps), showing
// the atlas view nearest to that direction in the plant's own frame; its top sways with the
// same main bending as the mesh. Seen from more than TOP_VIEW_SIN above the horizon (a high
// sun's shadow maps, a camera looking down), a level quad at the crown's height with the view
// from above instead, turned with the plant: its shadow is the crown's footprint.
const TOP_VIEW_SIN = 0.8;       // 53 degrees
const TOP_VIEW_HEIGHT = 0.25;   // of the impostor's height: low, so the side impostor shadows itself only at the trunk, above the ground on slopes

// `lean` (0 or 1, where `toward` is a point's offset): the side quad leans back about its foot
// by the elevation e of that point seen from the plant's middle, facing it square, and grows
// taller by the crown's depth seen from there: the mesh spans about height cos(e) + CROWN_DEPTH
// width sin(e) across the view, an upright card height cos(e) only (from the overview, 24
// degrees up, the impostors covered 0.83x the meshes' pixels).
const CROWN_DEPTH = 1.0;   // of the plant's full width, at most its height (a wide fern's side view smeared: 3x the mean difference at the switch)

fn impostor_vertex(index: u32, inst: InstanceIn, toward: vec3f, view_proj: mat4x4f, lean: f32) -> FoliageOut {
    var corners = array<vec2f, 6>(vec2f(-1.0, 0.0), vec2f(1.0, 0.0), vec2f(1.0, 1.0),
                                  vec2f(-1.0, 0.0), vec2f(1.0, 1.0), vec2f(-1.0, 1.0));
    let k = corners[index % 6u];
    let s = species_of(inst.yaw_phase);
    let base = inst.pos_scale.xyz;
    let scale = inst.pos_scale.w;
    // select(), not if: in the shadow maps `toward` is the sun, a uniform, and lavapipe compiled
    // shader variants specialised on such a branch condition every frame, kept (docs/vegetation.md)
    let f = normalize(select(toward.xy, vec2f(1.0, 0.0), dot(toward.xy, toward.xy) < 1e-8));
    let top = toward.z > TOP_VIEW_SIN * length(toward);
    let right = vec3f(-f.y, f.x, 0.0);
    // sin(elevation) of the eye seen from the plant's middle (level with it at the switch: no change)
    let mid = toward - vec3f(0.0, 0.0, 0.5 * veg.size[s].z * scale * lean);
    let e = clamp(mid.z / max(length(mid), 1e-6), 0.0, 1.0) * lean;
    let up = vec3f(-f * e, sqrt(1.0 - e * e));
    let facing = vec3f(f * sqrt(1.0 - e * e), e);
    let tall = sqrt(1.0 - e * e) + CROWN_DEPTH * min(2.0 * veg.size[s].w / veg.size[s].z, 1.0) * e;
    let rx = veg.size[s].w * scale;
    let hz = veg.size[s].z * scale;
    // Seen from above half the raised views' elevation, a species drawn with them (the palm: its
    // fronds spread level, a thin arc seen level): those, their card spanning what the mesh spans
    // seen from e, from R sin e under the foot to H cos e + R sin e above it (impostor_bake.wgsl)
    let raised = (e > veg.atlas.w) & (veg.bend[s].z > 1.5) & !top;   // &, not &&: no branch (above)
    let lo = select(0.0, -rx * e, raised);
    let span = select(hz * tall, hz * sqrt(1.0 - e * e) + 2.0 * rx * e, raised);
    let side = right * (k.x * rx) + up * (lo + k.y * span);
    let views = veg.atlas.x;
    let a = atan2(f.y, f.x) - inst.yaw_phase.x;
    // from above: the plant's frame turned by its yaw, tile x along plant x, tile up along plant y
    let c = cos(inst.yaw_phase.x);
    let sn = sin(inst.yaw_phase.x);
    let local = vec2f(k.x, 2.0 * k.y - 1.0) * veg.size[s].w * scale;
    let above = vec3f(c * local.x - sn * local.y, sn * local.x + c * local.y, TOP_VIEW_HEIGHT * veg.size[s].z * scale);
    var rel = select(side, above, top);
    let view = select((floor(a / 6.2831853 * views + 0.5) % views + views) % views, views, top);
    let row = select(veg.bend[s].w, veg.bend[s].z - 1.0, raised);
    let gust = wind_gust(veg.wind.xy, veg.wind.z, frame.cam.w, inst.yaw_phase.y);
    rel = wind_main(rel, gust, veg.bend[s].x / scale, veg.bend[s].y);
    let world = base + rel;
    var out: FoliageOut;
    let p = vec4f(world, 1.0);
    out.clip = view_proj * p;
    out.world = world;
    out.normal = select(facing, vec3f(0.0, 0.0, 1.0), top);
    // atlas depth d: side views d = (offset toward the bake camera + R) / reach (level: 0.5 +
    // 0.5 offset / R), from above d = height / impostor height (impostor_bake.wgsl)
    let t = veg.atlas.w;
    let reach = 2.0 * rx + hz * select(0.0, 2.0 * t * sqrt(1.0 - t * t), raised);   // the depth's span (2 R level): R + H sin(elevation) + R
    out.depth_axis = select(vec4f(facing * reach, rx / reach),
                            vec4f(0.0, 0.0, veg.size[s].z * scale, TOP_VIEW_HEIGHT), top);
    out.uv = vec3f((view + (k.x + 1.0) * 0.5) / veg.atlas.z, (row + 1.0 - k.y) / veg.atlas.y, inst.yaw_phase.x);
    out.color = vec4f(1.0);
    out.view_z = -(frame.view * p).z;
    out.fade = instance_fade(base, s, inst.yaw_phase);
    out.tint = inst.yaw_phase.w;
    return out;
}

// The impostor of list entry `instance` turned toward the camera (the reflection's mirrored
// eye has the camera's x, y, so the same quad), drawn with view_proj.
fn impostor_toward_camera(index: u32, instance: u32, view_proj: mat4x4f, lean: f32) -> FoliageOut {
    let inst = instance_at(instance);
    return impostor_vertex(index, inst, frame.cam_pos.xyz - inst.pos_scale.xyz, view_proj, lean);
}

fn mesh_kept(in: FoliageOut) -> bool {
    return in.fade.x < 0.5 && in.fade.y < 0.5;
}

fn impostor_kept(in: FoliageOut) -> bool {
    return in.fade.x >= 0.5 && in.fade.y < 0.5;
}

fn leaf_sample(in: FoliageOut) -> vec4f {
    return textureSample(leaf_tex, leaf_sampler, in.uv.xy, i32(in.uv.z + 0.5));
}

fn impostor_sample(in: FoliageOut) -> vec4f {
    return textureSample(impostor_albedo, leaf_sampler, in.uv.xy);
}

// The impostor pixel's world position: the quad's point moved along the view by the atlas's
// depth, where the mesh's surface is. Every pass that draws impostors writes its depth from it
// (impostor_depth), so the prepass and the main pass agree (depth EQUAL) and the shadow mask,
// the screen AO and the shadow maps see the plant's volume instead of a flat card.
fn impostor_world(in: FoliageOut, extra: vec4f) -> vec3f {
    return in.world + in.depth_axis.xyz * (extra.g - in.depth_axis.w);
}

fn impostor_depth(world: vec3f, view_proj: mat4x4f) -> f32 {
    let c = view_proj * vec4f(world, 1.0);
    return clamp(c.z / c.w, 0.0, 1.0);
}
