// Height fog: closed-form optical depth along camera -> P, CryEngine's ramp and clamp, the
// atmosphere's sky radiance as the fog colour; premultiplied: rgb = fog (1 - vis), alpha = vis.
#include "fullscreen.wgsl"
#include "atmosphere.wgsl"

struct Params {
    density: f32,
    falloff_height: f32,
    ramp_start: f32,
    ramp_end: f32,
    ramp_influence: f32,
    min_visibility: f32,
    mie_g: f32,
}

@group(0) @binding(1) var linear_depth: texture_2d<f32>;
@group(0) @binding(2) var sky_lut: texture_2d<f32>;
@group(0) @binding(3) var lut_sampler: sampler;
@group(0) @binding(4) var<uniform> sky: SkyState;
@group(0) @binding(5) var<uniform> params: Params;

struct FogOut {
    @location(0) color: vec4f,
    @location(1) visibility: f32,
}

// Visibility through the fog along v (camera -> point), from a camera at height z_cam.
fn fog_visibility(v: vec3f, z_cam: f32) -> f32 {
    let len = length(v);
    let c = select(-1.0 / params.falloff_height, 0.0, params.falloff_height <= 0.0);
    let rho_cam = params.density * exp(c * z_cam);
    let cz = c * v.z;
    let shape = select((exp(cz) - 1.0) / cz, 1.0, abs(cz) < 0.01);
    let t = exp(-len * rho_cam * shape);
    var r = clamp((len - params.ramp_start) / max(params.ramp_end - params.ramp_start, 1e-3), 0.0, 1.0);
    r = r * (2.0 - r);
    r = r * params.ramp_influence + (1.0 - params.ramp_influence);
    return max(1.0 - (1.0 - t) * r, params.min_visibility);
}

@fragment
fn fs_main(in: FullscreenOut) -> FogOut {
    let d = textureLoad(linear_depth, vec2u(in.position.xy), 0).r;
    let v = in.view_vec * min(d, 1.0);           // sky pixels: the far plane
    let vis = fog_visibility(v, frame.cam_pos.z);
    let dir = normalize(in.view_vec);
    let fog_dir = normalize(vec3f(dir.xy, max(dir.z, 0.0)) + vec3f(0.0, 0.0, 1e-5));
    let fog = sky_model(sky_lut, lut_sampler, sky, fog_dir, params.mie_g);
    var out: FogOut;
    out.color = vec4f(fog * (1.0 - vis), vis);
    out.visibility = vis;
    return out;
}
