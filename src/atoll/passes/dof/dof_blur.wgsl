// Depth of field 2: one axis of a 9-tap Gaussian at half size (all four channels).
#bindings

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(dst);
    if (any(id.xy >= size)) { return; }
    let last = vec2i(size) - 1;
    let s2 = 2.0 * settings.sigma * settings.sigma;
    var sum = vec4f(0.0);
    var wsum = 0.0;
    for (var i = -4; i <= 4; i++) {
        let w = exp(-f32(i * i) / s2);
        sum += w * textureLoad(src, clamp(vec2i(id.xy) + {{AXIS}} * i, vec2i(0), last), 0);
        wsum += w;
    }
    textureStore(dst, id.xy, sum / wsum);
}
