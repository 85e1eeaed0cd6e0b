// Shared shadow lookups: a rotated PCF kernel over depth maps, the VSM Chebyshev bound with
// light-bleeding reduction, and cube-face selection for point lights in an unfolded atlas.
// Conventions (scene/light_space.py): clip = M * [p, 1], uv = (x / 2 + 1/2, 1/2 - y / 2).

// An 8-tap disc (Vogel spiral: radius sqrt((i + 1/2) / 8), golden-angle steps), rotated per
// pixel so the banding of a fixed kernel turns into fine noise (the report's rotated kernel).
const PCF_TAPS: i32 = 8;
const PCF_DISC = array<vec2f, 8>(
    vec2f(0.2500, 0.0000), vec2f(-0.3193, 0.2925), vec2f(0.0489, -0.5569), vec2f(0.4024, 0.5249),
    vec2f(-0.7385, -0.1306), vec2f(0.6996, -0.4450), vec2f(-0.2340, 0.8705), vec2f(-0.4463, -0.8593),
);

// A per-pixel rotation (cos, sin) from interleaved gradient noise: a stable pattern per pixel.
fn pcf_rotation(pixel: vec2u) -> vec2f {
    let a = 6.2831853 * fract(52.9829189 * fract(dot(vec2f(pixel), vec2f(0.06711056, 0.00583715))));
    return vec2f(cos(a), sin(a));
}

fn rotate_tap(i: i32, rot: vec2f) -> vec2f {
    let t = PCF_DISC[i];
    return vec2f(t.x * rot.x - t.y * rot.y, t.x * rot.y + t.y * rot.x);
}

// A receiver's bias against acne for a directional light, per cascade (texel_m: the cascade's
// metres per texel): the lookup point moves along the geometric normal by `normal_texels` texels
// scaled by sin(theta), theta the angle between the normal and the light (0 where the surface faces
// the light, a texel's reach where it grazes it), and the compared depth moves toward the light by
// `slope_texels` texels times tan(theta), clamped at 8 (a texel's footprint on the slope spans
// tan(theta) texels of depth). Returns (offset to add to P, depth bias in metres).
fn slope_normal_bias(n: vec3f, l: vec3f, texel_m: f32, normal_texels: f32, slope_texels: f32) -> vec4f {
    let c = clamp(dot(n, l), 0.05, 1.0);
    let s = sqrt(1.0 - c * c);
    return vec4f(n * (normal_texels * texel_m * s), slope_texels * texel_m * min(s / c, 8.0));
}

fn clip_to_uv(c: vec2f) -> vec2f {
    return vec2f(0.5 + 0.5 * c.x, 0.5 - 0.5 * c.y);
}

// Fraction of the kernel lit: each tap is a hardware 2x2 comparison (lit where ref <= stored).
// `taps` is 8, 4 (every other disc point: the same footprint, half the cost) or 0 (nothing to
// look up: returns 1). A tap count rather than a branch, because lavapipe executes the texture
// taps of both sides of a branch, while a loop stops once every lane of the group is done.
fn pcf_array(maps: texture_depth_2d_array, cmp: sampler_comparison, uv: vec2f, layer: i32, ref_depth: f32,
             radius_uv: vec2f, rot: vec2f, taps: i32) -> f32 {
    let step = PCF_TAPS / max(taps, 1);
    var lit = 0.0;
    for (var j = 0; j < taps; j++) {
        lit += textureSampleCompareLevel(maps, cmp, uv + rotate_tap(j * step, rot) * radius_uv, layer, ref_depth);
    }
    return select(1.0, lit / f32(max(taps, 1)), taps > 0);
}

// The same over a 2D atlas, taps clamped into one tile [lo, hi] so they never read a neighbour.
fn pcf_tile(map: texture_depth_2d, cmp: sampler_comparison, uv: vec2f, ref_depth: f32, radius_uv: vec2f,
            rot: vec2f, lo: vec2f, hi: vec2f, taps: i32) -> f32 {
    let step = PCF_TAPS / max(taps, 1);
    var lit = 0.0;
    for (var j = 0; j < taps; j++) {
        lit += textureSampleCompareLevel(map, cmp, clamp(uv + rotate_tap(j * step, rot) * radius_uv, lo, hi),
                                         ref_depth);
    }
    return select(1.0, lit / f32(max(taps, 1)), taps > 0);
}

// Chebyshev's one-sided bound on the fraction of light reaching depth z, from the moments
// (E[z], E[z^2]) of the occluders' depths around the lookup (Donnelly & Lauritzen).
fn chebyshev_upper_bound(moments: vec2f, z: f32, min_variance: f32) -> f32 {
    if (z <= moments.x) {
        return 1.0;
    }
    let variance = max(moments.y - moments.x * moments.x, min_variance);
    let d = z - moments.x;
    return variance / (variance + d * d);
}

// Light bleeding (a lit halo where two occluders overlap) lives in the low tail of the bound:
// cut it off and stretch the rest back to 0..1.
fn reduce_light_bleeding(p: f32, amount: f32) -> f32 {
    return clamp((p - amount) / max(1.0 - amount, 1e-4), 0.0, 1.0);
}

fn vsm_visibility(moments: vec2f, z: f32, min_variance: f32, bleed: f32) -> f32 {
    return reduce_light_bleeding(chebyshev_upper_bound(moments, z, min_variance), bleed);
}

// Cube face of a direction by its largest component: 0 +X, 1 -X, 2 +Y, 3 -Y, 4 +Z, 5 -Z.
fn cube_face(d: vec3f) -> u32 {
    let a = abs(d);
    if (a.x >= a.y && a.x >= a.z) {
        return select(0u, 1u, d.x < 0.0);
    }
    if (a.y >= a.z) {
        return select(2u, 3u, d.y < 0.0);
    }
    return select(4u, 5u, d.z < 0.0);
}

// A point light's shadow at p from its faces in the atlas (scene/light_space.py cube faces, laid
// out 3 x 2 per light, light `index` in tile rows 2 * index and 2 * index + 1). `face` is normally
// cube_face(p - light); tests pass a neighbouring face to compare both sides of a cube edge.
// light: (position, radius); sizes: (face texels, tile texels); depth stored: distance / radius.
fn cube_atlas_shadow(atlas: texture_depth_2d, cmp: sampler_comparison, face_view_proj: mat4x4f, light: vec4f,
                     sizes: vec2f, index: i32, face: u32, p: vec3f, bias_m: f32, radius_texels: f32,
                     rot: vec2f, taps: i32) -> f32 {
    let c = face_view_proj * vec4f(p, 1.0);
    let tile = sizes.y;
    let origin = vec2f(f32(face % 3u), f32(2 * index) + f32(face / 3u)) * tile;
    let size = vec2f(textureDimensions(atlas));
    let uv = (origin + clip_to_uv(c.xy / c.w) * tile) / size;
    let ref_depth = (distance(p, light.xyz) - bias_m) / light.w;
    return pcf_tile(atlas, cmp, uv, ref_depth, vec2f(radius_texels) / size, rot, (origin + 0.5) / size,
                    (origin + tile - 0.5) / size, taps);
}
