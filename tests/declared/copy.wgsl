// Test pass: `dst` = R of `src` (a texture of the same size, or a 1x1 stand-in).
#bindings

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(dst);
    if (any(id.xy >= size)) { return; }
    let s = vec2u(textureDimensions(src));
    textureStore(dst, id.xy, vec4f(textureLoad(src, min(id.xy, s - 1u), 0).r, 0.0, 0.0, 1.0));
}
