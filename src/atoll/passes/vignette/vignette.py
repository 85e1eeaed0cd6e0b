"""Vignette: darkens the image toward its corners, as a lens does. Not part of the report; the
example pass of README.md's "Adding a pass" (off by default: amount 0).

    out = in * (1 - amount * smoothstep(inner, 1, r)),   r = |uv - 0.5| / |(0.5, 0.5)|
"""

from __future__ import annotations

from ...graph import Setting
from ...graph.fullscreen import HdrFilterPass, hdr_filter


class VignettePass(HdrFilterPass):
    name = "vignette"
    purpose = "darkens the corners of the HDR image (an example pass; amount 0: off)"
    settings = {
        "amount": Setting(0.0, "darkening at the corners (0: off, 1: black)", range=(0, 1), flag="vignette"),
        "inner": Setting(0.5, "radius where the darkening starts (0 centre, 1 corner)", range=(0, 1)),
    }
    programs = hdr_filter("vignette.wgsl")
