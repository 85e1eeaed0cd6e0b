// The objects' vertex stage, shared by every pass that draws them (prepass, main, light views):
// one instance (model matrix + tint) per placed object from a storage buffer, @invariant
// positions so the main pass's depth EQUAL test holds per pixel.
#include "frame.wgsl"

struct ObjectVertex {
    @location(0) position: vec3f,
    @location(1) normal: vec3f,
    @location(2) tangent: vec4f,     // w: bitangent sign
    @location(3) uv: vec2f,
    @location(4) material: f32,      // layer in the material texture arrays
}

struct Instance {
    model: mat4x4f,                  // rotation x uniform scale, translation
    tint: vec4f,
    emissive: vec4f,                 // emitted rgb (glTF emissive x strength), w: 1 = unlit (scene/gltf_ext.py)
}

@group({{INSTANCE_GROUP}}) @binding({{INSTANCE_BINDING}}) var<storage, read> instances: array<Instance>;

struct ObjectOut {
    @invariant @builtin(position) clip: vec4f,
    @location(0) world: vec3f,
    @location(1) normal: vec3f,
    @location(2) tangent: vec4f,
    @location(3) uv: vec2f,
    @location(4) @interpolate(flat) material: u32,
    @location(5) @interpolate(flat) instance: u32,
    @location(6) view_z: f32,
}

fn object_world(v: ObjectVertex, instance: u32) -> vec3f {
    return (instances[instance].model * vec4f(v.position, 1.0)).xyz;
}

fn object_transform(v: ObjectVertex, instance: u32) -> ObjectOut {
    var out: ObjectOut;
    let m = instances[instance].model;
    let world = object_world(v, instance);
    let p = vec4f(world, 1.0);
    out.clip = frame.view_proj * p;
    out.world = world;
    let r = mat3x3f(m[0].xyz, m[1].xyz, m[2].xyz);   // uniform scale: normals need no inverse-transpose
    out.normal = normalize(r * v.normal);
    out.tangent = vec4f(normalize(r * v.tangent.xyz), v.tangent.w);
    out.uv = v.uv;
    out.material = u32(v.material + 0.5);
    out.instance = instance;
    out.view_z = -(frame.view * p).z;
    return out;
}
