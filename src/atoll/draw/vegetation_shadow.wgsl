// Vegetation in the sun's shadow cascades: the same wind and alpha test as the camera passes;
// impostors turn toward the sun so their silhouette is what the light sees.
#include "foliage.wgsl"

struct LightView {
    view_proj: mat4x4f,
    position_radius: vec4f,
}

@group(0) @binding(1) var<uniform> light: LightView;

// Beyond the clip volume's far end: a plant its other drawing stands for (the switch band) or
// faded out makes no triangle at all, instead of fragments that all discard.
const CULLED = vec4f(0.0, 0.0, 2.0, 1.0);

@vertex
fn vs_mesh(m: MeshIn, @builtin(instance_index) i: u32) -> FoliageOut {
    var out = plant_vertex(plant_in(m, i), light.view_proj);
    out.clip = select(CULLED, out.clip, mesh_kept(out));
    return out;
}

@vertex
fn vs_impostor(@builtin(vertex_index) index: u32, @builtin(instance_index) i: u32) -> FoliageOut {
    var out = impostor_vertex(index, instance_at(i), frame.sun_dir.xyz, light.view_proj, 0.0);
    out.clip = select(CULLED, out.clip, impostor_kept(out));
    return out;
}

@fragment
fn fs_mesh(in: FoliageOut) {
    if (leaf_coverage(in.uv) < veg.detail.w) {   // a plant not kept made no triangle (vs_mesh)
        discard;
    }
}

const IMPOSTOR_CASTER_BIAS_M = 0.3;

// The alpha tests as one texel load from the mip whose texels match the map's (the mip a filtered
// sample reads most of): a caster needs its coverage only, and lavapipe's trilinear samples were
// most of the cascades' cost (the impostors' at 640x360 beach 17:00: ~25 % of the pass).
fn coverage_lod(uv: vec2f, full: vec2u, levels: u32) -> i32 {
    let g = max(length(dpdx(uv) * vec2f(full)), length(dpdy(uv) * vec2f(full)));
    return clamp(i32(round(log2(max(g, 1.0)))), 0, i32(levels) - 1);
}

fn impostor_coverage(uv: vec2f) -> f32 {
    let lod = coverage_lod(uv, textureDimensions(impostor_albedo, 0), textureNumLevels(impostor_albedo));
    let size = vec2i(textureDimensions(impostor_albedo, lod));
    return textureLoad(impostor_albedo, clamp(vec2i(uv * vec2f(size)), vec2i(0), size - 1), lod).a;
}

// the leaves' uv repeat (the sampler's address mode): wrapped by hand for the load
fn leaf_coverage(uv: vec3f) -> f32 {
    let lod = coverage_lod(uv.xy, textureDimensions(leaf_tex, 0), textureNumLevels(leaf_tex));
    let size = vec2i(textureDimensions(leaf_tex, lod));
    let texel = vec2i(fract(uv.xy) * vec2f(size)) % size;
    return textureLoad(leaf_tex, texel, i32(uv.z + 0.5), lod).a;
}

@fragment
fn fs_impostor(in: FoliageOut) {
    if (impostor_coverage(in.uv.xy) < veg.detail.w) {
        discard;
    }
}

@fragment
fn fs_impostor_depth(in: FoliageOut) -> @builtin(frag_depth) f32 {
    if (impostor_coverage(in.uv.xy) < veg.detail.w) {
        discard;
    }
    // the caster's depth where the mesh's leaves are, as the light sees them (foliage.wgsl
    // impostor_world), so the crown shadows what lies under it as the mesh does. A written
    // depth skips the pipeline's slope bias: the same push away from the light instead.
    let world = impostor_world(in, textureSample(impostor_extra, leaf_sampler, in.uv.xy));
    return impostor_depth(world - frame.sun_dir.xyz * IMPOSTOR_CASTER_BIAS_M, light.view_proj);
}
