// Linear depth and world-position reconstruction (the report's one-MAD formula).
//   d = z_view / far, 1.0 for sky;  P = camera position + view_vector(uv) * d
// view_vector interpolates the eye -> far-corner vectors across the screen exactly as the
// full-screen quad's per-vertex stream would: on the far plane that interpolation is linear.
#include "frame.wgsl"

fn view_vector(uv: vec2f) -> vec3f {
    let top = mix(frame.far_corners[0].xyz, frame.far_corners[1].xyz, uv.x);
    let bottom = mix(frame.far_corners[2].xyz, frame.far_corners[3].xyz, uv.x);
    return mix(top, bottom, uv.y);
}

fn world_position(uv: vec2f, d: f32) -> vec3f {
    return frame.cam_pos.xyz + view_vector(uv) * d;
}

// Screen UV of the centre of pixel `p` of a target `size` pixels wide and high.
fn pixel_uv(p: vec2u, size: vec2u) -> vec2f {
    return (vec2f(p) + 0.5) / vec2f(size);
}

fn is_sky(d: f32) -> bool {
    return d >= 1.0;
}
