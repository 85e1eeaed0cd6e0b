// HDR main pass: sun diffuse + hemispheric ambient on the terrain's materials.
#include "geometry.wgsl"
#include "noise.wgsl"
#include "sky_color.wgsl"
#include "point_lights.wgsl"
#include "snow.wgsl"
#include "terrain_albedo.wgsl"

// ao: R SSAO, G terrain AO (1 = open); shadow_mask: R sun, G/B/A point lights (1 = lit);
// point_lights: the scene's lamps (scene/lights.py pack_lights)
#bindings

@vertex
fn vs_main(v: VertexIn) -> GeometryOut {
    return transform(v);   // the very same maths as the prepass: depth EQUAL holds per pixel
}

@fragment
fn fs_main(in: GeometryOut) -> @location(0) vec4f {
    let n = normalize(in.normal);
    let l = frame.sun_dir.xyz;
    let v = normalize(frame.cam_pos.xyz - in.world);
    let shadow = textureLoad(shadow_mask, vec2i(in.clip.xy), 0);
    // AO darkens ambient light only. min, not R * G: where both see the same occluder (the canopy,
    // once vegetation is geometry) it must not count twice.
    let ao_texel = textureLoad(ao, vec2i(in.clip.xy), 0);
    let occlusion = min(ao_texel.r, ao_texel.g);
    var color: vec3f;
    // Water is drawn after the opaque pass (passes/ocean): everything here is terrain.
    let albedo = snow_apply(terrain_albedo(in.material, in.world), n, in.world);
    let diffuse = frame.sun_color.rgb * max(dot(n, l), 0.0) * shadow.r
        + point_lights_diffuse(point_lights, n, in.world, shadow);
    let ambient = frame.ambient.rgb * (0.55 + 0.45 * n.z) * occlusion;
    color = albedo * (diffuse + ambient);
    return vec4f(color, 1.0);
}
