// The scene's point lights (scene/lights.py pack_lights) and their diffuse light on a surface.
// Shadows come from the deferred shadow mask: light i uses channel i + 1 (R is the sun).
struct PointLight {
    position_radius: vec4f,   // xyz: position, w: radius where light (and shadow) end
    color: vec4f,             // rgb: colour * intensity (HDR at 1 m)
}

struct PointLights {
    count: vec4f,             // x: number of lights in use
    lights: array<PointLight, 3>,
}

// Inverse square, windowed to reach exactly 0 at the radius; +1 m^2 keeps it finite at the bulb.
fn point_light_attenuation(dist: f32, radius: f32) -> f32 {
    let x = dist / radius;
    let window = clamp(1.0 - x * x * x * x, 0.0, 1.0);
    return window * window / (dist * dist + 1.0);
}

// How many times (0 or 1) lamp i lights point p: 1 where the lamp is in use and p lies within its
// radius (beyond it the light is exactly 0). Callers loop that many times over the lamp's light
// with a constant i: lavapipe runs an `if`'s body for every pixel of a group but leaves a loop
// once none goes on, so pixels beyond every lamp (most of the island) skip its maths, and a
// constant index reads the lamp's uniforms once for the group instead of per pixel.
fn point_light_reaches(lights: PointLights, i: i32, p: vec3f) -> i32 {
    let d = lights.lights[i].position_radius.xyz - p;
    let r = lights.lights[i].position_radius.w;
    return select(0, 1, f32(i) < lights.count.x && dot(d, d) < r * r);
}

// One lamp's Lambert diffuse at p with normal n, times its shadow-mask channel s.
fn point_light_diffuse(light: PointLight, n: vec3f, p: vec3f, s: f32) -> vec3f {
    let to_light = light.position_radius.xyz - p;
    let dist = length(to_light);
    let ndl = max(dot(n, to_light / max(dist, 1e-4)), 0.0);
    return light.color.rgb * ndl * point_light_attenuation(dist, light.position_radius.w) * s;
}

// Lambert diffuse from every lamp at surface point p with normal n, each times its mask channel
// (lamp i: channel i + 1). One loop per lamp slot (see point_light_reaches).
fn point_lights_diffuse(lights: PointLights, n: vec3f, p: vec3f, shadow: vec4f) -> vec3f {
    var sum = vec3f(0.0);
    for (var k = 0; k < point_light_reaches(lights, 0, p); k++) {
        sum += point_light_diffuse(lights.lights[0], n, p, shadow.g);
    }
    for (var k = 0; k < point_light_reaches(lights, 1, p); k++) {
        sum += point_light_diffuse(lights.lights[1], n, p, shadow.b);
    }
    for (var k = 0; k < point_light_reaches(lights, 2, p); k++) {
        sum += point_light_diffuse(lights.lights[2], n, p, shadow.a);
    }
    return sum;
}
