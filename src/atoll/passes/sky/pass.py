"""Placeholder sky at the far plane: a compute pass that fills every pixel whose linear depth is
1.0 with the sky's radiance (the [sky] issue brings the physically based model)."""

from __future__ import annotations

from ...graph import Tex
from ...graph.compute import ComputePass


class SkyPass(ComputePass):
    name = "sky"
    purpose = "sky radiance behind all geometry (pixels at the far plane, linear depth 1)"
    reads = ("linear_depth",)
    creates = (Tex("hdr_color", "rgba16float", storage=True, about="the HDR scene (linear light)"),)
    wgsl = "sky.wgsl"
    bindings = ("linear_depth", "hdr_color")
