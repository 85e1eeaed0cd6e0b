// Object materials: albedo (BC1), specular rgb = F0 / specular colour + gloss in alpha (BC3),
// tangent-space normal x, y (BC5, z rebuilt) from texture arrays, one layer per material.
// Metals: Cook-Torrance through the lookup textures (brdf.wgsl); the rest: Lambert + normalised
// Blinn-Phong. Light units as the terrain's: diffuse = albedo * light * N.L, so a light's
// irradiance is pi * light and specular radiance = f * pi * light * N.L.
#include "brdf.wgsl"
#include "point_lights.wgsl"
#include "sky_color.wgsl"
#include "snow.wgsl"

@group(2) @binding(1) var albedo_tex: texture_2d_array<f32>;
@group(2) @binding(2) var specular_tex: texture_2d_array<f32>;
@group(2) @binding(3) var normal_tex: texture_2d_array<f32>;
@group(2) @binding(4) var material_sampler: sampler;
@group(2) @binding(5) var brdf_d: texture_2d<f32>;
@group(2) @binding(6) var brdf_f: texture_2d<f32>;
@group(2) @binding(7) var lut_sampler: sampler;

const METAL = array<f32, {{MATERIAL_COUNT}}>({{METAL_FLAGS}});

fn specular_term(metal: bool, n: vec3f, v: vec3f, l: vec3f, m: f32, f0: vec3f, gloss: f32) -> vec3f {
    let h = normalize(v + l);
    let nl = max(dot(n, l), 0.0);
    let nv = max(dot(n, v), 1e-3);
    let nh = max(dot(n, h), 0.0);
    let vh = max(dot(v, h), 0.0);
    if (metal) {
        return cook_torrance_lut(brdf_d, brdf_f, lut_sampler, nl, nv, nh, vh, m, f0) * BRDF_PI * nl;
    }
    let e = exp2(gloss * 9.0 + 1.0);   // Blinn-Phong exponent 2..1024
    return f0 * (e + 8.0) / 8.0 * pow(nh, e) * nl;   // (e+8)/(8 pi) x pi
}

// The albedo of a material slot at uv (see shade_object), times the tint: what an unlit glTF shows.
fn object_albedo(uv: vec2f, material: u32, tint: vec3f) -> vec3f {
    let slot = i32(material / {{MATERIAL_COUNT}}u);
    let layer = i32(material % {{MATERIAL_COUNT}}u);
    let albedo_layer = select(layer, {{MATERIAL_COUNT}} + slot - 1, slot > 0);
    return textureSample(albedo_tex, material_sampler, uv, albedo_layer).rgb * tint;
}

// Unlit and emissive surfaces (glTF): colour 1 is the radiance of a white matte surface facing a
// sun 60 degrees high under this frame's sky, so they read as their colour at the frame's
// exposure; a floor keeps a lit sign visible at night.
fn emission_white() -> f32 {
    let luma = vec3f(0.2126, 0.7152, 0.0722);
    return max(dot(frame.sun_color.rgb, luma) * 0.866 + dot(frame.ambient.rgb, luma), 0.05);
}

// One lamp's diffuse (albedo_kd) and specular light at world, times its shadow-mask channel s.
fn object_lamp(light: PointLight, s: f32, world: vec3f, albedo_kd: vec3f, n: vec3f, v: vec3f, metal: bool,
               m: f32, f0: vec3f, gloss: f32) -> vec3f {
    let to_light = light.position_radius.xyz - world;
    let dist = length(to_light);
    let ll = to_light / max(dist, 1e-4);
    let radiance = light.color.rgb * point_light_attenuation(dist, light.position_radius.w) * s;
    return (albedo_kd * max(dot(n, ll), 0.0) + specular_term(metal, n, v, ll, m, f0, gloss)) * radiance;
}

// Radiance leaving a surface point toward the camera. shadow: R sun, G/B/A lamps (1 = lit).
fn shade_object(world: vec3f, geo_n: vec3f, tangent: vec4f, uv: vec2f, material: u32, tint: vec3f,
                shadow: vec4f, occlusion: f32, lights: PointLights) -> vec3f {
    // material = layer + MATERIAL_COUNT x albedo slot: slot k > 0 takes its albedo from the extra
    // layer MATERIAL_COUNT + k - 1 (a glTF base-colour texture); specular, normal, METAL by layer
    let slot = i32(material / {{MATERIAL_COUNT}}u);
    let layer = i32(material % {{MATERIAL_COUNT}}u);
    let albedo_layer = select(layer, {{MATERIAL_COUNT}} + slot - 1, slot > 0);
    let base_albedo = textureSample(albedo_tex, material_sampler, uv, albedo_layer).rgb * tint;
    let spec = textureSample(specular_tex, material_sampler, uv, layer);
    let nxy = textureSample(normal_tex, material_sampler, uv, layer).rg * 2.0 - 1.0;
    let nz = sqrt(clamp(1.0 - dot(nxy, nxy), 0.0, 1.0));
    let gn = normalize(geo_n);
    let t = normalize(tangent.xyz - gn * dot(gn, tangent.xyz));
    let b = cross(gn, t) * tangent.w;
    let n = normalize(t * nxy.x + b * nxy.y + gn * nz);
    let v = normalize(frame.cam_pos.xyz - world);
    let metal = METAL[layer] > 0.5;
    // Snow settles on the up-facing parts of rocks, roofs and crates (shaders/snow.wgsl).
    let albedo = snow_apply(base_albedo, n, world);
    let m = gloss_to_m(spec.a);
    let f0 = spec.rgb;
    // Metals tint their reflection; their diffuse is what the Fresnel term leaves.
    let kd = select(1.0, 1.0 - max(f0.r, max(f0.g, f0.b)), metal);
    let l = frame.sun_dir.xyz;
    var color = (albedo * kd * max(dot(n, l), 0.0) + specular_term(metal, n, v, l, m, f0, spec.a))
        * frame.sun_color.rgb * shadow.r;
    // Each lamp slot in its own loop, run only within its radius (point_lights.wgsl point_light_reaches).
    for (var k = 0; k < point_light_reaches(lights, 0, world); k++) {
        color += object_lamp(lights.lights[0], shadow.g, world, albedo * kd, n, v, metal, m, f0, spec.a);
    }
    for (var k = 0; k < point_light_reaches(lights, 1, world); k++) {
        color += object_lamp(lights.lights[1], shadow.b, world, albedo * kd, n, v, metal, m, f0, spec.a);
    }
    for (var k = 0; k < point_light_reaches(lights, 2, world); k++) {
        color += object_lamp(lights.lights[2], shadow.a, world, albedo * kd, n, v, metal, m, f0, spec.a);
    }
    // Ambient: the sky hemisphere on the diffuse, a blurred sky reflection on the specular.
    color += albedo * kd * frame.ambient.rgb * (0.55 + 0.45 * n.z) * occlusion;
    let r = reflect(-v, n);
    let env = mix(sky_dome(vec3f(r.xy, max(r.z, 0.02))), frame.ambient.rgb * 0.6, clamp(m * 1.4, 0.0, 1.0));
    let below = select(1.0, 0.35, r.z < 0.0);   // reflected ground is darker than the sky
    color += env * schlick_f(f0, max(dot(n, v), 0.0)) * occlusion * below * select(0.3, 1.0, metal);
    return color;
}
