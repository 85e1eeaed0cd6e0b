// Depth of field 3: blend the sharp scene with the blurred copy by the blur factor.
#include "fullscreen.wgsl"
#include "dof_common.wgsl"
#bindings

struct Out {
    @location(0) color: vec4f,
    @location(1) coc: f32,
}

@fragment
fn fs_main(in: FullscreenOut) -> Out {
    let p = vec2i(in.position.xy);
    let uv = (vec2f(p) + 0.5) / vec2f(textureDimensions(sharp));
    let f = focus_distance(linear_depth);
    let z = textureLoad(linear_depth, p, 0).r * frame.cam.y;
    let b = textureSampleLevel(blurred, lin, uv, 0.0);
    let blur = clamp(settings.amount * max(max(far_factor(z, f), near_factor(z, f)), clamp(2.0 * b.a, 0.0, 1.0)), 0.0, 1.0);
    let c = textureLoad(sharp, p, 0);
    var out: Out;
    out.color = vec4f(mix(c.rgb, b.rgb, blur), c.a);
    out.coc = blur;
    return out;
}
