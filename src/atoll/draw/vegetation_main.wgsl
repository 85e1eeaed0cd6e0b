// Vegetation in the HDR main pass: depth EQUAL against the prepass (identical vertex maths),
// two-sided leaves with translucency, AO from the vertex colours and the AO target, the sun's
// shadow from the deferred shadow mask.
#include "foliage.wgsl"
#include "snow.wgsl"

@group(0) @binding(1) var ao: texture_2d<f32>;
@group(0) @binding(2) var shadow_mask: texture_2d<f32>;

@vertex
fn vs_mesh(m: MeshIn, @builtin(instance_index) i: u32) -> FoliageOut {
    return plant_vertex(plant_in(m, i), frame.view_proj);
}

@vertex
fn vs_impostor(@builtin(vertex_index) index: u32, @builtin(instance_index) i: u32) -> FoliageOut {
    return impostor_toward_camera(index, i, frame.view_proj);
}

fn screen_terms(clip: vec4f) -> vec2f {
    let px = vec2i(clip.xy);
    let a = textureLoad(ao, px, 0);
    return vec2f(textureLoad(shadow_mask, px, 0).r, min(a.r, a.g));
}

fn tinted(albedo: vec3f, tint: f32) -> vec3f {
    // per-instance colour variation: drier, yellower plants here and there
    return albedo * mix(vec3f(0.9, 1.0, 0.9), vec3f(1.15, 1.05, 0.75), tint);
}

@fragment
fn fs_mesh(in: FoliageOut) -> @location(0) vec4f {
    let tex = leaf_sample(in);
    if (tex.a < veg.detail.w || !mesh_kept(in)) {
        discard;
    }
    let v = normalize(frame.cam_pos.xyz - in.world);
    // two-sided: the side the camera sees is lit with its own normal, the vertex normal flipped
    // on the back (tested against the view vector, so it does not depend on the winding)
    var n = normalize(in.normal);
    if (dot(n, v) < 0.0) {
        n = -n;
    }
    let bark = in.uv.z > 3.5;
    // Grass blades shade mostly like the ground they stand on (their normal 70 % toward up): seen
    // edge-on at grazing angles a card's own normal is horizontal and turns the tuft into a
    // dark streak; a lawn reads as its canopy, not as single blades.
    let grass = abs(in.uv.z - 3.0) < 0.5;
    n = select(n, normalize(mix(n, vec3f(0.0, 0.0, 1.0), 0.7)), grass);
    let st = screen_terms(in.clip);
    let translucency = select(0.7, 0.0, bark);
    // snow on the up-facing side of leaves and fronds (shaders/snow.wgsl)
    let albedo = snow_apply(tinted(tex.rgb, in.tint), n, in.world);
    let c = foliage_light(albedo, n, frame.sun_dir.xyz, v, frame.sun_color.rgb,
                          frame.ambient.rgb, st.x, st.y * in.color.a, translucency);
    return vec4f(c, 1.0);
}

@fragment
fn fs_impostor(in: FoliageOut) -> @location(0) vec4f {
    let tex = impostor_sample(in);
    if (tex.a < veg.detail.w || !impostor_kept(in)) {
        discard;
    }
    let nt = textureSample(impostor_normal, leaf_sampler, in.uv.xy);
    // atlas normals are in the plant's frame at yaw 0: turn them with the instance
    let n = normalize(rotate_z(nt.xyz * 2.0 - 1.0, cos(in.uv.z), sin(in.uv.z)));
    let v = normalize(frame.cam_pos.xyz - in.world);
    let st = screen_terms(in.clip);
    let albedo = snow_apply(tinted(tex.rgb, in.tint), n, in.world);
    let c = foliage_light(albedo, n, frame.sun_dir.xyz, v, frame.sun_color.rgb,
                          frame.ambient.rgb, st.x, st.y, nt.a * 0.7);
    return vec4f(c, 1.0);
}
