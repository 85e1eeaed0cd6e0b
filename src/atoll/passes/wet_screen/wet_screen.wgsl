// Wet screen: two droplet-normal lookups (one still, one sliding down), refraction + highlight.
#include "frame.wgsl"
#include "hdr_filter.wgsl"
#bindings

fn drop_normal(uv: vec2f) -> vec4f {
    let t = textureSampleLevel(drops, repeat, uv, 0.0);
    return vec4f(t.xyz * 2.0 - 1.0, t.a);
}

@fragment
fn fs_main(in: VOut) -> @location(0) vec4f {
    let size = vec2f(textureDimensions(source));
    let uv = in.position.xy / size;
    let a = fade.x;
    let time = frame.cam.w;
    // drops scale with the screen height: the same drop size at every aspect
    let suv = uv * vec2f(size.x / size.y, 1.0) * 2.0;
    let still = drop_normal(suv * 0.5);
    let wobble = vec2f(sin(suv.y * 6.0 + time * 1.7) * 0.01, 0.0);
    let sliding = drop_normal(suv * vec2f(1.0, 0.25) * 0.5 - vec2f(0.0, time * settings.speed) + wobble);
    var n = still.xyz * still.a + sliding.xyz * sliding.a;
    let cover = max(still.a, sliding.a);
    n = vec3f(n.xy, 1.0);
    let q = clamp(uv - n.xy * settings.refraction * a, vec2f(0.0), vec2f(1.0));
    let c = textureSampleLevel(source, lin, q, 0.0);
    let l = normalize(vec3f(0.0, -0.6, 0.8));             // light from the top of the screen
    let highlight = 0.5 * pow(clamp(dot(normalize(n * vec3f(1.0, 1.0, 0.35)), l), 0.0, 1.0), 12.0) * a * cover;
    return vec4f(c.rgb * (1.0 + highlight), textureLoad(source, vec2i(in.position.xy), 0).a);
}
