// Depth of field's parameters and blur factors (shared by the downsample and the composite).
#include "frame.wgsl"

// Focus distance in metres: the parameter, or the mean depth of five taps around the centre.
fn focus_distance(depth: texture_2d<f32>) -> f32 {
    if (settings.focus > 0.0) { return settings.focus; }
    let size = vec2i(textureDimensions(depth));
    let c = size / 2;
    let o = max(size.y / 64, 1);
    var d = textureLoad(depth, c, 0).r;
    d += textureLoad(depth, c + vec2i(o, 0), 0).r + textureLoad(depth, c - vec2i(o, 0), 0).r;
    d += textureLoad(depth, c + vec2i(0, o), 0).r + textureLoad(depth, c - vec2i(0, o), 0).r;
    return min(d * 0.2 * frame.cam.y, settings.max_focus);
}

fn near_factor(z: f32, f: f32) -> f32 { return clamp((f - z) / (f * settings.near_ratio), 0.0, 1.0); }
fn far_factor(z: f32, f: f32) -> f32 { return clamp((z - f) / (f * settings.far_ratio), 0.0, 1.0); }
