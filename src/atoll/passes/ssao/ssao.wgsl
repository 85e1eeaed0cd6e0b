// Crysis SSAO (crysis-techniques.md section 2): sky access from depth alone, over a full sphere.
// Output rgba8unorm: R = the AO term, G B A = the centre's linear depth as 24-bit fixed point,
// high byte first: the blur then needs one 4-byte load per tap (an rg32float load costs 2.5x).
#include "fullscreen.wgsl"
#bindings


// The kernel and the 4x4 rotation vectors (pass.py: KERNEL, ROTATIONS) in a uniform buffer:
// indexing a constant array per pixel is several times slower on lavapipe.
struct Kernel {
    rot: array<vec4f, 16>,      // row-major from the top row: texel (x & 3, y & 3) of the pixel
    dirs: array<vec4f, 8>,      // the 8 cube corners, the k-th scaled by 0.025 * 0.875 * k
}

const OUT_OF_RANGE = 0.55;   // what a tap too far in depth to judge counts as

var<private> centre_depth: f32;
var<private> range_scale: f32;
var<private> softness: f32;


// The downscaled depth at a UV, never from outside the screen. Bilinear where r32float filters
// (a grazing plane's depth then follows the ray end smoothly; nearest texels leave bands), else
// the nearest texel, clamped.
fn tap_depth(uv: vec2f) -> f32 {
    return {{TAP}}(uv);
}

fn tap_depth_filtered(uv: vec2f) -> f32 {
    return textureSampleLevel(ao_depth, depth_sampler, uv, 0.0).r;
}

fn tap_depth_nearest(uv: vec2f) -> f32 {
    let size = vec2i(textureDimensions(ao_depth));
    let texel = clamp(vec2i(floor(uv * vec2f(size))), vec2i(0), size - 1);
    return textureLoad(ao_depth, texel, 0).r;
}

// One ray end: lit when it lies in front of the surface seen there. A tap whose surface is far
// in depth from the centre is out of range and tends to 0.55; nearer ones (potential occluders)
// go out of range twice as fast, so a distant foreground object does not darken the background.
fn tap(uv: vec2f, offset: vec3f) -> f32 {
    let delta = centre_depth - (tap_depth(uv + offset.xy) + offset.z);
    let x = delta * range_scale;
    let invalid = (saturate(abs(x)) + saturate(x)) * 0.5;
    return mix(saturate(-delta * softness), OUT_OF_RANGE, invalid);
}

fn pack_raw(ao: f32, d: f32) -> vec4f {
    let q = u32(round(saturate(d) * 16777215.0));
    return vec4f(ao, vec3f(vec3u(q >> 16u, (q >> 8u) & 255u, q & 255u)) / 255.0);
}

// The screen pixel a raw texel stands for: itself at full size; at half size the lower right
// of its 2x2 block (the one nearest the block's centre from below), whose depth the raw stores.
fn screen_pixel(id: vec2u, size: vec2u, full: vec2u) -> vec2u {
    return min(vec2u(floor((vec2f(id) + 0.5) * vec2f(full) / vec2f(size))), full - 1u);
}

// A full-screen fragment pass over ssao_raw (cheaper than compute with a storage write on lavapipe).
@fragment
fn fs_main(in: FullscreenOut) -> @location(0) vec4f {
    let id = vec2u(in.position.xy);
    let full = textureDimensions(linear_depth);
    let size = scaled_size(full, settings.scale);   // ssao_raw's
    let px = screen_pixel(id.xy, size, full);
    let d = textureLoad(linear_depth, px, 0).r;
    if (is_sky(d)) {
        return pack_raw(1.0, d);
    }
    let far = frame.cam.y;
    let dm = d * far;
    // Sample area in metres: shrinks closer than ~5 m, grows with distance.
    var s = vec3f(settings.radius, settings.radius, settings.radius_z) * saturate(dm / 5.3) * (1.0 + dm / 8.0);
    range_scale = far / s.z * 0.85;
    s = vec3f(s.xy / dm, s.z * 2.0 / far);     // to screen UV (constant world size) and depth units
    softness = 64.0 / s.z;
    centre_depth = d;

    let uv = pixel_uv(px, full);
    let r = kernel.rot[(id.y & 3u) * 4u + (id.x & 3u)].xyz;   // the pattern repeats every 4 raw texels
    let hq = settings.taps > 12.0;
    var sum = 0.0;
    for (var i = 0; i < 8; i++) {
        let k = kernel.dirs[i].xyz;
        let o = (k - 2.0 * r * dot(r, k)) * s;   // reflect the kernel vector about the texel's vector
        sum += tap(uv, o);
        if (hq) { sum += tap(uv, o * 0.5); }
    }
    let n = select(8.0, 16.0, hq);
    // x2: a flat open surface has half of the sphere blocked and should read about 1.
    let ao = saturate(mix(0.9, 2.0 * sum / n - settings.bias, settings.amount));
    return pack_raw(ao, d);
}
