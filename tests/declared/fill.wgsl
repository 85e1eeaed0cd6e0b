// Test pass: every texel of `out` = settings.value.
#bindings

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(out);
    if (any(id.xy >= size)) { return; }
    textureStore(out, id.xy, vec4f(settings.value, 0.0, 0.0, 1.0));
}
