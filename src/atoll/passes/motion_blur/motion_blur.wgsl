// Camera motion blur: velocity from reprojecting P = cam + V d with last frame's view-proj,
// taps along it; weapon pixels are copied and rejected as taps (colour-leak correction).
#include "fullscreen.wgsl"

struct Prev {
    view_proj: mat4x4f,   // last frame's
    max_pixels: f32,      // clamp of the velocity, pixels at this size
    has_weapon: f32,
}
// `prev` is a storage buffer, not a uniform: lavapipe specialises shaders on the values of small
// uniform buffers that decide branches, and for this one it compiled a new variant every frame
// and kept it (~1.3 MB a frame; benchmarks/soak.py). `source`: hdr_color before the pass.
#bindings

struct Out {
    @location(0) color: vec4f,
    @location(1) motion: vec2f,
}

fn weapon_at(p: vec2i) -> bool {
    if (prev.has_weapon < 0.5) { return false; }
    return textureLoad(weapon, p, 0).r > 0.5;
}

// textureGather returns exactly the 2x2 texels a bilinear tap at q would blend
fn footprint_has_weapon(q: vec2f) -> bool {
    if (prev.has_weapon < 0.5) { return false; }
    return any(textureGather(0, weapon, lin, q) > vec4f(0.5));
}

@fragment
fn fs_main(in: FullscreenOut) -> Out {
    let p = vec2i(in.position.xy);
    let size = vec2f(textureDimensions(source));
    let uv = (vec2f(p) + 0.5) / size;
    var out: Out;
    out.color = textureLoad(source, p, 0);
    out.motion = vec2f(0.0);
    if (weapon_at(p)) { return out; }          // the weapon never blurs
    let d = textureLoad(linear_depth, p, 0).r;
    let world = world_position(uv, d);
    let clip = prev.view_proj * vec4f(world, 1.0);
    if (clip.w <= 1e-4) { return out; }        // was behind last frame's camera
    let uv_prev = vec2f(0.5 + 0.5 * clip.x / clip.w, 0.5 - 0.5 * clip.y / clip.w);
    var v = (uv_prev - uv) * size * settings.shutter;
    let len = length(v);
    if (len > prev.max_pixels) { v *= prev.max_pixels / len; }
    out.motion = v;
    if (length(v) < settings.min_pixels) { return out; }
    let n = max(i32(settings.taps), 2);
    var sum = out.color.rgb;
    var weight = 1.0;
    for (var i = 0; i < n; i++) {
        let t = (f32(i) + 0.5) / f32(n) - 0.5;  // -0.5 .. 0.5 of the motion, centred on the pixel
        // bilinear taps (sub-pixel motion blurs too); a tap whose 2x2 footprint holds a weapon
        // texel is rejected, so no weapon colour leaks in (a filtered mask can round to 0)
        let q = uv + v * t / size;
        if (footprint_has_weapon(q)) { continue; }
        sum += textureSampleLevel(source, lin, q, 0.0).rgb;
        weight += 1.0;
    }
    out.color = vec4f(sum / weight, out.color.a);
    return out;
}
