// Soft particles: camera-facing sprites (smoke, spray) blended premultiplied over the HDR target,
// faded where they meet geometry (CE5 ApplySoftIntersection): delta = max(min(d_scene -
// d_particle, d_particle), 0) in metres, s = 1 - exp(-delta^2 k); alpha *= s. The second term of
// the min fades sprites that reach the camera.
#include "frame.wgsl"

struct Particle {
    centre_size: vec4f,
    color: vec4f,       // rgb, alpha
    extra: vec4f,       // x: glow, y: rotation
}

#bindings

const CORNERS = array<vec2f, 6>(vec2f(-1, -1), vec2f(1, -1), vec2f(1, 1), vec2f(-1, -1), vec2f(1, 1), vec2f(-1, 1));

struct SpriteOut {
    @builtin(position) clip: vec4f,
    @location(0) uv: vec2f,
    @location(1) view_z: f32,
    @location(2) @interpolate(flat) index: u32,
}

@vertex
fn vs_main(@builtin(vertex_index) v: u32, @builtin(instance_index) i: u32) -> SpriteOut {
    let p = particles[i];
    let c = CORNERS[v];
    let r = p.extra.y;
    let k = vec2f(c.x * cos(r) - c.y * sin(r), c.x * sin(r) + c.y * cos(r));
    // Camera right and up: rows 0 and 1 of the view matrix.
    let right = vec3f(frame.view[0].x, frame.view[1].x, frame.view[2].x);
    let up = vec3f(frame.view[0].y, frame.view[1].y, frame.view[2].y);
    let world = p.centre_size.xyz + (right * k.x + up * k.y) * p.centre_size.w;
    var out: SpriteOut;
    out.clip = frame.view_proj * vec4f(world, 1.0);
    out.uv = c * vec2f(0.5, -0.5) + 0.5;
    out.view_z = -(frame.view * vec4f(world, 1.0)).z;
    out.index = i;
    return out;
}

fn soft_factor(scene_m: f32, particle_m: f32, k: f32) -> f32 {
    let delta = max(min(scene_m - particle_m, particle_m), 0.0);
    return 1.0 - exp(-delta * delta * k);
}

@fragment
fn fs_main(in: SpriteOut) -> @location(0) vec4f {
    let p = particles[in.index];
    let tex = textureSample(sprite, sprite_sampler, in.uv, 0);
    let scene_m = textureLoad(linear_depth, vec2i(in.clip.xy), 0).r * frame.cam.y;
    let s = soft_factor(scene_m, in.view_z, settings.softness);
    // Lit by sky and a share of the sun (thin media scatter forward; this is the cheap version),
    // the sun shadowed as the surface behind the sprite is (the shadow mask's R at this pixel).
    let sun = textureLoad(shadow_mask, vec2i(in.clip.xy), 0).r;
    let light = frame.ambient.rgb * 0.9 + frame.sun_color.rgb * (0.35 * sun);
    let glow = vec3f(1.0, 0.45, 0.15) * settings.glow * p.extra.x;
    let a = tex.a * p.color.a * s;
    if (a < 1.0 / 512.0) { discard; }   // the sprite's empty corners: skip the blend
    return vec4f((tex.rgb * p.color.rgb * light + glow) * a, a);
}
