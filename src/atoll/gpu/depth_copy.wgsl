// Copies the depth aspect of a depth-stencil texture into an r32float texture, so it can be read
// back: wgpu-py 0.32 cannot copy one aspect of a combined depth-stencil texture directly.
@group(0) @binding(0) var depth: texture_depth_2d;
@group(0) @binding(1) var out: texture_storage_2d<r32float, write>;

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    if (any(id.xy >= textureDimensions(out))) { return; }
    textureStore(out, id.xy, vec4f(textureLoad(depth, id.xy, 0), 0.0, 0.0, 1.0));
}
