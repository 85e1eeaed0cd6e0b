// Automatic exposure from the adapted (geometric-mean) luminance, CryEngine's legacy way:
// scene key k = 1.03 - 2 / (2 + log2(L + 1)) (Krawczyk's estimate: dark scenes get a low key,
// bright ones a high key), exposure = clamp(k / L, lo, hi).
fn scene_key(l: f32) -> f32 {
    return 1.03 - 2.0 / (2.0 + log2(max(l, 0.0) + 1.0));
}

fn auto_exposure(l: f32, lo: f32, hi: f32) -> f32 {
    return clamp(scene_key(l) / max(l, 1e-6), lo, hi);
}

// True for a finite float (not NaN, not +-Inf): the exponent bits are not all ones.
fn is_finite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u;
}
