// Impostor atlas bake (start-up): each species' real mesh seen from several directions around it,
// level and raised, and from above, orthographic, into one atlas tile per view: albedo + coverage, the normal
// in the plant's own frame (a crown's own, a leaf card's side seen) + translucency (1 leaf, 0 bark), and the baked AO and
// the depth toward the bake camera. AO stays apart from the albedo because the mesh applies it
// to the ambient light only; the depth puts the impostor's pixels where the mesh's would be, for
// the depth-based shadow mask, the screen AO and the shadow maps.

struct BakeView {
    dir: vec4f,      // xy: direction from the plant toward the bake camera; z = 1: from above; w = 1: normals flipped to the side seen
    extent: vec4f,   // x: half-width m, y: height m, z: sin of the elevation of a side view's camera (0 level)
}

@group(0) @binding(0) var<uniform> bake: BakeView;
@group(0) @binding(1) var leaf_tex: texture_2d_array<f32>;
@group(0) @binding(2) var leaf_sampler: sampler;

struct BakeIn {
    @location(0) position: vec3f,
    @location(1) normal: vec3f,
    @location(2) uv: vec3f,
    @location(3) color: vec4f,
}

struct BakeOut {
    @builtin(position) clip: vec4f,
    @location(0) normal: vec3f,
    @location(1) uv: vec3f,
    @location(2) ao: f32,
    @location(3) depth: f32,   // 0..1 toward the bake camera (foliage.wgsl impostor_offset decodes it)
}

// A side view's camera looks along -d, d = (f cos e, sin e) toward it, e its elevation: the tile's
// height spans u = z cos e - (p.f) sin e from -R sin e to H cos e + R sin e (the card
// foliage.wgsl impostor_vertex draws for it), and the depth is the offset along d, s = p.d, as
// (s + R) / (2 R + H sin e) (level: 0.5 + 0.5 (p.f) / R).
@vertex
fn vs_main(v: BakeIn) -> BakeOut {
    let f = bake.dir.xy;
    let right = vec2f(-f.y, f.x);
    let r = bake.extent.x;
    let h = bake.extent.y;
    let se = bake.extent.z;
    let ce = sqrt(1.0 - se * se);
    let ahead = dot(v.position.xy, f);
    let u = v.position.z * ce - ahead * se;
    var x = dot(v.position.xy, right) / r;
    var y = (u + r * se) / (h * ce + 2.0 * r * se) * 2.0 - 1.0;
    let along = ahead * ce + v.position.z * se;
    var toward = along / (2.0 * r + h);
    var depth = (along + r) / (2.0 * r + h * se);
    if (bake.dir.z > 0.5) {
        // From above: plant x right, plant y up the tile, the highest leaves nearest; the depth
        // is the height over the impostor's height
        x = v.position.x / r;
        y = v.position.y / r;
        toward = v.position.z / h * 2.0 - 1.0;
        depth = v.position.z / h;
    }
    var out: BakeOut;
    out.clip = vec4f(x, y, 0.5 - 0.5 * toward, 1.0);
    out.normal = v.normal;
    out.uv = v.uv;
    out.ao = v.color.a;
    out.depth = clamp(depth, 0.0, 1.0);
    return out;
}

struct BakeTargets {
    @location(0) albedo: vec4f,
    @location(1) normal: vec4f,
    @location(2) extra: vec4f,   // r: baked AO, g: depth toward the bake camera
}

@fragment
fn fs_main(in: BakeOut) -> BakeTargets {
    let tex = textureSample(leaf_tex, leaf_sampler, in.uv.xy, i32(in.uv.z + 0.5));
    if (tex.a < 0.5) {
        discard;
    }
    // Crowns (palm, tree: normals out of the crown) keep their own normal, continuous over the
    // crown; the drawing flips it toward the eye as the mesh does. Flipped toward the bake camera
    // it jumped at the crown's rim, the filtered texels there blended both sides into a normal
    // neither has, and an eye a few degrees off the bake's saw the other side (a palm 23/255
    // brighter than its mesh at the switch). Leaf cards (bush, fern) face every way: there the
    // side seen is the continuous one.
    var n = normalize(in.normal);
    let se = bake.extent.z;
    let seen = select(vec3f(bake.dir.xy * sqrt(1.0 - se * se), se), bake.dir.xyz, bake.dir.z > 0.5);
    if (bake.dir.w > 0.5 && dot(n, seen) < 0.0) {
        n = -n;
    }
    var out: BakeTargets;
    out.albedo = vec4f(tex.rgb, 1.0);
    out.normal = vec4f(n * 0.5 + 0.5, select(1.0, 0.0, in.uv.z > 3.5));
    out.extra = vec4f(in.ao, in.depth, 0.0, 1.0);
    return out;
}
