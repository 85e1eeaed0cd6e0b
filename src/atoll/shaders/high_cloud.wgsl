// The high cloud plane's density trace (CryEngine's DistanceClouds), shared by the plane itself
// (passes/high_clouds, 8 taps) and its reflection in the water (passes/reflection, fewer taps of
// a longer stride: the same reach). Every tap is a trilinear textureSampleGrad with the pixel's
// uv footprint (dx, dy) on the density's mip chain (the prefilter: docs/sky.md#high_clouds).
// Returns (opacity T(uv), c = 2^-(attenuation * 8 / taps * sum of the taps toward the light)).
fn high_cloud_trace(tex: texture_2d<f32>, samp: sampler, uv: vec2f, dx: vec2f, dy: vec2f, to_light: vec2f,
                    step: f32, taps: i32, attenuation: f32) -> vec2f {
    let opacity = textureSampleGrad(tex, samp, uv, dx, dy).r;
    let stride = step * 8.0 / f32(taps);
    var sum = 0.0;
    for (var i = 0; i < taps; i++) {
        sum += textureSampleGrad(tex, samp, uv + f32(i) * to_light * stride, dx, dy).r;
    }
    return vec2f(opacity, exp2(-attenuation * sum * 8.0 / f32(taps)));
}

// The plane's uv where a ray from `eye` along `dir` meets it at `height` (tile: metres per
// repeat; wind: metres of drift), dir.z clamped so the horizon stays finite.
fn high_cloud_uv(eye: vec3f, dir: vec3f, height: f32, tile: f32, wind: vec2f) -> vec2f {
    let t = (height - eye.z) / max(dir.z, 1e-3);
    return (eye.xy + dir.xy * t + wind) / tile;
}

// The trace's footprint in pixels: `near` where a texel covers a pixel or more (overhead, where
// the gaps between the cirrus must stay clear), rising to `far` from 2 to ~6 texels per pixel or
// more (low in the sky, where the detail is finer than a pixel and shimmers as the view turns).
fn high_cloud_prefilter(dx: vec2f, dy: vec2f, texels: f32, near: f32, far: f32) -> f32 {
    let rho = max(length(dx), length(dy)) * texels;   // texels per pixel, the longer axis
    return mix(near, far, smoothstep(1.0, 2.5, log2(max(rho, 1e-6))));
}
