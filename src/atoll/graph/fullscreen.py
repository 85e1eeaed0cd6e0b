"""In-place full-screen filters of the HDR image (chroma shift, radial blur, wet screen, and the
example vignette): the graph copies hdr_color into one pooled texture before the pass
(`Modify("hdr_color", copy=True)`), and a full-screen triangle draws the filtered image back
over hdr_color, reading the copy as `source` (and `lin`, a linear clamp sampler, where it filters). (A fragment
pass: WebGPU cannot read and write one rgba16float storage texture in a pass.) The pass's WGSL
includes shaders/hdr_filter.wgsl and holds only the filter's fs_main. Runs only while its
`amount` setting is not 0."""

from __future__ import annotations

from .declare import Fullscreen, Modify, Sampler, Use
from .pass_base import Pass


def hdr_filter(wgsl: str, *uses) -> dict:
    """The program of an in-place HDR filter: its settings, hdr_color as it was (`source`), then
    whatever else the filter binds (`lin`, the linear clamp sampler, for one)."""
    return {"filter": Fullscreen(wgsl, ("settings", Use("hdr_color_before", "source"), *uses),
                                 targets=("hdr_color",))}


class HdrFilterPass(Pass):
    modifies = (Modify("hdr_color", copy=True),)
    samplers = (Sampler("lin"),)

    def active(self, ctx) -> bool:
        return self.value(ctx, "amount") != 0.0
