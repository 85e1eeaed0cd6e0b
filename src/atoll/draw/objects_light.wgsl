// Objects seen from a light (sun cascades, point-light cube faces): the same world positions as
// the camera passes; the point-light variant writes distance / radius as its depth.
#include "objects_geometry.wgsl"

#include "light_view.wgsl"

@group(0) @binding(1) var<uniform> light: LightView;   // draw/terrain.py light_view_layout

struct LightOut {
    @builtin(position) clip: vec4f,
    @location(0) world: vec3f,
}

@vertex
fn vs_main(v: ObjectVertex, @builtin(instance_index) i: u32) -> LightOut {
    var out: LightOut;
    out.world = object_world(v, i);
    out.clip = light.view_proj * vec4f(out.world, 1.0);
    return out;
}

@fragment
fn fs_point(in: LightOut) -> @builtin(frag_depth) f32 {
    return clamp(distance(in.world, light.position_radius.xyz) / light.position_radius.w, 0.0, 1.0);
}

// The water reflection's simplified shader (passes/reflection): the mirrored camera's view comes
// in as the LightView; objects are lit by sun and sky with their tint as a flat albedo, and
// whatever lies below the water plane is clipped.
struct ReflectionOut {
    @builtin(position) clip: vec4f,
    @location(0) world: vec3f,
    @location(1) normal: vec3f,
    @location(2) @interpolate(flat) tint: vec3f,   // instance data is visible to the vertex stage only
}

@vertex
fn vs_reflection(v: ObjectVertex, @builtin(instance_index) i: u32) -> ReflectionOut {
    var out: ReflectionOut;
    out.world = object_world(v, i);
    out.clip = light.view_proj * vec4f(out.world, 1.0);
    let m = instances[i].model;
    out.normal = normalize(mat3x3f(m[0].xyz, m[1].xyz, m[2].xyz) * v.normal);
    out.tint = instances[i].tint.rgb;
    return out;
}

@fragment
fn fs_reflection(in: ReflectionOut) -> @location(0) vec4f {
    if (in.world.z < light.position_radius.w) { discard; }   // w: the water level
    let n = normalize(in.normal);
    let albedo = clamp(in.tint, vec3f(0.0), vec3f(1.0)) * 0.5;
    let light_in = frame.sun_color.rgb * max(dot(n, frame.sun_dir.xyz), 0.0) + frame.ambient.rgb * (0.55 + 0.45 * n.z);
    return vec4f(albedo * light_in, 1.0);
}
