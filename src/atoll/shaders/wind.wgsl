// Vegetation wind (GPU Gems 3 ch. 16, as docs/vegetation.md#vegetation states it): detail
// bending of branches and leaf edges from the stiffness vertex colours, then main bending of the
// whole plant. Pure functions of their arguments, so the prepass, the shadow maps, the main pass
// and the tests run the identical maths. `p` is relative to the plant's base, world-oriented, Z up.

fn wind_smooth_curve(x: vec4f) -> vec4f {
    return x * x * (3.0 - 2.0 * x);
}

fn wind_triangle_wave(x: vec4f) -> vec4f {
    return abs(fract(x + 0.5) * 2.0 - 1.0);
}

// Per-instance gust: the wind vector each plant bends under, varying slowly with time and the
// plant's own phase (so neighbours do not sway in lockstep). strength 0 gives exactly zero.
fn wind_gust(dir: vec2f, strength: f32, t: f32, phase: f32) -> vec2f {
    let g = 0.72 + 0.22 * sin(t * 1.1 + phase * 6.2832) + 0.06 * sin(t * 2.9 + phase * 17.0);
    return dir * strength * g;
}

// Detail bending. stiff = vertex colour: r leaf-edge stiffness, g branch phase, b branch stiffness.
// Amplitudes scale with the wind strength (no wind: rest pose); vertices at the base never move.
fn wind_detail(p: vec3f, n: vec3f, stiff: vec3f, obj_phase: f32, t: f32, strength: f32,
               freq: f32, leaf_amp: f32, branch_amp: f32) -> vec3f {
    let branch_phase = stiff.g + obj_phase;
    let vtx_phase = dot(p, vec3f(branch_phase));
    var waves = fract((vec4f(t) + vec4f(vtx_phase, vtx_phase, branch_phase, branch_phase))
                      * vec4f(1.975, 0.793, 0.375, 0.193)) * 2.0 - 1.0;
    waves = wind_smooth_curve(wind_triangle_wave(waves * freq));
    let sum = waves.xz + waves.yw;
    // our choice: a ground anchor over the lowest 0.5 m, so the plant's foot stays put whatever the paint
    let anchor = clamp(p.z * 2.0, 0.0, 1.0) * strength;
    var q = p;
    q.x += sum.x * stiff.r * leaf_amp * n.x * anchor;
    q.y += sum.x * stiff.r * leaf_amp * n.y * anchor;
    q.z += sum.y * (1.0 - stiff.b) * branch_amp * anchor;
    return q;
}

// Main bending: the whole plant leans with the wind, more the higher a vertex is; renormalising
// keeps every vertex's distance from the base (no stretching). Grass skips it (renorm = 0).
fn wind_main(p: vec3f, wind: vec2f, bend_scale: f32, renorm: f32) -> vec3f {
    let len = length(p);
    var b = max(p.z, 0.0) * bend_scale + 1.0;
    b = b * b;
    b = b * b - b;
    var q = p;
    q.x += wind.x * b;
    q.y += wind.y * b;
    // (skipped without wind: the rest pose stays bit-exact, not rounded through normalize)
    if (renorm > 0.5 && len > 0.0 && any(wind != vec2f(0.0))) {
        q = normalize(q) * len;
    }
    return q;
}
