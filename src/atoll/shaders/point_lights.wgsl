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

// Lambert diffuse from every lamp at surface point p with normal n, each times its mask channel.
fn point_lights_diffuse(lights: PointLights, n: vec3f, p: vec3f, shadow: vec4f) -> vec3f {
    var sum = vec3f(0.0);
    for (var i = 0; i < i32(lights.count.x); i++) {
        let light = lights.lights[i];
        let to_light = light.position_radius.xyz - p;
        let dist = length(to_light);
        let ndl = max(dot(n, to_light / max(dist, 1e-4)), 0.0);
        sum += light.color.rgb * ndl * point_light_attenuation(dist, light.position_radius.w) * shadow[i + 1];
    }
    return sum;
}
