// Impostor atlas bake (start-up): each species' real mesh seen from several directions around it
// and from above, orthographic, into one atlas tile per view: albedo x baked AO + coverage, and
// the visible side's normal in the plant's own frame + translucency (1 leaf, 0 bark).

struct BakeView {
    dir: vec4f,      // xy: direction from the plant toward the bake camera; z = 1: from above
    extent: vec4f,   // x: half-width m, y: height m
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
}

@vertex
fn vs_main(v: BakeIn) -> BakeOut {
    let f = bake.dir.xy;
    let right = vec2f(-f.y, f.x);
    var x = dot(v.position.xy, right) / bake.extent.x;
    var y = v.position.z / bake.extent.y * 2.0 - 1.0;
    var toward = dot(v.position.xy, f) / (2.0 * bake.extent.x + bake.extent.y);
    if (bake.dir.z > 0.5) {
        // From above: plant x right, plant y up the tile, the highest leaves nearest.
        x = v.position.x / bake.extent.x;
        y = v.position.y / bake.extent.x;
        toward = v.position.z / bake.extent.y * 2.0 - 1.0;
    }
    var out: BakeOut;
    out.clip = vec4f(x, y, 0.5 - 0.5 * toward, 1.0);
    out.normal = v.normal;
    out.uv = v.uv;
    out.ao = v.color.a;
    return out;
}

struct BakeTargets {
    @location(0) albedo: vec4f,
    @location(1) normal: vec4f,
}

@fragment
fn fs_main(in: BakeOut) -> BakeTargets {
    let tex = textureSample(leaf_tex, leaf_sampler, in.uv.xy, i32(in.uv.z + 0.5));
    if (tex.a < 0.5) {
        discard;
    }
    var n = normalize(in.normal);
    if (dot(n, bake.dir.xyz) < 0.0) {
        n = -n;   // the side the bake camera sees
    }
    var out: BakeTargets;
    out.albedo = vec4f(tex.rgb * in.ao, 1.0);
    out.normal = vec4f(n * 0.5 + 0.5, select(1.0, 0.0, in.uv.z > 3.5));
    return out;
}
