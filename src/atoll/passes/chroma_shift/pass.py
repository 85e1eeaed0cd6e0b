"""Chroma shift (crysis-techniques.md section 24, CE5's CA_SharpeningPS): red is sampled at
(uv - 0.5)(1 + 2s/W) + 0.5, blue at (uv - 0.5)(1 - 2s/W) + 0.5, green where it is; s = `amount`
in pixels at the output's width. The screen centre keeps its colour and the fringes widen
toward the edges. In HDR, after the other camera effects, over a copy of hdr_color (a
full-screen fragment pass). Amount 0 (the default) leaves the image as it is (nothing runs);
`atoll render --chroma-shift PIXELS`.
"""

from __future__ import annotations

from ...graph import Pass, Tex
from ...graph.compute import linear_sampler


class ChromaShiftPass(Pass):
    name = "chroma_shift"
    purpose = "chromatic aberration: red scaled out, blue scaled in about the screen centre"
    modifies = ("hdr_color",)
    creates = (Tex("chroma_source", "rgba16float", display="hdr", about="hdr_color before the chroma shift"),)
    params = {"amount": 0.0}

    def setup(self, ctx) -> None:
        module = ctx.shader(__file__, "chroma_shift.wgsl")
        self.pipeline = ctx.pipeline(self.name, lambda: ctx.device.create_render_pipeline(
            label=self.name, layout="auto", vertex={"module": module, "entry_point": "vs_fullscreen"},
            primitive={"topology": "triangle-list"},
            fragment={"module": module, "entry_point": "fs_main", "targets": [{"format": "rgba16float"}]}))
        self.bind = ctx.device.create_bind_group(layout=self.pipeline.get_bind_group_layout(0), entries=[
            {"binding": 1, "resource": {"buffer": ctx.params_buffer()}},
            {"binding": 2, "resource": ctx.view("chroma_source")},
            {"binding": 3, "resource": linear_sampler(ctx)}])

    def encode(self, ctx, encoder) -> None:
        if ctx.params[self.name]["amount"] == 0.0:
            return
        ctx.params_buffer()
        size = ctx.textures["hdr_color"].size
        encoder.copy_texture_to_texture({"texture": ctx.textures["hdr_color"]},
                                        {"texture": ctx.textures["chroma_source"]}, (size[0], size[1], 1))
        rp = ctx.render_pass(encoder, color_attachments=[{"view": ctx.view("hdr_color"), "load_op": "load",
                                                          "store_op": "store"}])
        rp.set_pipeline(self.pipeline)
        rp.set_bind_group(0, self.bind)
        rp.draw(3)
        rp.end()
