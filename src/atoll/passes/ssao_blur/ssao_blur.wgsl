// SSAO smoothing with colour-leak correction: a 4x4 window (one whole period of the rotation
// pattern, so every window averages all 16 rotations) weighted by the relative depth difference
// from the centre's plane, so AO never crosses a depth edge. Writes the AO target: R = SSAO,
// G = B = A = 1 (terrain AO writes G later).
#include "depth.wgsl"

#bindings

// ssao_raw (rgba8unorm): R = AO, G B A = linear depth in 24-bit fixed point, high byte first.
fn raw_depth(t: vec4f) -> f32 {
    let b = round(t.gba * 255.0);
    return (b.x * 65536.0 + b.y * 256.0 + b.z) / 16777215.0;
}

fn raw(p: vec2i, last: vec2i) -> vec2f {
    let t = textureLoad(ssao_raw, clamp(p, vec2i(0), last), 0);
    return vec2f(t.r, raw_depth(t));
}

fn depth_at(p: vec2i, last: vec2i) -> f32 {
    return raw_depth(textureLoad(ssao_raw, clamp(p, vec2i(0), last), 0));
}

// The smaller of the backward and forward differences: the slope of the side without an edge.
fn one_sided(before: f32, here: f32, after: f32) -> f32 {
    let back = here - before;
    let fwd = after - here;
    return select(fwd, back, abs(back) < abs(fwd));
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(ao_out);
    if (any(id.xy >= size)) { return; }
    let centre = raw(vec2i(id.xy), vec2i(size) - 1);
    var ao = 1.0;
    if (!is_sky(centre.g)) {
        let last = vec2i(size) - 1;
        let c = vec2i(id.xy);
        // The surface's depth slope from the smoother side of each axis (never across an edge):
        // a plane seen at a grazing angle changes depth fast from row to row, and comparing with
        // the plane's own depth there keeps its taps instead of leaving the 4-row pattern as bands.
        let slope = vec2f(
            one_sided(depth_at(c - vec2i(1, 0), last), centre.g, depth_at(c + vec2i(1, 0), last)),
            one_sided(depth_at(c - vec2i(0, 1), last), centre.g, depth_at(c + vec2i(0, 1), last)));
        var sum = 0.0;
        var weight = 0.0;
        for (var y = -2; y < 2; y++) {
            for (var x = -2; x < 2; x++) {
                let s = raw(c + vec2i(x, y), last);
                let expected = centre.g + dot(vec2f(f32(x), f32(y)), slope);
                let w = saturate(1.0 - settings.depth_falloff * abs(s.g - expected) / centre.g);
                sum += w * s.r;
                weight += w;
            }
        }
        ao = sum / weight;   // the centre itself has weight 1
    }
    textureStore(ao_out, id.xy, vec4f(ao, 1.0, 1.0, 1.0));
}
