// The composite into the LDR image: a screen-like add of the rays, then pegtop's soft light with
// b = 0.5 + 0.5 amount (visible * sun tint - blocked): open sky toward the sun brightens, the
// streaks behind occluders darken, and far from the sun (shafts 0) b = 0.5 leaves the image as is.
#include "soft_light.wgsl"
#include "fullscreen.wgsl"

struct Composite { rays: f32, amount: f32, _a: f32, _b: f32, tint: vec4f }   // see shafts_radial.wgsl: storage
#bindings

@fragment
fn fs_main(in: FullscreenOut) -> @location(0) vec4f {
    let id = vec2u(in.position.xy);
    let size = textureDimensions(scene);
    let uv = (vec2f(id.xy) + 0.5) / vec2f(size);
    let a = textureLoad(scene, id.xy, 0).rgb;
    let s = textureSampleLevel(shafts, lin, uv, 0.0).rgb;
    let lit = saturate(a + c.rays * s.r * c.tint.rgb * (vec3f(1.0) - a));
    let b = saturate(vec3f(0.5) + 0.5 * c.amount * (s.g * c.tint.rgb - vec3f(s.b)));
    return vec4f(soft_light(lit, b), 1.0);
}
