// Objects in the HDR main pass: depth EQUAL against their own prepass depth, the AO and shadow
// mask of their pixel, materials from objects_shading.wgsl.
#include "objects_geometry.wgsl"
#include "objects_shading.wgsl"

@group(0) @binding(1) var ao: texture_2d<f32>;
@group(0) @binding(2) var shadow_mask: texture_2d<f32>;
@group(1) @binding(0) var<uniform> point_lights: PointLights;

@vertex
fn vs_main(v: ObjectVertex, @builtin(instance_index) i: u32) -> ObjectOut {
    return object_transform(v, i);
}

@fragment
fn fs_main(in: ObjectOut) -> @location(0) vec4f {
    let px = vec2i(in.clip.xy);
    let shadow = textureLoad(shadow_mask, px, 0);
    let a = textureLoad(ao, px, 0);
    let tint = instances[in.instance].tint.rgb;
    let e = instances[in.instance].emissive;
    var c: vec3f;
    if (e.w > 0.5) {   // KHR_materials_unlit: the base colour as is, in the frame's light level
        c = object_albedo(in.uv, in.material, tint) * emission_white();
    } else {
        c = shade_object(in.world, in.normal, in.tangent, in.uv, in.material, tint, shadow, min(a.r, a.g), point_lights);
    }
    return vec4f(c + e.rgb * emission_white(), 1.0);
}
