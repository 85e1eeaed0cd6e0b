// The tone-map resolve: exposure (automatic x manual), bloom added, the filmic curve, sRGB once.
#include "frame.wgsl"
#include "color.wgsl"
#include "tonemap_curves.wgsl"
#bindings

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(ldr);
    if (any(id.xy >= size)) { return; }
    let uv = (vec2f(id.xy) + 0.5) / vec2f(size);
    let exposure = textureLoad(adapted, vec2u(0u), 0).g * frame.post.x;
    // Bloom is already in exposed units (the bright pass applied the same exposure).
    let x = textureLoad(hdr, id.xy, 0).rgb * exposure + settings.bloom * textureSampleLevel(bloom, lin, uv, 0.0).rgb;
    let y = filmic(saturate_about_luminance(x, settings.saturation) * settings.bias, settings.white);
    textureStore(ldr, id.xy, vec4f(linear_to_srgb(grade_contrast(y, settings.contrast)), 1.0));
}
