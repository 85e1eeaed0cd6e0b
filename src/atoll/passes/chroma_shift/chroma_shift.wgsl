// Chroma shift: R scaled out, B scaled in about the centre by s pixels at the screen's width.
#include "hdr_filter.wgsl"
#bindings

@fragment
fn fs_main(in: VOut) -> @location(0) vec4f {
    let size = vec2f(textureDimensions(source));
    let uv = in.position.xy / size;
    let k = 2.0 * settings.amount / size.x;
    let c = textureLoad(source, vec2i(in.position.xy), 0);
    let r = textureSampleLevel(source, lin, (uv - 0.5) * (1.0 + k) + 0.5, 0.0).r;
    let b = textureSampleLevel(source, lin, (uv - 0.5) * (1.0 - k) + 0.5, 0.0).b;
    return vec4f(r, c.g, b, c.a);
}
