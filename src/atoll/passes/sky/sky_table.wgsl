// The model's radiance over the upper hemisphere, once a frame (LUT x phases, with the Mie g of
// the pass's settings): the sky pass's `sky_view` and the fog pass's `fog_colour`, each read with
// one bilinear tap per pixel.
#include "atmosphere.wgsl"

#bindings

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(table_out);
    if (any(id.xy >= size)) { return; }
    textureStore(table_out, id.xy, sky_table_texel(sky_lut, lut_sampler, sky, id.xy, f32(size.x), settings.mie_g));
}
