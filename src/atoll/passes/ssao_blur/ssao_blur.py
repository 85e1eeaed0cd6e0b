"""The report's "full-screen smoothing pass with colour-leak correction" for SSAO.

Crysis's exact filter is unconfirmed; this follows the CE5 descendant's rule
(crysis-techniques.md section 2): a 4x4 window, the period of the rotation pattern, so that
every output averages all 16 rotated kernels once and the 4-pixel noise cancels, each tap
weighted by saturate(1 - 35 |d_i - d_expected| / d_centre): weights fall with the relative depth
difference, so AO never bleeds across a depth edge. One change from CE5 (which compares with
d_centre itself): d_expected follows the centre's depth slope, taken per axis from the
neighbour on the side without an edge; without it a plane seen at a grazing angle (the sea
toward the horizon) changes depth by several per cent a row, its taps get no weight and the
4-row pattern stays as horizontal bands. 20 single-texel loads (not CE5's 4 bilinear taps,
which mix a 2x2 across an edge before weighting); the window is pixels -2..+1 around the
centre. Creates the AO target: R = SSAO, G = B = A = 1; Terrain AO writes G after it.
"""

from __future__ import annotations

from ...graph import Tex
from ...graph.compute import ComputePass


class SsaoBlurPass(ComputePass):
    name = "ssao_blur"
    purpose = "depth-aware 4x4 (noise-period) blur of the raw SSAO into the AO target's R"
    reads = ("ssao_raw",)
    creates = (Tex("ao", "rgba8unorm", neutral=(1.0, 1.0, 1.0, 1.0), storage=True,
                   about="ambient occlusion: R = SSAO (blurred), G = terrain AO, 1 = open"),)
    params = {"depth_falloff": 35.0}
    wgsl = "ssao_blur.wgsl"

    def setup(self, ctx) -> None:
        self.pipeline = ctx.pipeline(self.name, lambda: ctx.device.create_compute_pipeline(
            label=self.name, layout="auto",
            compute={"module": ctx.shader(__file__, self.wgsl), "entry_point": "main"}))
        self.bind = ctx.device.create_bind_group(layout=self.pipeline.get_bind_group_layout(0), entries=[
            {"binding": 1, "resource": {"buffer": ctx.params_buffer(self.name)}},
            {"binding": 2, "resource": ctx.view("ssao_raw")},
            {"binding": 3, "resource": ctx.view("ao")}])
        self.grid = ctx.groups(*ctx.size_of("ao"))

    def encode(self, ctx, encoder) -> None:
        ctx.params_buffer(self.name)
        super().encode(ctx, encoder)
