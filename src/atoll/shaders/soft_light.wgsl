// Soft-light blend, pegtop's formula: f(a, b) = 2ab + a^2 (1 - 2b), a = base, b = blend layer.
// Continuous (unlike Photoshop's two-branch form), b = 0.5 is the identity, f(0, b) = 0,
// f(1, b) = 1, monotonic in a on [0, 1]: b above 0.5 brightens, below darkens.
fn soft_light(a: vec3f, b: vec3f) -> vec3f {
    return 2.0 * a * b + a * a * (1.0 - 2.0 * b);
}
