// Per-frame uniforms shared by every pass: camera, screen, sun. Mirrors frame/uniforms.py.
struct Frame {
    view: mat4x4f,
    proj: mat4x4f,
    view_proj: mat4x4f,
    inv_view_proj: mat4x4f,
    cam_pos: vec4f,        // xyz: eye in world space
    cam: vec4f,            // x: near, y: far, z: 1 / far, w: time in seconds
    far_corners: array<vec4f, 4>,  // eye -> far-plane corner: top-left, top-right, bottom-left, bottom-right
    screen: vec4f,         // x, y: output size in pixels, z, w: 1 / size
    sun_dir: vec4f,        // xyz: unit vector toward the sun
    sun_color: vec4f,      // rgb: sunlight at sea level (HDR)
    ambient: vec4f,        // rgb: sky light on an upward surface
    sky_zenith: vec4f,     // rgb: placeholder sky colours (replaced by the sky issue's model)
    sky_horizon: vec4f,
    post: vec4f,           // x: exposure, y: snow amount (0 none .. 10), z: frozen sea (1 on); shaders/snow.wgsl
}

@group(0) @binding(0) var<uniform> frame: Frame;
