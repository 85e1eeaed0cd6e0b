// A separable Gaussian step of the bloom (horizontal or vertical, see blur.wgsl).
#include "hdr_filter.wgsl"
#bindings
#include "blur.wgsl"


// A full-screen fragment pass into a texture of src's size, not compute: lavapipe writes an
// rgba16float render target faster than a compute shader's textureStore (0.91-0.92 of the time).
@fragment
fn fs_main(in: VOut) -> @location(0) vec4f {
    return vec4f(blur_at(src, vec2i(vec2u(in.position.xy)), blur), 1.0);
}
