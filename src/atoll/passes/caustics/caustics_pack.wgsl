// The wave Hessian for the caustics in one texture: (hxx, hxy, hyy) from wave_slope's z, w and
// wave_displacement's w, texel for texel (exact: half to half), so a fragment's bilinear tap of
// it is the same as the two taps it replaces (filtering is per channel, with the same weights).
#bindings

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(hessian_out);
    if (id.x >= size.x || id.y >= size.y) {
        return;
    }
    let p = vec2i(id.xy);
    let s = textureLoad(wave_slope, p, 0);
    textureStore(hessian_out, p, vec4f(s.z, textureLoad(wave_disp, p, 0).w, s.w, 0.0));
}
