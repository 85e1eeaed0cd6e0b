// One direction of a separable Gaussian: weights[0..2r] (normalised to sum 1 on the CPU) over
// texels -r..r along `dir`, clamped at the edges (so a constant image stays constant).
struct Blur { dir: vec2i, radius: i32, _p: i32 }

fn blur_at(src: texture_2d<f32>, p: vec2i, b: Blur) -> vec3f {
    let last = vec2i(textureDimensions(src)) - 1;
    var acc = vec3f(0.0);
    for (var i = -b.radius; i <= b.radius; i++) {
        let q = clamp(p + b.dir * i, vec2i(0), last);
        acc += textureLoad(src, q, 0).rgb * weights[i + b.radius];
    }
    return acc;
}
