// Tessendorf waves on the GPU (docs/water.md#ocean_waves): the spectrum h~(k, t) evolved to the
// frame's time and turned into the 8 fields' Fourier coefficients, then synthesised by inverse
// FFTs of 64 points, rows first, then columns, one workgroup per row or column (radix 2,
// decimation in time, in workgroup memory). The same sums as numpy's ifft2 * N^2 in
// scene/ocean_spectrum.py, which stays as the reference the tests compare with.
#include "frame.wgsl"
#bindings

const N: u32 = 64u;
const LOG_N: u32 = 6u;
const PAIRS: u32 = 4u;   // the 8 fields dx, dy, dz, hxy | sx, sy, hxx, hyy as 4 vec4f of 2 complex each
const TAU: f32 = 6.283185307179586;

var<workgroup> line: array<vec4f, 256>;   // N points x PAIRS

fn cmul(a: vec2f, b: vec2f) -> vec2f {
    return vec2f(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x);
}

// Two complex numbers (xy, zw) times one.
fn cmul2(a: vec4f, t: vec2f) -> vec4f {
    return vec4f(cmul(a.xy, t), cmul(a.zw, t));
}

fn times_i(z: vec2f) -> vec2f {
    return vec2f(-z.y, z.x);
}

fn bit_reverse(i: u32) -> u32 {
    return reverseBits(i) >> (32u - LOG_N);
}

// The inverse FFT of the workgroup's line, in place: point i holds its bit-reversed input on
// entry and sum_u x[u] e^{+i 2 pi u i / N} on exit.
fn fft_line(i: u32) {
    for (var s = 1u; s <= LOG_N; s++) {
        let m = 1u << s;
        let half = m >> 1u;
        let j = i & (m - 1u);
        let jj = j & (half - 1u);
        let even = (i - j) + jj;
        let a = TAU * f32(jj) / f32(m);
        let sign = select(1.0, -1.0, j >= half);
        let w = vec2f(cos(a), sin(a)) * sign;
        var out: array<vec4f, 4>;
        for (var q = 0u; q < PAIRS; q++) {
            out[q] = line[even * PAIRS + q] + cmul2(line[(even + half) * PAIRS + q], w);
        }
        workgroupBarrier();
        for (var q = 0u; q < PAIRS; q++) {
            line[i * PAIRS + q] = out[q];
        }
        workgroupBarrier();
    }
}

// The fields' coefficients at one wave vector (column kx index, row ky index, FFT order):
// -i k^ h~ chop (dx, dy), h~ (dz), -kx ky hs (hxy); i k h~ (sx, sy), -kx^2 hs, -ky^2 hs (hxx, hyy),
// with h~ = h0 e^{iwt} + conj(h0(-k)) e^{-iwt} and hs the curvature's low-passed h~.
fn coefficients(k: u32, q: u32) -> vec4f {
    let a = spectrum[2u * k];        // h0 (re, im), conj(h0(-k)) (re, im)
    let b = spectrum[2u * k + 1u];   // kx, ky, omega, the curvature's low-pass weight
    let w = b.z * frame.cam.w;
    let e = vec2f(cos(w), sin(w));
    let h = cmul(a.xy, e) + cmul(a.zw, vec2f(e.x, -e.y));
    let kl = length(b.xy);
    let inv_k = select(1.0, 1.0 / kl, kl > 0.0);
    let hs = h * b.w;
    switch q {
        case 0u: { return vec4f(-times_i(h) * (b.x * inv_k * settings.chop), -times_i(h) * (b.y * inv_k * settings.chop)); }
        case 1u: { return vec4f(h, -hs * (b.x * b.y)); }
        case 2u: { return vec4f(times_i(h) * b.x, times_i(h) * b.y); }
        default: { return vec4f(-hs * (b.x * b.x), -hs * (b.y * b.y)); }
    }
}

// Workgroup = one row (fixed ky): the coefficients, then the FFT over kx.
@compute @workgroup_size(64)
fn rows_main(@builtin(local_invocation_index) i: u32, @builtin(workgroup_id) g: vec3u) {
    let k = g.x * N + bit_reverse(i);
    for (var q = 0u; q < PAIRS; q++) {
        line[i * PAIRS + q] = coefficients(k, q);
    }
    workgroupBarrier();
    fft_line(i);
    for (var q = 0u; q < PAIRS; q++) {
        rows[(g.x * N + i) * PAIRS + q] = line[i * PAIRS + q];
    }
}

// Workgroup = one column (fixed x): the FFT over ky; the real parts, scaled to the RMS height.
@compute @workgroup_size(64)
fn columns_main(@builtin(local_invocation_index) i: u32, @builtin(workgroup_id) g: vec3u) {
    let j = bit_reverse(i);
    for (var q = 0u; q < PAIRS; q++) {
        line[i * PAIRS + q] = rows[(j * N + g.x) * PAIRS + q];
    }
    workgroupBarrier();
    fft_line(i);
    let b = i * PAIRS;
    let d = vec4f(line[b].x, line[b].z, line[b + 1u].x, line[b + 1u].z);
    let s = vec4f(line[b + 2u].x, line[b + 2u].z, line[b + 3u].x, line[b + 3u].z);
    let p = vec2i(i32(g.x), i32(i));
    textureStore(displacement_out, p, d * settings.height);
    textureStore(slope_out, p, s * settings.height);
}
