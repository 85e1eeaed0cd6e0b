// Test pass: a binding written by hand, which the declaration check refuses.
#bindings
@group(0) @binding(5) var extra: texture_2d<f32>;

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    textureStore(out, id.xy, textureLoad(extra, id.xy, 0) * settings.value);
}
