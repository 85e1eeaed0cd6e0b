// Stage 2: one workgroup reduces the 64x64 sums to the geometric mean (the 1x1 average), then
// moves the adapted luminance toward it: L_a += (L - L_a) (1 - exp(-speed dt)); a first frame,
// a single render (dt < 0) or a broken previous value starts converged. Writes the exposure too.
#include "exposure.wgsl"
#bindings

struct Step { dt: f32, _a: f32, _b: f32, _c: f32 }        // dt < 0: converge at once
struct State { adapted: f32, valid: f32 }                 // persists between frames

var<workgroup> part: array<vec2f, 256>;

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) i: u32) {
    let grid = textureDimensions(sums);
    let cells = grid.x * grid.y;
    var acc = vec2f(0.0);
    for (var c = i; c < cells; c += 256u) {
        acc += textureLoad(sums, vec2u(c % grid.x, c / grid.x), 0).rg;
    }
    part[i] = acc;
    workgroupBarrier();
    for (var s = 128u; s > 0u; s >>= 1u) {
        if (i < s) { part[i] += part[i + s]; }
        workgroupBarrier();
    }
    if (i != 0u) { return; }
    var avg = exp(part[0].x / max(part[0].y, 1.0));
    if (part[0].y < 1.0 || !is_finite(avg)) { avg = 1.0; }   // no valid pixel: a neutral 1
    var adapted = avg;
    let prev = state.adapted;
    if (step.dt >= 0.0 && state.valid > 0.5 && is_finite(prev) && prev > 0.0) {
        adapted = prev + (avg - prev) * (1.0 - exp(-settings.speed * step.dt));
    }
    state.adapted = adapted;
    state.valid = 1.0;
    let k = scene_key(adapted);
    let e = auto_exposure(adapted, settings.min_exposure, settings.max_exposure);
    textureStore(avg_out, vec2u(0u), vec4f(avg, 0.0, 0.0, 1.0));
    textureStore(adapted_out, vec2u(0u), vec4f(adapted, e, k, avg));
}
