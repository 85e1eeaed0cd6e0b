// The terrain's base colour from its material weights (sand, grass, rock) and world position:
// shared by the main pass, the reflection pass and the caustics (the terrain's second pass).
#include "noise.wgsl"

fn terrain_albedo(w: vec4f, p: vec3f) -> vec3f {
    let n1 = fbm2(p.xy * 0.35);
    let n2 = value_noise2(p.xy * 3.1);
    let sand = vec3f(0.78, 0.70, 0.52) * (0.88 + 0.18 * n1);
    let grass = mix(vec3f(0.16, 0.30, 0.06), vec3f(0.30, 0.36, 0.10), n1) * (0.85 + 0.3 * n2);
    let rock = vec3f(0.36, 0.34, 0.31) * (0.75 + 0.35 * n1 + 0.1 * n2);
    let s = w.x + w.y + w.z;
    return (w.x * sand + w.y * grass + w.z * rock) / max(s, 1e-4);
}
