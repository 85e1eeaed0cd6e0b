// Terrain VSM, steps 2 and 3: a separable Gaussian over the moments (the report: a simple blur
// where summed-area tables would be the alternative). blur_h reads the raw moments, blur_v the
// horizontal result. Radius 0 copies.
#bindings

fn blur(p: vec2i, step: vec2i) -> vec2f {
    let size = vec2i(textureDimensions(src));
    let r = i32(settings.blur_radius);
    let sigma = max(settings.blur_radius * 0.5, 1e-3);
    var sum = vec2f(0.0);
    var weight = 0.0;
    for (var k = -r; k <= r; k++) {
        let q = clamp(p + step * k, vec2i(0), size - 1);
        let w = exp(-f32(k * k) / (2.0 * sigma * sigma));
        sum += w * textureLoad(src, q, 0).xy;
        weight += w;
    }
    return sum / weight;
}

@compute @workgroup_size(8, 8)
fn blur_h(@builtin(global_invocation_id) id: vec3u) {
    if (any(id.xy >= textureDimensions(dst))) { return; }
    textureStore(dst, id.xy, vec4f(blur(vec2i(id.xy), vec2i(1, 0)), 0.0, 1.0));
}

@compute @workgroup_size(8, 8)
fn blur_v(@builtin(global_invocation_id) id: vec3u) {
    if (any(id.xy >= textureDimensions(dst))) { return; }
    textureStore(dst, id.xy, vec4f(blur(vec2i(id.xy), vec2i(0, 1)), 0.0, 1.0));
}
