// The fog colour over the upper hemisphere, once a frame: the atmosphere's sky radiance (LUT x the
// fog's Mie phase) at each texel's direction, so the full-screen pass takes one bilinear tap
// instead of four LUT taps and the phase functions per pixel.
#include "atmosphere.wgsl"

#bindings

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(table_out);
    if (any(id.xy >= size)) { return; }
    let dir = hemi_table_dir(id.xy, f32(size.x));
    textureStore(table_out, id.xy, vec4f(sky_model(sky_lut, lut_sampler, sky, dir, settings.mie_g), 1.0));
}
