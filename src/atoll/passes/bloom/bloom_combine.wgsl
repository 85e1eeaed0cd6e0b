// The last step: the vertical pass of the narrow 1/4-size Gaussian, mixed with the wide 1/8-size
// one (bilinear up), (1 - w) near + w far: a sharp core with a wide skirt, as CE5's two radii.
#bindings
#include "blur.wgsl"


@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(dst);
    if (any(id.xy >= size)) { return; }
    let uv = (vec2f(id.xy) + 0.5) / vec2f(size);
    let near = blur_at(src, vec2i(id.xy), blur);
    let wide = textureSampleLevel(far, lin, uv, 0.0).rgb;
    textureStore(dst, id.xy, vec4f(mix(near, wide, settings.far_weight), 1.0));
}
