// SSAO smoothing with colour-leak correction: a 4x4 window of raw texels (one whole period of the
// rotation pattern, so every window averages all 16 rotations) weighted by the relative depth
// difference from the centre's plane, so AO never crosses a depth edge. The raw may be smaller
// than the screen (ssao.scale): each output pixel then weighs the raw texels around its own
// position by their depths against its own linear depth, which brings the AO back to full size
// along edges (a joint bilateral upsample). Writes the AO target: R = SSAO, G = B = A = 1
// (terrain AO writes G later).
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
    return textureLoad(linear_depth, clamp(p, vec2i(0), last), 0).r;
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
    let last = vec2i(size) - 1;
    let c = vec2i(id.xy);
    let centre = depth_at(c, last);
    var ao = 1.0;
    if (!is_sky(centre)) {
        // The surface's depth slope per pixel from the smoother side of each axis (never across an
        // edge): a plane seen at a grazing angle changes depth fast from row to row, and comparing
        // with the plane's own depth there keeps its taps instead of leaving the pattern as bands.
        let slope = vec2f(
            one_sided(depth_at(c - vec2i(1, 0), last), centre, depth_at(c + vec2i(1, 0), last)),
            one_sided(depth_at(c - vec2i(0, 1), last), centre, depth_at(c + vec2i(0, 1), last)));
        let rsize = textureDimensions(ssao_raw);
        let rlast = vec2i(rsize) - 1;
        let k = vec2f(rsize) / vec2f(size);            // raw texels per pixel (1, or 0.5)
        let q = (vec2f(c) + 0.5) * k - 0.5;            // this pixel in raw texel coordinates
        let same = all(rsize == size);
        // The window: pixels -2..+1 at full size (as CE5), else the 4 raw texels around q each way.
        let first = select(vec2i(floor(q)) - 1, c - 2, same);
        var sum = 0.0;
        var weight = 0.0;
        for (var y = 0; y < 4; y++) {
            for (var x = 0; x < 4; x++) {
                let t = first + vec2i(x, y);
                let s = raw(t, rlast);
                // the screen pixel this raw texel stands for (ssao.wgsl screen_pixel)
                let at = floor((vec2f(t) + 0.5) / k);
                let expected = centre + dot(at - vec2f(c), slope);
                let w = saturate(1.0 - settings.depth_falloff * abs(s.g - expected) / centre);
                sum += w * s.r;
                weight += w;
            }
        }
        // Every texel of the window across an edge (a thin object at half size): the nearest one.
        let nearest = raw(vec2i(round(q)), rlast).r;
        ao = select(nearest, sum / weight, weight > 1e-3);
    }
    textureStore(ao_out, id.xy, vec4f(ao, 1.0, 1.0, 1.0));
}
