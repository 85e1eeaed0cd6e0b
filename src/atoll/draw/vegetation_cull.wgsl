// Vegetation culled per view on the GPU (draw/vegetation_cull.py): one thread per plant and one
// workgroup row per view. A plant whose bounding sphere is inside the view's planes (and, for a
// light view, whose sphere around plant + shadow is inside the camera's) is sorted by its distance
// into its species' near-mesh list and/or the impostor list; an atomic add on the indirect draw's
// instance count gives its slot in that list. The lists hold plant indices: the vegetation
// shaders fetch the instance from the plant buffer (foliage.wgsl instance_at).

struct Plant {
    pos_scale: vec4f,
    yaw_phase: vec4f,    // yaw, phase, species, tint
}

struct Bound {
    sphere: vec4f,       // centre xyz, radius
    height: vec4f,       // x: plant height (m)
}

struct CullView {
    planes: array<vec4f, 6>,   // the view's frustum (inside >= 0)
    casts: array<vec4f, 6>,    // the camera's frustum, for shadow casters (eye.w = 1)
    eye: vec4f,                // xyz: where distances are measured from; w: casters test on
    sun: vec4f,                // xy: ground direction shadows fall toward; z: 1 / max(sun z, 0.15)
    range: array<vec4f, {{SPECIES}}>,    // per species: x near mesh below, y impostor above, z impostor below (m)
    slot: vec4u,               // x: the output slot (lists and indirect records)
    pad: array<vec4f, {{PAD}}>,     // to 512 bytes: a view starts at a storage offset alignment
}

struct Meta {
    counts: vec4u,       // x: plants, y: plants of impostor species
    first: array<vec4u, {{FIRSTS}}>,   // per species: its first plant (plants are sorted by species)
}

const SPECIES = {{SPECIES}}u;
const RECORDS = SPECIES + 1u;   // per slot: one indexed draw per species, then the impostors' draw
const RECORD_U32 = 5u;

@group(0) @binding(0) var<storage, read> plants: array<Plant>;
@group(0) @binding(1) var<storage, read> bounds: array<Bound>;
@group(0) @binding(2) var<storage, read> views: array<CullView>;
@group(0) @binding(3) var<uniform> info: Meta;
@group(0) @binding(4) var<storage, read_write> args: array<atomic<u32>>;
@group(0) @binding(5) var<storage, read_write> lists: array<u32>;

// the sphere inside view v's own planes, or (camera) inside the camera's planes
fn inside(c: vec3f, r: f32, v: u32, camera: bool) -> bool {
    for (var k = 0u; k < 6u; k++) {
        let p = select(views[v].planes[k], views[v].casts[k], camera);
        if (p.x * c.x + p.y * c.y + p.z * c.z + p.w < -r) {
            return false;
        }
    }
    return true;
}

fn append(slot: u32, record: u32, region: u32, plant: u32) {
    let k = atomicAdd(&args[(slot * RECORDS + record) * RECORD_U32 + 1u], 1u);
    lists[slot * (info.counts.x + info.counts.y) + region + k] = plant;
}

@compute @workgroup_size(256)
fn cull(@builtin(global_invocation_id) gid: vec3u, @builtin(workgroup_id) wid: vec3u) {
    let i = gid.x;
    if (i >= info.counts.x) {
        return;
    }
    let v = wid.y;
    let plant = plants[i];
    let s = min(u32(plant.yaw_phase.z + 0.5), SPECIES - 1u);
    let d = distance(plant.pos_scale.xyz, views[v].eye.xyz);
    let range = views[v].range[s];
    let near = d < range.x;
    let far = d > range.y && d < range.z;
    if (!(near || far)) {
        return;
    }
    let b = bounds[i];
    if (!inside(b.sphere.xyz, b.sphere.w, v, false)) {
        return;
    }
    if (views[v].eye.w > 0.5) {
        // a caster counts where it or its shadow on the ground reaches into the camera's view
        let h = b.height.x;
        let len = h * views[v].sun.z;
        let mid = vec3f(b.sphere.xy + views[v].sun.xy * (0.5 * len), b.sphere.z - 0.5 * h);
        if (!inside(mid, b.sphere.w + 0.5 * len, v, true)) {
            return;
        }
    }
    let slot = views[v].slot.x;
    if (near) {
        append(slot, s, info.first[s / 4u][s % 4u], i);
    }
    if (far) {
        append(slot, RECORDS - 1u, info.counts.x, i);
    }
}
