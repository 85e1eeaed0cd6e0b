// Low clouds, first half: a cluster's sprites into its impostor slot (premultiplied, back to
// front), after clearing the slot (the pass sets the viewport and scissor to the slot).
// Each puff is shaded as a soft sphere (#21 item 6): wrapped diffuse toward the key light on
// top of the puff's self-shadowing (clusters.py), sky light from above and the darker sea from
// below, a flat base cut at the condensation level, and the key light scattered forward through
// the thin rims (the silver lining when the viewer looks toward the sun).
#include "corners.wgsl"
#include "noise.wgsl"
#bindings

struct Sprite {
    pos: vec4f,     // xy: centre in the impostor (-1..1), z: radius (same units), w: opacity
    sun: vec4f,     // rgb: key light reaching the puff, w: forward-scattering factor toward the viewer
    sky: vec4f,     // rgb: sky light on the puff, w: its centre's height above the base (impostor units)
    light: vec4f,   // xyz: key light direction in the impostor's frame (right, up, toward the eye), w: up.z
    misc: vec4f,    // x: the view direction's z (world), y: noise seed
    side: vec4f,    // rgb: the sky light on the side that faces the eye (the sky behind the viewer)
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
    if (r2 >= 1.0) {
        return vec4f(0.0);
    }
    let n = vec3f(in.local, sqrt(1.0 - r2));                   // impostor frame: right, up, toward the eye
    let n_up = n.y * s.light.w - n.z * s.misc.x;               // world z of the normal
    let above_base = s.sky.w + s.pos.z * n_up;                 // this point's height over the base
    // a ragged, billowing rim in place of a round disc
    let q = in.local * 2.2 + vec2f(s.misc.y, 3.7 * s.misc.y);           // two octaves: no detail finer
    let ragged = (2.0 * value_noise2(q) + value_noise2(q * 2.03 + 17.0)) / 3.0;   // than the slot holds
    let dens = clamp((1.0 - r2) * 1.8 - 0.25 + (ragged - 0.5) * 1.1, 0.0, 1.0);
    let a = s.pos.w * dens * smoothstep(0.0, 0.05, above_base);
    // soft: light diffuses into the puff's lit half, but its far side gets little (a backlit
    // heap lit by a wrapped 0.2-0.4 of the orange sun read brown)
    let nl = dot(n, s.light.xyz);
    let diffuse = select(0.6 * (1.0 + nl) * (1.0 + nl), 0.6 + 0.4 * nl, nl >= 0.0);
    // the top sees the sky overhead, the side toward the eye the sky behind the viewer, the base the sea
    let sky = mix(s.side.rgb, s.sky.rgb, clamp(n_up, 0.0, 1.0)) * (0.9 + 0.4 * n_up);
    let silver = s.sun.w * (1.0 - dens);                       // thin rims scatter the sun forward
    let c = s.sun.rgb * (diffuse + silver) + sky;
    return vec4f(c * a, a);
}

@vertex
fn vs_clear(@builtin(vertex_index) v: u32) -> @builtin(position) vec4f {
    return vec4f(CORNERS[v], 0.5, 1.0);
}

@fragment
fn fs_clear() -> @location(0) vec4f {
    return vec4f(0.0);
}
