// The first-person weapon: its own projection and depth range (weapon_depth, cleared each frame),
// so the world can never cut into it. Lit with the objects' materials (objects_shading.wgsl) in
// world space. It casts no world shadow; it receives the sun's from the first cascade (the one
// around the eye; the shadow mask at its pixels belongs to the scene behind it). Writes its
// colour, its near linear depth and the weapon mask.
#include "frame.wgsl"
#include "objects_shading.wgsl"
#include "shadow_sampling.wgsl"

struct Weapon {
    proj: mat4x4f,        // the weapon's own perspective (its FOV, near and far planes)
    model_view: mat4x4f,  // weapon space -> view space
}

// weapon: its projection and placement; point_lights: the scene's lamps (scene/lights.py);
// sun_maps, sun_cascades: the sun's cascades and their table (passes/sun_shadows);
// the materials are group 2 (shaders/objects_shading.wgsl, supplied by Pass.extra_layouts)
#bindings

struct WeaponVertex {
    @location(0) position: vec3f,
    @location(1) normal: vec3f,
    @location(2) tangent: vec4f,
    @location(3) uv: vec2f,
    @location(4) material: f32,
}

struct WeaponOut {
    @builtin(position) clip: vec4f,
    @location(0) world: vec3f,
    @location(1) normal: vec3f,
    @location(2) tangent: vec4f,
    @location(3) uv: vec2f,
    @location(4) @interpolate(flat) material: u32,
    @location(5) view_z: f32,
}

struct WeaponTargets {
    @location(0) color: vec4f,
    @location(1) depth: vec4f,
    @location(2) mask: vec4f,
}

// View space -> world: the inverse of the view matrix's rotation is its transpose.
fn view_to_world_dir(d: vec3f) -> vec3f {
    let r = mat3x3f(frame.view[0].xyz, frame.view[1].xyz, frame.view[2].xyz);
    return transpose(r) * d;
}

@vertex
fn vs_main(v: WeaponVertex) -> WeaponOut {
    var out: WeaponOut;
    let vp = weapon.model_view * vec4f(v.position, 1.0);
    out.clip = weapon.proj * vp;
    out.world = frame.cam_pos.xyz + view_to_world_dir(vp.xyz);
    let r = mat3x3f(weapon.model_view[0].xyz, weapon.model_view[1].xyz, weapon.model_view[2].xyz);
    out.normal = view_to_world_dir(r * v.normal);
    out.tangent = vec4f(view_to_world_dir(r * v.tangent.xyz), v.tangent.w);
    out.uv = v.uv;
    out.material = u32(v.material + 0.5);
    out.view_z = -vp.z;
    return out;
}

// The sun at a point beside the eye: cascade 0's map (texel-sized bias, a wide rotated kernel:
// the weapon is not in the map, so it cannot shadow itself). No cascade (sun shadows off): lit.
fn weapon_sun_shadow(world: vec3f, pixel: vec2u) -> f32 {
    let info = textureLoad(sun_cascades, vec2i(4, 0), 0);
    let m = mat4x4f(textureLoad(sun_cascades, vec2i(0, 0), 0), textureLoad(sun_cascades, vec2i(1, 0), 0),
                    textureLoad(sun_cascades, vec2i(2, 0), 0), textureLoad(sun_cascades, vec2i(3, 0), 0));
    let c = m * vec4f(world, 1.0);
    let res = f32(textureDimensions(sun_maps).x);
    let inside = info.x > 0.5 && max(abs(c.x), abs(c.y)) < 1.0 && c.z >= 0.0 && c.z <= 1.0;
    let lit = pcf_array(sun_maps, shadow_cmp, clip_to_uv(c.xy), 0, c.z - settings.shadow_bias * info.y / max(info.z, 1e-6),
                        vec2f(settings.shadow_radius / res), pcf_rotation(pixel), select(0, 8, inside));
    return select(1.0, lit, inside);
}

@fragment
fn fs_main(in: WeaponOut) -> WeaponTargets {
    var out: WeaponTargets;
    let sun = weapon_sun_shadow(in.world, vec2u(in.clip.xy));
    let c = shade_object(in.world, in.normal, in.tangent, in.uv, in.material, vec3f(1.0), vec4f(sun, 1.0, 1.0, 1.0),
                         1.0, point_lights);
    out.color = vec4f(c, 1.0);
    out.depth = vec4f(in.view_z * frame.cam.z, 0.0, 0.0, 1.0);   // linear depth of the weapon: fog and sprites see it
    out.mask = vec4f(1.0, 0.0, 0.0, 1.0);
    return out;
}
