// HDR main pass: sun diffuse + hemispheric ambient on the terrain's materials.
#include "geometry.wgsl"
#include "noise.wgsl"
#include "sky_color.wgsl"
#include "point_lights.wgsl"
#include "snow.wgsl"
#include "terrain_albedo.wgsl"

// ao: R SSAO, G terrain AO (1 = open); shadow_mask: R sun, G/B/A point lights (1 = lit);
// point_lights: the scene's lamps (scene/lights.py pack_lights); detail_normals: the terrain's
// detail normal layers (sand, grass, rock: rg = tangent x, y)
#bindings

fn detail_xy(uv: vec2f, layer: i32) -> vec2f {
    let a = textureSample(detail_normals, detail_sampler, uv / settings.detail_scale, layer).rg * 2.0 - 1.0;
    let b = textureSample(detail_normals, detail_sampler, uv / (settings.detail_scale * 4.7) + 0.37, layer).rg * 2.0 - 1.0;
    return a * 0.6 + b * 0.4;
}

// The base normal bent by the detail of the dominant material: from above (xy), and on steep
// faces from the side of the dominant horizontal axis (xz or yz), faded with distance.
fn detail_normal(n: vec3f, w: vec4f, p: vec3f) -> vec3f {
    let fade = 1.0 - smoothstep(0.5 * settings.detail_distance, settings.detail_distance, distance(p, frame.cam_pos.xyz));
    let layer = select(select(0, 1, w.y > w.x), 2, w.z > max(w.x, w.y));
    let top = detail_xy(p.xy, layer);
    let x_side = abs(n.x) > abs(n.y);
    let side = detail_xy(select(p.xz, p.yz, x_side), layer);
    let side_w = smoothstep(0.55, 0.85, 1.0 - abs(n.z));
    let k = settings.detail_strength * fade;
    let bend = vec3f(top * (1.0 - side_w), 0.0)
        + select(vec3f(side.x, 0.0, side.y), vec3f(0.0, side.x, side.y), x_side) * side_w;
    return normalize(n + bend * k);
}

@vertex
fn vs_main(v: VertexIn) -> GeometryOut {
    return transform(v);   // the very same maths as the prepass: depth EQUAL holds per pixel
}

@fragment
fn fs_main(in: GeometryOut) -> @location(0) vec4f {
    let n = detail_normal(normalize(in.normal), in.material, in.world);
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
