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

// The smaller of the backward and forward differences, per lane: the slope of the side without
// an edge.
fn one_sided4(before: vec4f, here: vec4f, after: vec4f) -> vec4f {
    let back = here - before;
    let fwd = after - here;
    return select(fwd, back, abs(back) < abs(fwd));
}

// The first raw texel of a pixel's window: pixels -2..+1 at full size (as CE5), else the 4 raw
// texels around its position q in raw texel coordinates each way.
fn window_first(c: vec2i, k: vec2f, same: bool) -> vec2i {
    let q = (vec2f(c) + 0.5) * k - 0.5;
    return select(vec2i(floor(q)) - 1, c - 2, same);
}

// One invocation per 2x2 block of pixels (lanes of a vec4: (0,0), (1,0), (0,1), (1,1)): their
// 4x4 windows overlap in a 5x5 tile of raw texels and their depth neighbourhoods in a 4x4 block
// less its corners, so the block loads 25 + 12 texels instead of 4 x (16 + 1 + 5). Each pixel
// still weighs exactly its own window (texels outside it weigh 0), in the same order.
@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(ao_out);
    let c0 = vec2i(id.xy) * 2;
    if (any(c0 >= vec2i(size))) { return; }
    let last = vec2i(size) - 1;
    let cx = vec4f(f32(c0.x), f32(c0.x + 1), f32(c0.x), f32(c0.x + 1));
    let cy = vec4f(f32(c0.y), f32(c0.y), f32(c0.y + 1), f32(c0.y + 1));
    // depths of the block (d11 d21 / d12 d22) and of its 8 edge neighbours
    let d11 = depth_at(c0, last);
    let d21 = depth_at(c0 + vec2i(1, 0), last);
    let d12 = depth_at(c0 + vec2i(0, 1), last);
    let d22 = depth_at(c0 + vec2i(1, 1), last);
    let centre = vec4f(d11, d21, d12, d22);
    let left = vec4f(depth_at(c0 + vec2i(-1, 0), last), d11, depth_at(c0 + vec2i(-1, 1), last), d12);
    let right = vec4f(d21, depth_at(c0 + vec2i(2, 0), last), d22, depth_at(c0 + vec2i(2, 1), last));
    let up = vec4f(depth_at(c0 + vec2i(0, -1), last), depth_at(c0 + vec2i(1, -1), last), d11, d21);
    let down = vec4f(d12, d22, depth_at(c0 + vec2i(0, 2), last), depth_at(c0 + vec2i(1, 2), last));
    var ao = vec4f(1.0);
    let ground = centre < vec4f(1.0);   // is_sky per lane
    if (any(ground)) {
        // The surface's depth slope per pixel from the smoother side of each axis (never across an
        // edge): a plane seen at a grazing angle changes depth fast from row to row, and comparing
        // with the plane's own depth there keeps its taps instead of leaving the pattern as bands.
        let sx = one_sided4(left, centre, right);
        let sy = one_sided4(up, centre, down);
        let rsize = textureDimensions(ssao_raw);
        let rlast = vec2i(rsize) - 1;
        let k = vec2f(rsize) / vec2f(size);            // raw texels per pixel (1, or 0.5)
        let same = all(rsize == size);
        let first = window_first(c0, k, same);
        // each pixel's window starts 0 or 1 texel after the block's first (k <= 1)
        let ox = vec4f(vec4i(0, window_first(c0 + vec2i(1, 0), k, same).x - first.x, 0,
                             window_first(c0 + vec2i(1, 1), k, same).x - first.x));
        let oy = vec4f(vec4i(0, 0, window_first(c0 + vec2i(0, 1), k, same).y - first.y,
                             window_first(c0 + vec2i(1, 1), k, same).y - first.y));
        // the raw texel each pixel falls back on (ssao.wgsl: its nearest), relative to `first`
        let nx = round((cx + 0.5) * k.x - 0.5) - f32(first.x);
        let ny = round((cy + 0.5) * k.y - 0.5) - f32(first.y);
        var sum = vec4f(0.0);
        var weight = vec4f(0.0);
        var nearest = vec4f(1.0);
        for (var y = 0; y < 5; y++) {
            let fy = vec4f(f32(y));
            let iny = fy >= oy & fy <= oy + 3.0;
            for (var x = 0; x < 5; x++) {
                let fx = vec4f(f32(x));
                let t = first + vec2i(x, y);
                let s = raw(t, rlast);
                // the screen pixel this raw texel stands for (ssao.wgsl screen_pixel)
                let at = floor((vec2f(t) + 0.5) / k);
                let expected = centre + (at.x - cx) * sx + (at.y - cy) * sy;
                let w = saturate(1.0 - settings.depth_falloff * abs(s.g - expected) / centre);
                let w_in = select(vec4f(0.0), w, iny & fx >= ox & fx <= ox + 3.0);
                sum += w_in * s.r;
                weight += w_in;
                nearest = select(nearest, vec4f(s.r), fx == nx & fy == ny);
            }
        }
        // Every texel of the window across an edge (a thin object at half size): the nearest one.
        ao = select(vec4f(1.0), select(nearest, sum / weight, weight > vec4f(1e-3)), ground);
    }
    textureStore(ao_out, c0, vec4f(ao.x, 1.0, 1.0, 1.0));
    if (c0.x + 1 < i32(size.x)) { textureStore(ao_out, c0 + vec2i(1, 0), vec4f(ao.y, 1.0, 1.0, 1.0)); }
    if (c0.y + 1 < i32(size.y)) { textureStore(ao_out, c0 + vec2i(0, 1), vec4f(ao.z, 1.0, 1.0, 1.0)); }
    if (all(c0 + 1 < vec2i(size))) { textureStore(ao_out, c0 + 1, vec4f(ao.w, 1.0, 1.0, 1.0)); }
}
