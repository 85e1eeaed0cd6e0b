"""Z-prepass: hardware depth + stencil and, in the same draw (MRT), linear depth d = z_view / far.

Every later effect reads `linear_depth` (r32float, sky exactly 1.0); the main pass tests against
`depth` with EQUAL and never writes it, so its expensive shading runs once per pixel.
"""

from __future__ import annotations

from ...draw import draw_scene
from ...draw.terrain import geometry_pipeline
from ...graph import DEPTH_STENCIL, Input, Pass, Program, Tex


class ZPrepass(Pass):
    name = "zprepass"
    purpose = "depth, stencil and camera-space linear depth (R32F) of all opaque geometry"
    inputs = (Input("vegetation_batches", optional=True),)   # this frame's plants (passes/vegetation)
    outputs = (
        Tex("depth", DEPTH_STENCIL, neutral=(1.0,), display="depth",
            about="hardware depth + stencil (depth test only after this)"),
        Tex("linear_depth", "r32float", neutral=(1.0, 0, 0, 0), display="depth", about="z_view / far; sky = 1.0"),
    )
    programs = {"terrain": Program("zprepass.wgsl", ("frame",))}

    def setup(self, ctx) -> None:
        self.pipeline = geometry_pipeline(ctx, ctx.program(self, "terrain"), self.name, "r32float",
                                          depth_write=True, depth_compare="less")

    def encode(self, ctx, encoder) -> None:
        rp = ctx.render_pass(
            encoder,
            color_attachments=[{"view": ctx.view("linear_depth"), "clear_value": (1.0, 0, 0, 0),
                                "load_op": "clear", "store_op": "store"}],
            depth_stencil_attachment={"view": ctx.view("depth"), "depth_clear_value": 1.0,
                                      "depth_load_op": "clear", "depth_store_op": "store",
                                      "stencil_clear_value": 0, "stencil_load_op": "clear",
                                      "stencil_store_op": "store"})
        rp.set_pipeline(self.pipeline)
        rp.set_bind_group(0, ctx.program(self, "terrain").bind_group(ctx))
        draw_scene(ctx, rp, ctx.inputs.drawables.camera, "prepass", ctx.get("vegetation_batches"))
        rp.end()
