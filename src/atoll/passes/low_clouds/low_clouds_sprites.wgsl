// Low clouds, first half: a cluster's sprites into its impostor slot (premultiplied, back to
// front), after clearing the slot (the pass sets the viewport and scissor to the slot).
#include "corners.wgsl"
#bindings

struct Sprite {
    pos: vec4f,     // xy: centre in the impostor (-1..1), z: radius (same units), w: opacity
    color: vec4f,   // rgb: lit colour
}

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
