// A separable Gaussian step of the bloom (horizontal or vertical, see blur.wgsl).
#bindings
#include "blur.wgsl"


@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(dst);
    if (any(id.xy >= size)) { return; }
    textureStore(dst, id.xy, vec4f(blur_at(src, vec2i(id.xy), blur), 1.0));
}
