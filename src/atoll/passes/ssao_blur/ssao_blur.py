"""The report's "full-screen smoothing pass with colour-leak correction" for SSAO.

Crysis's exact filter is unconfirmed; this follows the CE5 descendant's rule
(docs/ambient-occlusion.md#ssao_blur): a 4x4 window, the period of the rotation pattern, so that
every output averages all 16 rotated kernels once and the 4-pixel noise cancels, each tap
weighted by saturate(1 - 35 |d_i - d_expected| / d_centre): weights fall with the relative depth
difference, so AO never bleeds across a depth edge. One change from CE5 (which compares with
d_centre itself): d_expected follows the centre's depth slope, taken per axis from the
neighbour on the side without an edge; without it a plane seen at a grazing angle (the sea
toward the horizon) changes depth by several per cent a row, its taps get no weight and the
4-row pattern stays as horizontal bands. 16 single-texel loads of the raw and 5 of linear depth
(not CE5's 4 bilinear taps, which mix a 2x2 across an edge before weighting); the window is
pixels -2..+1 around the centre. Where the raw is half size (`ssao.scale` 0.5, one pixel of each
2x2 block computed), the window is the 4x4 raw texels around the pixel, each weighed by the depth
of the pixel it stands for against this pixel's own linear depth and slope: a joint bilateral
upsample, so edges stay sharp at full size (a pixel whose window lies wholly across an edge, on
a thin object, takes its nearest raw texel). One invocation per 2x2 block of pixels: their windows
share a 5x5 tile of raw texels and most of their depths (37 loads instead of 88, same result). Creates the AO target: R = SSAO, G = B = A = 1;
Terrain AO writes G after it.
"""

from __future__ import annotations

from ...graph import Compute, Pass, Setting, Tex, write


def _blocks(p, ctx) -> tuple[int, int, int]:
    """One invocation per 2x2 block of pixels."""
    w, h = ctx.size_of("ao")
    return ctx.groups((w + 1) // 2, (h + 1) // 2)


class SsaoBlurPass(Pass):
    name = "ssao_blur"
    purpose = "depth-aware 4x4 (noise-period) blur of the raw SSAO into the AO target's R"
    inputs = ("ssao_raw", "linear_depth")
    outputs = (Tex("ao", "rgba8unorm", neutral=(1.0, 1.0, 1.0, 1.0), storage=True,
                   about="ambient occlusion: R = SSAO (blurred), G = terrain AO, 1 = open"),)
    settings = {
        "depth_falloff": Setting(35.0, "weight = saturate(1 - falloff |d_i - d_expected| / d_centre)", range=(0, 1e4)),
    }
    programs = {"blur": Compute("ssao_blur.wgsl", ("frame", "settings", "ssao_raw", "linear_depth", write("ao", "ao_out")),
                                grid=_blocks)}
