// The in-place HDR filters' shared half (graph/fullscreen.py HdrFilterPass): binding 2 is
// hdr_color as it was before the pass, binding 3 a linear clamp sampler; the pass declares its
// own `params` at binding 1. A full-screen triangle without the Frame uniforms.
@group(0) @binding(2) var source: texture_2d<f32>;
@group(0) @binding(3) var lin: sampler;

struct VOut { @builtin(position) position: vec4f }

@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> VOut {
    let uv = vec2f(f32((i << 1u) & 2u), f32(i & 2u));
    return VOut(vec4f(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0));
}
