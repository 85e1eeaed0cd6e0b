// Vegetation in the z-prepass: depth + linear depth, alpha-tested, with the wind (foliage.wgsl).
#include "foliage.wgsl"

@vertex
fn vs_mesh(m: MeshIn, @builtin(instance_index) i: u32) -> FoliageOut {
    return plant_vertex(plant_in(m, i), frame.view_proj);
}

@vertex
fn vs_impostor(@builtin(vertex_index) index: u32, @builtin(instance_index) i: u32) -> FoliageOut {
    return impostor_toward_camera(index, i, frame.view_proj, 1.0);
}

@fragment
fn fs_mesh(in: FoliageOut) -> @location(0) vec4f {
    let a = leaf_sample(in).a;
    if (a < veg.detail.w || !mesh_kept(in)) {
        discard;
    }
    return vec4f(in.view_z * frame.cam.z, 0.0, 0.0, 1.0);
}

@fragment
fn fs_impostor(in: FoliageOut) -> @location(0) vec4f {
    if (impostor_sample(in).a < veg.detail.w || !impostor_kept(in)) {
        discard;
    }
    return vec4f(in.view_z * frame.cam.z, 0.0, 0.0, 1.0);
}

struct ImpostorDepth {
    @location(0) linear: vec4f,
    @builtin(frag_depth) depth: f32,
}

@fragment
fn fs_impostor_depth(in: FoliageOut) -> ImpostorDepth {
    let a = impostor_sample(in).a;
    if (a < veg.detail.w || !impostor_kept(in)) {
        discard;
    }
    // where the mesh's surface is (foliage.wgsl impostor_world), in both depths
    let world = impostor_world(in, textureSample(impostor_extra, leaf_sampler, in.uv.xy));
    let view_z = -(frame.view * vec4f(world, 1.0)).z;
    return ImpostorDepth(vec4f(view_z * frame.cam.z, 0.0, 0.0, 1.0), impostor_depth(world, frame.view_proj));
}
