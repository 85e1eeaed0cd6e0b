// Placeholder resolve: exposure, 1 - exp(-x), sRGB. The 8-bit target stores sRGB-encoded values.
#include "frame.wgsl"
#include "color.wgsl"

@group(0) @binding(1) var hdr: texture_2d<f32>;
@group(0) @binding(2) var ldr: texture_storage_2d<rgba8unorm, write>;

fn tone_curve(x: vec3f) -> vec3f {
    return vec3f(1.0) - exp(-max(x, vec3f(0.0)));
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(ldr);
    if (any(id.xy >= size)) { return; }
    let c = textureLoad(hdr, id.xy, 0).rgb * frame.post.x;
    textureStore(ldr, id.xy, vec4f(linear_to_srgb(tone_curve(c)), 1.0));
}
