// Water reflection texture: the scene mirrored about the water plane with cheap shaders.
// Terrain: base colour x (unshadowed sun + sky ambient); geometry below the plane is discarded
// (it would stand above the plane in the mirror). Sky: the sky pass's model (atmosphere LUT x
// phases) along the reflected view ray, with the moon, its corona and the stars at reduced cost.
#include "geometry.wgsl"
#include "depth.wgsl"
#include "atmosphere.wgsl"
#include "high_cloud.wgsl"
#include "terrain_albedo.wgsl"
#include "water.wgsl"

struct Reflection {
    view_proj: mat4x4f,   // camera view-projection x mirror about z = level
    plane: vec4f,         // x: water level, y: the stars' brightness, zw: 1 / target size
    moon: vec4f,          // the sky pass's corona C, k inner, k outer, and its Mie g
    clouds: array<vec4f, 3>,  // high_clouds: (height, tile, wind drift xy), (step, attenuation,
                              // alpha_saturation, horizon_fade), (sun_mul, sky_mul, prefilter, on)
}
#bindings

struct ReflOut {
    @builtin(position) clip: vec4f,
    @location(0) world: vec3f,
    @location(1) normal: vec3f,
    @location(2) material: vec4f,
}

@vertex
fn vs_main(v: VertexIn) -> ReflOut {
    var out: ReflOut;
    let world = vertex_world(v);
    out.clip = refl.view_proj * vec4f(world, 1.0);
    out.world = world;
    out.normal = v.normal;
    out.material = v.material;
    return out;
}

@fragment
fn fs_main(in: ReflOut) -> @location(0) vec4f {
    // Clip at the plane (a discard, not an oblique near plane: portable and exact per pixel).
    if (in.world.z < refl.plane.x) {
        discard;
    }
    let n = normalize(in.normal);
    let albedo = terrain_albedo(in.material, in.world);
    let light = frame.sun_color.rgb * max(dot(n, frame.sun_dir.xyz), 0.0)
        + frame.ambient.rgb * (0.55 + 0.45 * n.z);
    return vec4f(albedo * light, 1.0);
}

// Sky: one triangle at the far plane, drawn where no terrain was (depth test less-equal vs 1).
@vertex
fn vs_sky(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {
    let xy = vec2f(f32((i << 1u) & 2u), f32(i & 2u)) * 2.0 - 1.0;
    return vec4f(xy, 1.0, 1.0);
}

@fragment
fn fs_sky(@builtin(position) frag: vec4f) -> @location(0) vec4f {
    let v = normalize(view_vector(frag.xy * refl.plane.zw));
    // The reflected ray; rays that look up (never seen in flat water) keep the sky above them.
    let r = vec3f(v.xy, abs(v.z));
    // the high cloud plane seen from the mirrored eye (uv and footprint before any branch)
    let hc = refl.clouds;
    let eye = vec3f(frame.cam_pos.xy, 2.0 * refl.plane.x - frame.cam_pos.z);
    let uv = high_cloud_uv(eye, r, hc[0].x, hc[0].y, hc[0].zw);
    let dx = dpdx(uv) * hc[2].z;
    let dy = dpdy(uv) * hc[2].z;
    var c = sky_model(sky_table, lut_sampler, sky, r, refl.moon.w);
    // a reflection pixel's angular size: the far plane's width over its distance, per texel
    let px = length(frame.far_corners[1].xyz - frame.far_corners[0].xyz) * refl.plane.z / frame.cam.y;
    let lum = dot(c, vec3f(0.2126, 0.7152, 0.0722));
    c += sky_moon_simple(sky, r, refl.moon.x, refl.moon.y, refl.moon.z) + sky_stars(sky, r, px, lum) * refl.plane.y;
    if (hc[2].w > 0.5 && r.z > 1e-3) {
        let k = high_cloud_trace(clouds, wrap_sampler, uv, dx, dy, sky.key_dir.xy, hc[1].x, 3, hc[1].y);
        let color = mix(hc[2].y * sky.sky_high.rgb, hc[2].x * sky.key_high.rgb, k.y);
        let a = pow(k.x, hc[1].z) * smoothstep(0.0, hc[1].w, r.z);
        c = mix(c, color, a);
    }
    return vec4f(c, 1.0);
}
