// A full-screen triangle for the full-screen passes that rasterise (stencil and depth tests; on
// lavapipe a fragment pass also costs less than the same work in compute with a storage write):
// it carries uv and the far-corner view vector per vertex, as CryEngine's extra vertex stream.
#include "depth.wgsl"

struct FullscreenOut {
    @invariant @builtin(position) position: vec4f,   // invariant: far_only's depth test EQUAL
    @location(0) uv: vec2f,
    @location(1) view_vec: vec3f,
}

fn fullscreen_at(i: u32, z: f32) -> FullscreenOut {
    let uv = vec2f(f32((i << 1u) & 2u), f32(i & 2u));   // (0,0), (2,0), (0,2)
    var out: FullscreenOut;
    out.position = vec4f(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, z, 1.0);
    out.uv = uv;
    out.view_vec = view_vector(uv);  // linear in uv, so extrapolation past the screen is exact
    return out;
}

@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> FullscreenOut {
    return fullscreen_at(i, 0.0);
}

// At the far plane (depth 1, what the prepass clears to): with the depth test EQUAL only the
// pixels no geometry covers are shaded (graph/declare.py Fullscreen far_only), with GREATER only
// those it covers (near_only).
@vertex
fn vs_fullscreen_far(@builtin(vertex_index) i: u32) -> FullscreenOut {
    return fullscreen_at(i, 1.0);
}

// The size of a render target declared at `scale` of `full` (graph/declare.py Tex.size: round
// half to even, as Python's round, at least 1): a fragment shader cannot ask its target.
fn scaled_size(full: vec2u, scale: f32) -> vec2u {
    return max(vec2u(round(vec2f(full) * scale)), vec2u(1u));
}
