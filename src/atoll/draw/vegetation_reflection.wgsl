// Vegetation in the water reflection (passes/reflection), simplified: impostors only, whatever
// the distance (no near/far cross-fade), lit by the unshadowed sun and the sky like the
// reflection's terrain and objects. The mirrored camera comes in as the LightView; whatever lies
// below the water plane is clipped.
#include "foliage.wgsl"
#include "light_view.wgsl"

@group(0) @binding(1) var<uniform> light: LightView;   // position_radius.w: the water level

@vertex
fn vs_impostor(@builtin(vertex_index) index: u32, @builtin(instance_index) i: u32) -> FoliageOut {
    return impostor_toward_camera(index, i, light.view_proj, 0.0);
}

@fragment
fn fs_impostor(in: FoliageOut) -> @location(0) vec4f {
    let tex = impostor_sample(in);
    if (tex.a < veg.detail.w || in.world.z < light.position_radius.w
        || in.fade.y >= 0.5) {
        discard;
    }
    let nt = textureSample(impostor_normal, leaf_sampler, in.uv.xy);
    // the atlas holds the plant's own normal: the side seen is the one facing the eye
    let own = normalize(rotate_z(nt.xyz * 2.0 - 1.0, cos(in.uv.z), sin(in.uv.z)));
    let v = normalize(frame.cam_pos.xyz - in.world);
    let n = select(own, -own, dot(own, v) < 0.0);
    let ao = textureSample(impostor_extra, leaf_sampler, in.uv.xy).r;
    let c = foliage_light(tex.rgb, n, frame.sun_dir.xyz, v, frame.sun_color.rgb, frame.ambient.rgb,
                          1.0, ao, nt.a * 0.7);
    return vec4f(c, 1.0);
}
