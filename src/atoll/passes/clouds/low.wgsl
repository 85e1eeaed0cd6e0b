// Low clouds: sprites into impostor slots (premultiplied, back to front), then the impostors as
// world-space quads over the scene, faded where they meet geometry (linear depth).
#include "depth.wgsl"

struct Sprite {
    pos: vec4f,     // xy: centre in the impostor (-1..1), z: radius (same units), w: opacity
    color: vec4f,   // rgb: lit colour
}

struct Quad {
    centre: vec4f,  // xyz: world centre
    right: vec4f,   // xyz: half-width vector (world)
    up: vec4f,      // xyz: half-height vector (world)
    rect: vec4f,    // atlas uv: x0, y0, x1, y1
}

struct Params {
    reuse_deg: f32,
    sun_cos: f32,
    fade: f32,
    opacity: f32,
}

@group(0) @binding(1) var<storage, read> sprites: array<Sprite>;
@group(0) @binding(2) var<storage, read> quads: array<Quad>;
@group(0) @binding(3) var atlas: texture_2d<f32>;
@group(0) @binding(4) var atlas_sampler: sampler;
@group(0) @binding(5) var linear_depth: texture_2d<f32>;
@group(0) @binding(6) var<uniform> params: Params;

const CORNERS = array<vec2f, 6>(vec2f(-1.0, -1.0), vec2f(1.0, -1.0), vec2f(1.0, 1.0),
                                vec2f(-1.0, -1.0), vec2f(1.0, 1.0), vec2f(-1.0, 1.0));

struct SpriteOut {
    @builtin(position) position: vec4f,
    @location(0) local: vec2f,
    @location(1) @interpolate(flat) index: u32,
}

@vertex
fn vs_sprite(@builtin(vertex_index) v: u32, @builtin(instance_index) i: u32) -> SpriteOut {
    let s = sprites[i];
    let corner = CORNERS[v];
    var out: SpriteOut;
    out.position = vec4f(s.pos.xy + corner * s.pos.z, 0.5, 1.0);
    out.local = corner;
    out.index = i;
    return out;
}

@fragment
fn fs_sprite(in: SpriteOut) -> @location(0) vec4f {
    let s = sprites[in.index];
    let r2 = dot(in.local, in.local);
    let a = s.pos.w * exp(-3.0 * r2) * step(r2, 1.0);
    let shade = 0.85 + 0.3 * (1.0 - r2);      // a rounder puff: brighter in its middle
    return vec4f(s.color.rgb * shade * a, a);
}

@vertex
fn vs_clear(@builtin(vertex_index) v: u32) -> @builtin(position) vec4f {
    return vec4f(CORNERS[v], 0.5, 1.0);
}

@fragment
fn fs_clear() -> @location(0) vec4f {
    return vec4f(0.0);
}

struct QuadOut {
    @builtin(position) position: vec4f,
    @location(0) uv: vec2f,
    @location(1) view_z: f32,
}

@vertex
fn vs_quad(@builtin(vertex_index) v: u32, @builtin(instance_index) i: u32) -> QuadOut {
    let q = quads[i];
    let corner = CORNERS[v];
    let p = vec4f(q.centre.xyz + corner.x * q.right.xyz + corner.y * q.up.xyz, 1.0);
    var out: QuadOut;
    out.position = frame.view_proj * p;
    let t = corner * vec2f(0.5, -0.5) + 0.5;
    out.uv = mix(q.rect.xy, q.rect.zw, t);
    out.view_z = -(frame.view * p).z;
    return out;
}

@fragment
fn fs_quad(in: QuadOut) -> @location(0) vec4f {
    let c = textureSampleLevel(atlas, atlas_sampler, in.uv, 0.0);
    let scene_z = textureLoad(linear_depth, vec2u(in.position.xy), 0).r * frame.cam.y;
    let soft = clamp((scene_z - in.view_z) / params.fade, 0.0, 1.0);   // fades into geometry
    return c * soft * params.opacity;
}
