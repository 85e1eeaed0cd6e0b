"""Radial blur, the stun effect (crysis-techniques.md section 24, CE5's PackVelocitiesPS form):
a radial vector toward the centre c in aspect-corrected screen units,
    b = (c - uv) (aspect, 1),   b = b saturate(amount - |b| radius amount)
and `taps` bilinear samples over the first quarter of b from the pixel toward the centre, averaged
(with the pixel itself). The centre pixel
(b = 0) is untouched and the blur grows with distance from it until `radius` fades it out.
CE5 adds b to the motion-vector field for the motion-blur pass to smear; here it blurs on its own
so it works with motion blur disabled (a choice). Amount 0 (default) leaves the image as is;
`atoll render --radial-blur AMOUNT` (0..1), `--set radial_blur.center_x=0.3` moves the centre.
"""

from __future__ import annotations

from ...graph import Setting
from ...graph.fullscreen import HdrFilterPass, hdr_filter


class RadialBlurPass(HdrFilterPass):
    name = "radial_blur"
    purpose = "stun: radial blur toward a screen point"
    settings = {
        "amount": Setting(0.0, "stun radial blur toward radial_blur.center_x/y (0: off, 1: strong)", range=(0, 16),
                          flag="radial-blur"),
        "center_x": Setting(0.5, "the blur's centre, screen u", range=(-4, 4)),
        "center_y": Setting(0.5, "the blur's centre, screen v", range=(-4, 4)),
        "radius": Setting(0.5, "how fast the blur fades with distance from the centre", range=(0, 100)),
        "taps": Setting(8, "samples per pixel", range=(1, 64)),   # a per-pixel loop count
    }
    programs = hdr_filter("radial_blur.wgsl", "lin")
