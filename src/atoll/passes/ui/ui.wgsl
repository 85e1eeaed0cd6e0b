// HUD quads: pixel positions -> clip space; atlas coverage by textureLoad (exact texels).
#include "frame.wgsl"

#bindings

struct VIn {
    @location(0) pos: vec2f,     // pixels, origin top-left
    @location(1) uv: vec2f,      // atlas pixels
    @location(2) color: vec4f,
}
struct VOut {
    @builtin(position) position: vec4f,
    @location(0) uv: vec2f,
    @location(1) color: vec4f,
}

@vertex
fn vs_main(v: VIn) -> VOut {
    var out: VOut;
    let ndc = v.pos * frame.screen.zw * 2.0 - 1.0;
    out.position = vec4f(ndc.x, -ndc.y, 0.0, 1.0);
    out.uv = v.uv;
    out.color = v.color;
    return out;
}

@fragment
fn fs_main(in: VOut) -> @location(0) vec4f {
    let coverage = textureLoad(atlas, vec2i(floor(in.uv)), 0).r;
    return vec4f(in.color.rgb, in.color.a * coverage);
}
