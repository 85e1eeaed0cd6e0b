// The last step: the vertical pass of the narrow 1/4-size Gaussian, mixed with the wide 1/8-size
// one (bilinear up), (1 - w) near + w far: a sharp core with a wide skirt, as CE5's two radii.
#include "frame.wgsl"

struct Params { threshold: f32, cap: f32, sigma_near: f32, sigma_far: f32, far_weight: f32 }

@group(0) @binding(1) var<uniform> params: Params;
@group(0) @binding(2) var<uniform> blur: Blur;
@group(0) @binding(3) var<storage, read> weights: array<f32>;
@group(0) @binding(4) var src: texture_2d<f32>;
@group(0) @binding(5) var far: texture_2d<f32>;
@group(0) @binding(6) var lin: sampler;
@group(0) @binding(7) var dst: texture_storage_2d<rgba16float, write>;
#include "blur.wgsl"

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(dst);
    if (any(id.xy >= size)) { return; }
    let uv = (vec2f(id.xy) + 0.5) / vec2f(size);
    let near = blur_at(src, vec2i(id.xy), blur);
    let wide = textureSampleLevel(far, lin, uv, 0.0).rgb;
    textureStore(dst, id.xy, vec4f(mix(near, wide, params.far_weight), 1.0));
}
