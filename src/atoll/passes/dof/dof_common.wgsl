// Depth of field's parameters and blur factors (shared by the downsample and the composite).
#include "frame.wgsl"

struct Params { amount: f32, focus: f32, near_ratio: f32, far_ratio: f32, sigma: f32, max_focus: f32 }

// Focus distance in metres: the parameter, or the mean depth of five taps around the centre.
fn focus_distance(depth: texture_2d<f32>) -> f32 {
    if (params.focus > 0.0) { return params.focus; }
    let size = vec2i(textureDimensions(depth));
    let c = size / 2;
    let o = max(size.y / 64, 1);
    var d = textureLoad(depth, c, 0).r;
    d += textureLoad(depth, c + vec2i(o, 0), 0).r + textureLoad(depth, c - vec2i(o, 0), 0).r;
    d += textureLoad(depth, c + vec2i(0, o), 0).r + textureLoad(depth, c - vec2i(0, o), 0).r;
    return min(d * 0.2 * frame.cam.y, params.max_focus);
}

fn near_factor(z: f32, f: f32) -> f32 { return clamp((f - z) / (f * params.near_ratio), 0.0, 1.0); }
fn far_factor(z: f32, f: f32) -> f32 { return clamp((z - f) / (f * params.far_ratio), 0.0, 1.0); }
