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

from ...graph import Tex
from ...graph.fullscreen import HdrFilterPass


class RadialBlurPass(HdrFilterPass):
    name = "radial_blur"
    purpose = "stun: radial blur toward a screen point"
    wgsl = "radial_blur.wgsl"
    source = "radial_source"
    creates = (Tex("radial_source", "rgba16float", display="hdr", about="hdr_color before the radial blur"),)
    params = {"amount": 0.0, "center_x": 0.5, "center_y": 0.5, "radius": 0.5, "taps": 8}
    limits = {"taps": (1, 64)}  # a per-pixel loop count
