// Low clouds, second half: the impostors as world-space quads over the scene, faded where they
// meet geometry (linear depth). The slots are drawn by low_clouds_sprites.wgsl.
#include "depth.wgsl"
#include "atmosphere.wgsl"
#include "corners.wgsl"
#bindings

struct Quad {
    centre: vec4f,  // xyz: world centre
    right: vec4f,   // xyz: half-width vector (world)
    up: vec4f,      // xyz: half-height vector (world)
    rect: vec4f,    // atlas uv: x0, y0, x1, y1
    air: vec4f,     // rgb: transmittance of the air from the eye to the cloud, w: the sky's Mie g
    haze: vec4f,    // rgb: the share of the sky's radiance scattered in before the cloud
}

struct QuadOut {
    @builtin(position) position: vec4f,
    @location(0) uv: vec2f,
    @location(1) view_z: f32,
    @location(2) @interpolate(flat) index: u32,
    @location(3) world: vec3f,
}

@vertex
fn vs_quad(@builtin(vertex_index) v: u32, @builtin(instance_index) i: u32) -> QuadOut {
    let q = quads[i];
    let corner = CORNERS[v];
    let p = vec4f(q.centre.xyz + corner.x * q.right.xyz + corner.y * q.up.xyz, 1.0);
    var out: QuadOut;
    out.position = frame.view_proj * p;
    let t = corner * vec2f(0.5, -0.5) + 0.5;
    out.uv = mix(q.rect.xy, q.rect.zw, t);
    out.view_z = -(frame.view * p).z;
    out.index = i;
    out.world = p.xyz;
    return out;
}

@fragment
fn fs_quad(in: QuadOut) -> @location(0) vec4f {
    // a 4-tap tent over ~2.5 texels: the silhouette gets a soft edge of a few pixels, so a
    // sub-pixel turn changes it by a fraction of its contrast (a hard rim shimmered)
    let t = 1.0 / vec2f(textureDimensions(atlas));
    let c = 0.25 * (textureSampleLevel(atlas, atlas_sampler, in.uv + vec2f(t.x, t.y), 0.0)
                  + textureSampleLevel(atlas, atlas_sampler, in.uv + vec2f(-t.x, t.y), 0.0)
                  + textureSampleLevel(atlas, atlas_sampler, in.uv + vec2f(t.x, -t.y), 0.0)
                  + textureSampleLevel(atlas, atlas_sampler, in.uv - vec2f(t.x, t.y), 0.0));
    let d = textureLoad(linear_depth, vec2u(in.position.xy), 0).r;
    // fades into geometry; the open sky (depth 1) is behind every cloud
    let soft = select(clamp((d * frame.cam.y - in.view_z) / settings.fade, 0.0, 1.0), 1.0, d >= 1.0);
    // aerial perspective: the air in front of the cloud dims it and adds the sky's in-scatter
    let q = quads[in.index];
    let sky_dir = normalize(in.world - frame.cam_pos.xyz);
    let air = sky_model(sky_lut, lut_sampler, sky, sky_dir, q.air.w) * q.haze.rgb;
    let hazed = vec4f(c.rgb * q.air.rgb + air * c.a, c.a);
    return hazed * soft * settings.opacity;
}
