// Foliage lighting as a pure function (foliage.wgsl's passes and the tests share it).

// Two-sided leaf lighting with translucency (CE5 shadeLib's leaf shading as docs/vegetation.md#vegetation gives it):
// n is the normal of the side the camera sees (back faces flipped by the caller); l toward the
// sun, v toward the eye. Front: N.L diffuse + a weak Blinn highlight. Back: light through the
// leaf, strongest looking into the sun, E = saturate(V.-L): E^4 k + (1 - k) saturate(0.6 (-N.L) + 0.4),
// tinted by the transmittance colour (1, 1, 0.6), times the crown's transmittance (below). Ambient tinted by 0.75 + 0.25 N.z times AO.
// The leaves' normals are their crown's (scene/vegetation.py: a crown shades as one volume), so
// light seen through the far side of a crown has crossed it along a chord 2 R (-N.L) long: it
// falls off as exp(-CROWN_TAU (-N.L)), CROWN_TAU the optical depth of a crown's diameter (3: a
// leaf area index near 6). Without it every crown's underside at noon glowed 4x its sky light
// (the beach's luma p5 read 63, #21 item 4).
const CROWN_TAU: f32 = 3.0;

fn foliage_light(albedo: vec3f, n: vec3f, l: vec3f, v: vec3f, sun: vec3f, ambient: vec3f,
                 shadow: f32, ao: f32, translucency: f32) -> vec3f {
    let ndl = dot(n, l);
    let front = max(ndl, 0.0);
    let h = normalize(l + v + vec3f(0.0, 0.0, 1e-4));   // defined looking straight into the sun
    let spec = pow(max(dot(n, h), 0.0), 24.0) * 0.08 * front;
    let e = clamp(dot(v, -l), 0.0, 1.0);
    let k = 0.6;
    let back = clamp(e * e * e * e * k + (1.0 - k) * clamp(0.6 * (-ndl) + 0.4, 0.0, 1.0), 0.0, 1.0)
        * step(0.0, -ndl) * exp(-CROWN_TAU * max(-ndl, 0.0));
    let transmitted = albedo * vec3f(1.0, 1.0, 0.6) * back * translucency;
    return sun * shadow * (albedo * front + transmitted + vec3f(spec))
        + albedo * ambient * (0.75 + 0.25 * n.z) * ao;
}
