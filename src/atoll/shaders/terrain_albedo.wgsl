// The terrain's base colour from its material weights (sand, grass, rock; w: forest cover) and
// world position: shared by the main pass, the reflection pass and the caustics (the terrain's
// second pass). Sand turns to wet sand near the waterline and grass to forest floor where the
// vegetation density (the one Terrain AO's canopy comes from) is high. The colour noise is
// projected biplanar by the normal so cliffs take it from the side instead of streaking.
#include "noise.wgsl"

// Biplanar projection (the two planes facing the normal most; cheaper than triplanar on the
// software rasteriser, which runs every branch): `major`/`minor` select the plane per pixel
// (0: yz, x-facing; 1: xz, y-facing; 2: xy, up), `w` their weights. The second plane's weight
// reaches 0 before it changes, so the blend is continuous; most ground reads the top plane only.
struct Planes {
    major: i32,
    minor: i32,
    w: vec2f,
}

fn terrain_planes(n: vec3f) -> Planes {
    let a = abs(n);
    let ma = select(select(0, 1, a.y > a.x), 2, a.z > max(a.x, a.y));
    let mi = select(select(0, 1, a.y < a.x), 2, a.z < min(a.x, a.y));
    let me = 3 - ma - mi;
    let wa = a[ma];
    let we = a[me];
    // Remapped so the median axis weighs 0 where it equals the minor axis (at most 1/sqrt(2)
    // of the unit normal's horizontal part) and sharpened.
    var w = clamp((vec2f(wa, we) - 0.5773) / (1.0 - 0.5773), vec2f(0.0), vec2f(1.0));
    w = w * w * w * w;
    w = w / max(w.x + w.y, 1e-6);
    return Planes(ma, me, w);
}

// How many planes weigh: 1 where the minor plane's weight is 0.
fn plane_count(pl: Planes) -> i32 {
    return select(1, 2, pl.w.y > 0.0);
}

// A position's coordinates in plane k (offset per plane so planes do not echo each other).
fn plane_uv(p: vec3f, k: i32) -> vec2f {
    return select(select(p.yz + vec2f(41.0, 17.0), p.xz + vec2f(-23.0, 59.0), k == 1), p.xy, k == 2);
}

// One plane's noise: broad (0.35 / m) and fine (3.1 / m), in 0..1.
fn terrain_plane_noise(q: vec2f) -> vec2f {
    return vec2f(fbm2(q * 0.35), value_noise2(q * 3.1));
}

// The two planes' noise blended by their weights; the spread rescaled by 1 / |w| so a blend of
// two independent noises keeps the contrast of one.
// The minor plane only where it weighs, in a loop: lavapipe ends a loop for a group of pixels
// once no lane goes on, so ground that faces one plane (most of it) skips the second noise; an
// `if` would run it for all.
fn terrain_noise(p: vec3f, pl: Planes) -> vec2f {
    var s = vec2f(0.0);
    for (var i = 0; i < plane_count(pl); i++) {
        s += select(pl.w.x, pl.w.y, i == 1) * (terrain_plane_noise(plane_uv(p, select(pl.major, pl.minor, i == 1))) - 0.5);
    }
    return clamp(0.5 + s * inverseSqrt(dot(pl.w, pl.w)), vec2f(0.0), vec2f(1.0));
}

// The five ground layers' weights (sum 1): dry sand, wet sand, grass, forest floor in `a`, rock.
struct GroundWeights {
    a: vec4f,
    rock: f32,
}

fn ground_weights(m: vec4f, p: vec3f, jitter: f32) -> GroundWeights {
    let s = max(m.x + m.y + m.z, 1e-4);
    // Wet up to ~0.9 m above the sea (the swash), the line broken up by the broad noise.
    let wet = 1.0 - smoothstep(0.2, 0.9, p.z + 0.6 * (jitter - 0.5));
    let forest = smoothstep(0.3, 0.75, m.w + 0.4 * (jitter - 0.5));
    return GroundWeights(vec4f(m.x * (1.0 - wet), m.x * wet, m.y * (1.0 - forest), m.y * forest) / s, m.z / s);
}

// The grass layer's colour from the noise (also the far grass blades', foliage: they fade into it).
fn grass_layer(nz: vec2f) -> vec3f {
    return mix(vec3f(0.16, 0.30, 0.06), vec3f(0.30, 0.36, 0.10), nz.x) * (0.85 + 0.3 * nz.y);
}

// The grass layer's colour on level ground at p.
fn ground_grass_albedo(p: vec3f) -> vec3f {
    return grass_layer(terrain_noise(p, terrain_planes(vec3f(0.0, 0.0, 1.0))));
}

fn terrain_base(g: GroundWeights, nz: vec2f) -> vec3f {
    let n1 = nz.x;
    let n2 = nz.y;
    let sand = vec3f(0.78, 0.70, 0.52) * (0.88 + 0.18 * n1);
    let wet = vec3f(0.52, 0.44, 0.32) * (0.9 + 0.16 * n1);
    let grass = grass_layer(nz);
    let forest = mix(vec3f(0.07, 0.12, 0.03), vec3f(0.12, 0.16, 0.05), n1) * (0.85 + 0.3 * n2);
    let rock = vec3f(0.36, 0.34, 0.31) * (0.75 + 0.35 * n1 + 0.1 * n2);
    return g.a.x * sand + g.a.y * wet + g.a.z * grass + g.a.w * forest + g.rock * rock;
}

// The base colour of a surface with unit normal n (triplanar noise).
fn terrain_albedo_n(m: vec4f, p: vec3f, n: vec3f) -> vec3f {
    let nz = terrain_noise(p, terrain_planes(n));
    return terrain_base(ground_weights(m, p, nz.x), nz);
}

// The base colour seen from above (passes without the normal at hand: the reflection).
fn terrain_albedo(m: vec4f, p: vec3f) -> vec3f {
    return terrain_albedo_n(m, p, vec3f(0.0, 0.0, 1.0));
}
