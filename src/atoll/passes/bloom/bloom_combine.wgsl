// The last step: the vertical pass of the narrow 1/4-size Gaussian, mixed with the wide 1/8-size
// one (bilinear up), (1 - w) near + w far: a sharp core with a wide skirt, as CE5's two radii.
#include "hdr_filter.wgsl"
#bindings
#include "blur.wgsl"


// A full-screen fragment pass into `bloom` (src's size), as bloom_blur.wgsl.
@fragment
fn fs_main(in: VOut) -> @location(0) vec4f {
    let size = textureDimensions(src);
    let p = vec2u(in.position.xy);
    let uv = (vec2f(p) + 0.5) / vec2f(size);
    let near = blur_at(src, vec2i(p), blur);
    let wide = textureSampleLevel(far, lin, uv, 0.0).rgb;
    return vec4f(mix(near, wide, settings.far_weight), 1.0);
}
