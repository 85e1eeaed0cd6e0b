// Caustics: the terrain's second pass (depth EQUAL, added onto the base colour). The sun's ray
// is refracted into the water and followed back to the surface point it entered through (world
// anchored); the FFT waves' curvature there focuses or spreads it: the light reaching the floor
// is 1 / |det J|, J = I - D k H (D: the water above the point, H: the Hessian of the height,
// k = 1 - 1/eta: the small-slope refraction). Per channel a different k (dispersion), then a
// power sharpens the pattern (the report's "raised to a power").
#include "geometry.wgsl"
#include "water.wgsl"

// shadow_mask R: the sun; caustic_hessian: d2h/dx2, d2h/dxdy, d2h/dy2 (caustics_pack.wgsl)
#bindings

struct CausticsOut {
    @location(0) color: vec4f,     // added to hdr_color
    @location(1) light: vec4f,     // the caustic light itself (the `caustics` capture)
}

@vertex
fn vs_main(v: VertexIn) -> GeometryOut {
    return transform(v);   // the prepass's very maths: depth EQUAL
}

// Height Hessian of the wave field at world xy, the FFT tile shrunk to `scale` metres (two
// copies, rotated and scaled apart, so the 64-texel tile does not repeat visibly).
fn hessian(q: vec2f) -> mat2x2f {
    let u0 = q / settings.scale;
    let b0 = textureSampleLevel(caustic_hessian, wrap_s, u0, 0.0);
    let rot = mat2x2f(0.6, -0.8, 0.8, 0.6);
    let u1 = rot * q / (settings.scale * 0.71) + 0.5;
    let b1 = textureSampleLevel(caustic_hessian, wrap_s, u1, 0.0);
    let h0 = mat2x2f(b0.x, b0.y, b0.y, b0.z);
    let h1 = transpose(rot) * mat2x2f(b1.x, b1.y, b1.y, b1.z) * rot;
    return h0 + h1;
}

// The light a channel with refraction k gets: 10 (I / 10)^sharpness, I = 1 / |det(I - k H)|.
fn focusing(h: mat2x2f, k: f32) -> f32 {
    let j = mat2x2f(1.0, 0.0, 0.0, 1.0) - h * k;
    let intensity = 1.0 / max(abs(determinant(j)), 0.1);   // 0.1 .. 10
    return pow(intensity * 0.1, settings.sharpness) * 10.0;
}

fn caustic_light(world: vec3f, n: vec3f) -> vec3f {
    let l = frame.sun_dir.xyz;
    let depth = WATER_LEVEL - world.z;
    let ndl = dot(n, l);
    // Under water: grows in over the first half metre (1 - exp(-2 depth)); above it only faces
    // steeper than N.z < 0.25, up to 2 m above the water (light thrown up from the surface).
    let below = select(0.0, 1.0 - exp(-2.0 * depth), depth > 0.0);
    let steep = select(0.0, clamp(0.25 - n.z, 0.0, 1.0) * 4.0 * clamp(1.0 + depth * 0.5, 0.0, 1.0), depth <= 0.0);
    let atten = max(below, steep);
    if (atten <= 0.0 || ndl <= 0.0 || l.z <= 0.0) {
        return vec3f(0.0);
    }
    // The refracted sun ray, followed up to the surface.
    let lr = refract(-l, vec3f(0.0, 0.0, 1.0), 1.0 / 1.333);
    let dwater = max(depth, 0.0) + 0.5;
    let entry = world.xy + lr.xy * (max(depth, 0.0) / min(lr.z, -0.05));
    let h = hessian(entry) * (settings.focus * min(dwater, 3.0));
    // 1 - 1/eta, spread per channel (exaggerated dispersion); written out per channel like the
    // ocean's refraction taps (constant indices only)
    let c = vec3f(focusing(h, 0.249), focusing(h, 0.262), focusing(h, 0.274));
    let dist = length(world - frame.cam_pos.xyz);
    let fade = exp(-max(depth, 0.0) / settings.depth_fade) * clamp(settings.distance_k / (0.075 * dist * dist), 0.0, 1.0);
    return c * frame.sun_color.rgb * (ndl * atten * fade * settings.strength);
}

@fragment
fn fs_main(in: GeometryOut) -> CausticsOut {
    let n = normalize(in.normal);
    var out: CausticsOut;
    let c = caustic_light(in.world, n);
    if (all(c == vec3f(0.0))) {
        // Dry, turned from the sun or faded out: what the full path gives for no light
        // (dst x (1 + 0), no light captured), without the shadow tap and the bound.
        out.color = vec4f(0.0);
        out.light = vec4f(0.0, 0.0, 0.0, 1.0);
        return out;
    }
    let shadow = textureLoad(shadow_mask, vec2i(in.clip.xy), 0).r;
    let light = max(c * shadow, vec3f(0.0));
    // Blended as dst * (1 + src): the main pass left albedo x lighting, so dividing the caustic
    // light by the same lighting (sun x N.L x shadow + sky ambient; AO and lamps left out) adds
    // albedo x caustic light without evaluating the terrain's noise-built albedo a second time.
    let lighting = frame.sun_color.rgb * max(dot(n, frame.sun_dir.xyz), 0.0) * shadow
        + frame.ambient.rgb * (0.55 + 0.45 * n.z);
    // Bounded softly: the added share r of the floor's light goes to R (1 - exp(-r / R)), so the
    // floor gets at most max_ratio times its light, per channel, never clipping to white.
    let room = max(settings.max_ratio - 1.0, 1e-4);
    let r = room * (1.0 - exp(-(light / max(lighting, vec3f(1e-4))) / room));
    out.color = vec4f(r, 0.0);
    out.light = vec4f(r * lighting, 1.0);
    return out;
}
