// A separable Gaussian step of the bloom (horizontal or vertical, see blur.wgsl).
#include "frame.wgsl"

@group(0) @binding(1) var<uniform> blur: Blur;
@group(0) @binding(2) var<storage, read> weights: array<f32>;
@group(0) @binding(3) var src: texture_2d<f32>;
@group(0) @binding(4) var dst: texture_storage_2d<rgba16float, write>;
#include "blur.wgsl"

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(dst);
    if (any(id.xy >= size)) { return; }
    textureStore(dst, id.xy, vec4f(blur_at(src, vec2i(id.xy), blur), 1.0));
}
