// 1/4 -> 1/8 size: one bilinear tap at the corner of four texels averages a 2x2 box.
#bindings

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(dst);
    if (any(id.xy >= size)) { return; }
    let uv = (vec2f(id.xy) + 0.5) / vec2f(size);
    textureStore(dst, id.xy, vec4f(textureSampleLevel(src, lin, uv, 0.0).rgb, 1.0));
}
