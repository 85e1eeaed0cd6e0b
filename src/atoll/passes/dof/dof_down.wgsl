// Depth of field 1: 2x2 box downsample; alpha = the block's largest near-field factor.
#include "dof_common.wgsl"
#bindings

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(dst);
    if (any(id.xy >= size)) { return; }
    let full = vec2i(textureDimensions(hdr)) - 1;
    let f = focus_distance(linear_depth);
    var c = vec3f(0.0);
    var near = 0.0;
    // cap each texel at 16x the exposed white: a sun disc must not spread into a square of the
    // truncated Gaussian's footprint
    let cap = 16.0 / max(textureLoad(adapted, vec2i(0), 0).g * frame.post.x, 1e-6);
    for (var k = 0; k < 4; k++) {
        let p = min(vec2i(id.xy) * 2 + vec2i(k & 1, k >> 1), full);
        let t = textureLoad(hdr, p, 0).rgb;
        c += t * min(1.0, cap / max(max(t.r, max(t.g, t.b)), 1e-6));
        near = max(near, near_factor(textureLoad(linear_depth, p, 0).r * frame.cam.y, f));
    }
    textureStore(dst, id.xy, vec4f(c * 0.25, near));
}
