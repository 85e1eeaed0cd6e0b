// The tone-map resolve: exposure (automatic x manual), bloom added, the filmic curve, sRGB once.
#include "fullscreen.wgsl"
#include "color.wgsl"
#include "tonemap_curves.wgsl"
#bindings

// the night's blue tint, of unit Rec. 709 luminance
const SCOTOPIC_TINT = vec3f(0.80, 1.0, 1.55);

// A full-screen fragment pass: on lavapipe it costs less than the same work in compute with a
// storage write (docs/post.md#tonemap).
@fragment
fn fs_main(in: FullscreenOut) -> @location(0) vec4f {
    let id = vec2u(in.position.xy);
    let size = textureDimensions(hdr);
    let uv = (vec2f(id.xy) + 0.5) / vec2f(size);
    let a = textureLoad(adapted, vec2u(0u), 0);
    let exposure = a.g * frame.post.x;
    // Bloom is already in exposed units (the bright pass applied the same exposure).
    var x = textureLoad(hdr, id.xy, 0).rgb * exposure + settings.bloom * textureSampleLevel(bloom, lin, uv, 0.0).rgb;
    // Scotopic vision once the eye has adapted to the dark (a.r: the adapted luminance; 0 when
    // the luminance pass is off): colour fades and shifts blue, so a moonlit night reads blue
    // rather than as a dim day; log-linear from night_luminance x 8 down to night_luminance.
    let night = select(clamp(log2(settings.night_luminance * 8.0 / max(a.r, 1e-9)) / 3.0, 0.0, 1.0), 0.0, a.r <= 0.0);
    // the grade's saturation rolls off for bright colours (lit grass read lime, the brightest
    // shallows clipped to green-cyan) and keeps its full value for the dim sea and the sky
    let bright = smoothstep(settings.bright_from, settings.bright_to, dot(x, vec3f(0.2126, 0.7152, 0.0722)));
    let sat = mix(mix(settings.saturation, settings.saturation_bright, bright), settings.night_saturation, night);
    x = saturate_about_luminance(x, sat);
    x *= mix(vec3f(1.0), SCOTOPIC_TINT, night);
    let y = filmic(x * settings.bias, settings.white);
    return vec4f(linear_to_srgb(grade_contrast(y, settings.contrast)), 1.0);
}
