// The in-place HDR filters' shared half (graph/fullscreen.py): the pass's generated bindings
// give `source` (hdr_color as it was before the pass) and `lin` (a linear clamp sampler); this is
// the full-screen triangle, without the Frame uniforms.
struct VOut { @builtin(position) position: vec4f }

@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> VOut {
    let uv = vec2f(f32((i << 1u) & 2u), f32(i & 2u));
    return VOut(vec4f(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0));
}
