// Height fog: closed-form optical depth along camera -> P, CryEngine's ramp and clamp, the
// atmosphere's sky radiance as the fog colour (a per-frame table, passes/sky/sky_table.wgsl: one tap); premultiplied: rgb = fog (1 - vis), alpha = vis.
#include "fullscreen.wgsl"
#include "atmosphere.wgsl"

#bindings

struct FogOut {
    @location(0) color: vec4f,
    @location(1) visibility: f32,
}

// Visibility through the fog along v (camera -> point), from a camera at height z_cam.
fn fog_visibility(v: vec3f, z_cam: f32) -> f32 {
    let len = length(v);
    let c = select(-1.0 / settings.falloff_height, 0.0, settings.falloff_height <= 0.0);
    let rho_cam = settings.density * exp(c * z_cam);
    let cz = c * v.z;
    let shape = select((exp(cz) - 1.0) / cz, 1.0, abs(cz) < 0.01);
    let t = exp(-len * rho_cam * shape);
    var r = clamp((len - settings.ramp_start) / max(settings.ramp_end - settings.ramp_start, 1e-3), 0.0, 1.0);
    r = r * (2.0 - r);
    r = r * settings.ramp_influence + (1.0 - settings.ramp_influence);
    return max(1.0 - (1.0 - t) * r, settings.min_visibility);
}

@fragment
fn fs_main(in: FullscreenOut) -> FogOut {
    let d = textureLoad(linear_depth, vec2u(in.position.xy), 0).r;
    let v = in.view_vec * min(d, 1.0);           // sky pixels: the far plane
    let vis = fog_visibility(v, frame.cam_pos.z);
    // rays that point down take the horizon's colour (the table clamps z at 0)
    let fog = textureSampleLevel(fog_colour, table_sampler, hemi_table_uv(in.view_vec, f32(textureDimensions(fog_colour).x)), 0.0).rgb;
    var out: FogOut;
    out.color = vec4f(fog * (1.0 - vis), vis);
    out.visibility = vis;
    return out;
}
