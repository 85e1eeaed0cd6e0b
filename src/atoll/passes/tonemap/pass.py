"""Tone-map resolve (placeholder): exposure, an exponential curve 1 - e^(-x), and the sRGB
encoding, once, into the 8-bit output. The [hdr-post] issue replaces it with adaptation and bloom."""

from __future__ import annotations

from ...graph import Tex
from ...graph.compute import ComputePass


class TonemapPass(ComputePass):
    name = "tonemap"
    purpose = "HDR -> LDR: exposure, tone curve, sRGB encode"
    reads = ("hdr_color",)
    creates = (Tex("ldr_color", "rgba8unorm", storage=True, about="the final image, sRGB-encoded"),)
    required = True
    wgsl = "tonemap.wgsl"
    bindings = ("hdr_color", "ldr_color")
