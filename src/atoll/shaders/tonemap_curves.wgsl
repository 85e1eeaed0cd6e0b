// Filmic tone curve for the resolve: Hable's rational toe-and-shoulder curve (the "Uncharted 2"
// operator: shoulder A, linear B, angle C, toe D, numerator E, denominator F), normalised so that
// `white` maps to 1. Monotonic for x >= 0; clamped to [0, 1].
const FILMIC_A: f32 = 0.15;
const FILMIC_B: f32 = 0.50;
const FILMIC_C: f32 = 0.10;
const FILMIC_D: f32 = 0.20;
const FILMIC_E: f32 = 0.02;
const FILMIC_F: f32 = 0.30;

fn filmic_raw(x: vec3f) -> vec3f {
    let n = x * (FILMIC_A * x + FILMIC_C * FILMIC_B) + FILMIC_D * FILMIC_E;
    let d = x * (FILMIC_A * x + FILMIC_B) + FILMIC_D * FILMIC_F;
    return n / d - FILMIC_E / FILMIC_F;
}

fn filmic(x: vec3f, white: f32) -> vec3f {
    return clamp(filmic_raw(max(x, vec3f(0.0))) / filmic_raw(vec3f(white)), vec3f(0.0), vec3f(1.0));
}

// Chroma scaled about the Rec. 709 luminance (1: unchanged), kept non-negative.
fn saturate_about_luminance(x: vec3f, s: f32) -> vec3f {
    let y = dot(x, vec3f(0.2126, 0.7152, 0.0722));
    return max(vec3f(y) + (x - vec3f(y)) * s, vec3f(0.0));
}

// The grade's contrast: a power about mid-grey 0.18 on the curve's 0..1 output (1: unchanged).
fn grade_contrast(y: vec3f, k: f32) -> vec3f {
    return clamp(pow(max(y, vec3f(0.0)), vec3f(k)) / pow(0.18, k - 1.0), vec3f(0.0), vec3f(1.0));
}
