// Depth of field 2: one axis of a 9-tap Gaussian at half size (all four channels).
struct Params { amount: f32, focus: f32, near_ratio: f32, far_ratio: f32, sigma: f32, max_focus: f32 }

@group(0) @binding(1) var<uniform> params: Params;
@group(0) @binding(2) var src: texture_2d<f32>;
@group(0) @binding(3) var dst: texture_storage_2d<rgba16float, write>;

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(dst);
    if (any(id.xy >= size)) { return; }
    let last = vec2i(size) - 1;
    let s2 = 2.0 * params.sigma * params.sigma;
    var sum = vec4f(0.0);
    var wsum = 0.0;
    for (var i = -4; i <= 4; i++) {
        let w = exp(-f32(i * i) / s2);
        sum += w * textureLoad(src, clamp(vec2i(id.xy) + {{AXIS}} * i, vec2i(0), last), 0);
        wsum += w;
    }
    textureStore(dst, id.xy, sum / wsum);
}
