// Vignette: the image times 1 - amount * smoothstep(inner, 1, r), r = 1 at the corners.
#include "hdr_filter.wgsl"
#bindings

@fragment
fn fs_main(in: VOut) -> @location(0) vec4f {
    let uv = in.position.xy / vec2f(textureDimensions(source));
    let r = length(uv - 0.5) / length(vec2f(0.5));
    let c = textureLoad(source, vec2i(in.position.xy), 0);
    return vec4f(c.rgb * (1.0 - settings.amount * smoothstep(settings.inner, 1.0, r)), c.a);
}
