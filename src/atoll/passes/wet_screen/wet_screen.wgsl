// Wet screen: two droplet-normal lookups (one still, one sliding down), refraction + highlight.
#include "frame.wgsl"

struct Params { amount: f32, since: f32, duration: f32, refraction: f32, speed: f32, effective: f32 }

@group(0) @binding(1) var<uniform> params: Params;
@group(0) @binding(2) var source: texture_2d<f32>;
@group(0) @binding(3) var drops: texture_2d<f32>;
@group(0) @binding(4) var repeat: sampler;
@group(0) @binding(5) var clamped: sampler;

struct VOut { @builtin(position) position: vec4f }

@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> VOut {
    let uv = vec2f(f32((i << 1u) & 2u), f32(i & 2u));
    return VOut(vec4f(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0));
}

fn drop_normal(uv: vec2f) -> vec4f {
    let t = textureSampleLevel(drops, repeat, uv, 0.0);
    return vec4f(t.xyz * 2.0 - 1.0, t.a);
}

@fragment
fn fs_main(in: VOut) -> @location(0) vec4f {
    let size = vec2f(textureDimensions(source));
    let uv = in.position.xy / size;
    let a = params.effective;
    let time = frame.cam.w;
    // drops scale with the screen height: the same drop size at every aspect
    let suv = uv * vec2f(size.x / size.y, 1.0) * 2.0;
    let still = drop_normal(suv * 0.5);
    let wobble = vec2f(sin(suv.y * 6.0 + time * 1.7) * 0.01, 0.0);
    let sliding = drop_normal(suv * vec2f(1.0, 0.25) * 0.5 - vec2f(0.0, time * params.speed) + wobble);
    var n = still.xyz * still.a + sliding.xyz * sliding.a;
    let cover = max(still.a, sliding.a);
    n = vec3f(n.xy, 1.0);
    let q = clamp(uv - n.xy * params.refraction * a, vec2f(0.0), vec2f(1.0));
    let c = textureSampleLevel(source, clamped, q, 0.0);
    let l = normalize(vec3f(0.0, -0.6, 0.8));             // light from the top of the screen
    let highlight = 0.5 * pow(clamp(dot(normalize(n * vec3f(1.0, 1.0, 0.35)), l), 0.0, 1.0), 12.0) * a * cover;
    return vec4f(c.rgb * (1.0 + highlight), textureLoad(source, vec2i(in.position.xy), 0).a);
}
