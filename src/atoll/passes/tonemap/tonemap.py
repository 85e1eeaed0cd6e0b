"""Tone-map resolve, HDR -> LDR (docs/post.md#tonemap).

    x = hdr * exposure + bloom_amount * bloom        (bloom is in exposed units already)
    x = Y + saturation (x - Y)                       (Y: Rec. 709 luminance; clamped at 0)
    ldr = sRGB(grade(filmic(bias * x, white)))       grade(y) = y^contrast / 0.18^(contrast - 1)

The saturation rolls off from `saturation` to `saturation_bright` as the exposed luminance goes
from bright_from to bright_to (lit grass read lime, bright shallows clipped to green-cyan).
At night (the adapted luminance L_a under 8 night_luminance) the saturation moves toward
night_saturation and the colour toward a blue tint, log-linearly down to night_luminance:
scotopic vision, so a moonlit scene reads blue, not as a dim day.

exposure = adapted_luminance.g (the luminance pass: clamp(k / L_a) with CryEngine's scene key
k = 1.03 - 2 / (2 + log2(L_a + 1))) times the manual --exposure (frame.post.x). With the
luminance pass disabled the automatic part is 1. The curve is Hable's filmic toe-and-shoulder
(shaders/tonemap_curves.wgsl), normalised so `white` maps to 1; the sRGB encoding happens once,
here, into `ldr_color` (rgba8unorm holding sRGB-encoded values). The sun-shaft composite then
blends into that LDR image (passes/sun_shafts).

Choices where the sources are silent (Crysis's operator is unconfirmed): the filmic curve rather
than Reinhard or 1 - e^-x, for its toe and its soft shoulder that keeps a bright sky off the
clip; bias 2 (the curve's linear segment has slope ~0.28 / f(white), so a key of 0.18 lands near
mid-grey), white 11.2, bloom amount 0.6. The tropical grade (#21: saturation 1.55, contrast 1.5
about mid-grey 0.18, both chosen to give noon Crysis's saturated blue zenith and the beach's
contrast: docs/sky.md#tone) is a colour-grading step after the curve, as CryEngine's post
colour correction is.
"""

from __future__ import annotations

from ...graph import Fullscreen, Pass, Sampler, Setting, Tex, Use


class TonemapPass(Pass):
    name = "tonemap"
    purpose = "HDR -> LDR: automatic exposure, bloom, filmic curve, sRGB encode"
    inputs = ("hdr_color", "bloom", "adapted_luminance")
    outputs = (Tex("ldr_color", "rgba8unorm", about="the final image, sRGB-encoded"),)
    required = True
    settings = {
        "bloom": Setting(0.4, "how much of the bloom texture is added (exposed units)", range=(0, 16)),
        "bias": Setting(2.5, "exposure multiplier before the filmic curve", range=(0, 100)),
        "white": Setting(11.2, "the input the curve maps to 1", range=(0.01, 1000)),
        "saturation": Setting(1.55, "chroma about the luminance before the curve (1: none)", range=(0, 4)),
        "contrast": Setting(1.5, "power of the graded curve about mid-grey 0.18 (1: none)", range=(0.25, 4)),
        "saturation_bright": Setting(1.1, "... for bright colours (exposed luminance from bright_from to bright_to)",
                                     range=(0, 4)),
        "bright_from": Setting(0.15, "exposed luminance where the saturation starts rolling off", range=(0, 100)),
        "bright_to": Setting(0.6, "... and where it reaches saturation_bright", range=(0, 100)),
        "night_luminance": Setting(1e-3, "adapted luminance at and below which vision is fully scotopic", range=(1e-9, 1e3)),
        "night_saturation": Setting(0.5, "the saturation there (faded in from 8x night_luminance)", range=(0, 4)),
    }
    samplers = (Sampler("lin"),)
    programs = {"resolve": Fullscreen("tonemap.wgsl", (
        "frame", "settings", Use("hdr_color", "hdr"), "bloom", Use("adapted_luminance", "adapted"), "lin"),
        targets=("ldr_color",))}
