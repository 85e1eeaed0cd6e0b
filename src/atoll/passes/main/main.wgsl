// HDR main pass: sun diffuse + hemispheric ambient on the terrain's materials, a simple sea.
#include "geometry.wgsl"
#include "noise.wgsl"
#include "sky_color.wgsl"

@vertex
fn vs_main(v: VertexIn) -> GeometryOut {
    return transform(v);   // the very same maths as the prepass: depth EQUAL holds per pixel
}

fn terrain_albedo(w: vec4f, p: vec3f) -> vec3f {
    let n1 = fbm2(p.xy * 0.35);
    let n2 = value_noise2(p.xy * 3.1);
    let sand = vec3f(0.78, 0.70, 0.52) * (0.88 + 0.18 * n1);
    let grass = mix(vec3f(0.16, 0.30, 0.06), vec3f(0.30, 0.36, 0.10), n1) * (0.85 + 0.3 * n2);
    let rock = vec3f(0.36, 0.34, 0.31) * (0.75 + 0.35 * n1 + 0.1 * n2);
    let s = w.x + w.y + w.z;
    return (w.x * sand + w.y * grass + w.z * rock) / max(s, 1e-4);
}

@fragment
fn fs_main(in: GeometryOut) -> @location(0) vec4f {
    let n = normalize(in.normal);
    let l = frame.sun_dir.xyz;
    let v = normalize(frame.cam_pos.xyz - in.world);
    var color: vec3f;
    if (in.material.w > 0.5) {
        // Placeholder sea: Schlick-Fresnel sky reflection over deep water, a sun glint.
        let r = reflect(-v, n);
        let f = 0.02 + 0.98 * pow(1.0 - max(dot(n, v), 0.0), 5.0);
        let deep = vec3f(0.01, 0.06, 0.08) * (frame.ambient.rgb + frame.sun_color.rgb * 0.15);
        let glint = pow(max(dot(r, l), 0.0), 6000.0) * 4.0;
        color = mix(deep, sky_dome(vec3f(r.xy, abs(r.z))), f) + frame.sun_color.rgb * glint;
    } else {
        let albedo = terrain_albedo(in.material, in.world);
        let diffuse = frame.sun_color.rgb * max(dot(n, l), 0.0);
        let ambient = frame.ambient.rgb * (0.55 + 0.45 * n.z);
        color = albedo * (diffuse + ambient);
    }
    return vec4f(color, 1.0);
}
