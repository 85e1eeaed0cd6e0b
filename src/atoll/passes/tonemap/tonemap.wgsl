// The tone-map resolve: exposure (automatic x manual), bloom added, the filmic curve, sRGB once.
#include "frame.wgsl"
#include "color.wgsl"
#include "tonemap_curves.wgsl"

struct Params { bloom: f32, bias: f32, white: f32 }

@group(0) @binding(1) var<uniform> params: Params;
@group(0) @binding(2) var hdr: texture_2d<f32>;
@group(0) @binding(3) var bloom: texture_2d<f32>;
@group(0) @binding(4) var adapted: texture_2d<f32>;
@group(0) @binding(5) var lin: sampler;
@group(0) @binding(6) var ldr: texture_storage_2d<rgba8unorm, write>;

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(ldr);
    if (any(id.xy >= size)) { return; }
    let uv = (vec2f(id.xy) + 0.5) / vec2f(size);
    let exposure = textureLoad(adapted, vec2u(0u), 0).g * frame.post.x;
    // Bloom is already in exposed units (the bright pass applied the same exposure).
    let x = textureLoad(hdr, id.xy, 0).rgb * exposure + params.bloom * textureSampleLevel(bloom, lin, uv, 0.0).rgb;
    textureStore(ldr, id.xy, vec4f(linear_to_srgb(filmic(x * params.bias, params.white)), 1.0));
}
