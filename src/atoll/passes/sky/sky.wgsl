// Sky at the far plane: where linear depth is 1, the view vector is the sky direction.
#include "depth.wgsl"
#include "sky_color.wgsl"

@group(0) @binding(1) var linear_depth: texture_2d<f32>;
@group(0) @binding(2) var hdr_out: texture_storage_2d<rgba16float, write>;

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(hdr_out);
    if (any(id.xy >= size)) { return; }
    let d = textureLoad(linear_depth, id.xy, 0).r;
    var c = vec4f(0.0);   // geometry pixels: the main pass shades them
    if (is_sky(d)) {
        c = vec4f(sky_radiance(normalize(view_vector(pixel_uv(id.xy, size)))), 0.0);
    }
    textureStore(hdr_out, id.xy, c);
}
