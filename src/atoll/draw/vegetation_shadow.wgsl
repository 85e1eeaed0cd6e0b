// Vegetation in the sun's shadow cascades: the same wind and alpha test as the camera passes;
// impostors turn toward the sun so their silhouette is what the light sees.
#include "foliage.wgsl"

struct LightView {
    view_proj: mat4x4f,
    position_radius: vec4f,
}

@group(0) @binding(1) var<uniform> light: LightView;

@vertex
fn vs_mesh(m: MeshIn, @builtin(instance_index) i: u32) -> FoliageOut {
    return plant_vertex(plant_in(m, i), light.view_proj);
}

@vertex
fn vs_impostor(@builtin(vertex_index) index: u32, @builtin(instance_index) i: u32) -> FoliageOut {
    return impostor_vertex(index, instance_at(i), frame.sun_dir.xyz, light.view_proj, 0.0);
}

@fragment
fn fs_mesh(in: FoliageOut) {
    if (leaf_sample(in).a < veg.detail.w || !mesh_kept(in)) {
        discard;
    }
}

const IMPOSTOR_CASTER_BIAS_M = 0.3;

@fragment
fn fs_impostor(in: FoliageOut) {
    if (impostor_sample(in).a < veg.detail.w || !impostor_kept(in)) {
        discard;
    }
}

@fragment
fn fs_impostor_depth(in: FoliageOut) -> @builtin(frag_depth) f32 {
    if (impostor_sample(in).a < veg.detail.w || !impostor_kept(in)) {
        discard;
    }
    // the caster's depth where the mesh's leaves are, as the light sees them (foliage.wgsl
    // impostor_world), so the crown shadows what lies under it as the mesh does. A written
    // depth skips the pipeline's slope bias: the same push away from the light instead.
    let world = impostor_world(in, textureSample(impostor_extra, leaf_sampler, in.uv.xy));
    return impostor_depth(world - frame.sun_dir.xyz * IMPOSTOR_CASTER_BIAS_M, light.view_proj);
}
