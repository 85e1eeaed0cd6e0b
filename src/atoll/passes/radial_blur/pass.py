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

from ...graph import Pass, Tex
from ...graph.compute import linear_sampler


class RadialBlurPass(Pass):
    name = "radial_blur"
    purpose = "stun: radial blur toward a screen point"
    modifies = ("hdr_color",)
    creates = (Tex("radial_source", "rgba16float", display="hdr", about="hdr_color before the radial blur"),)
    params = {"amount": 0.0, "center_x": 0.5, "center_y": 0.5, "radius": 0.5, "taps": 8}

    def setup(self, ctx) -> None:
        module = ctx.shader(__file__, "radial_blur.wgsl")
        self.pipeline = ctx.pipeline(self.name, lambda: ctx.device.create_render_pipeline(
            label=self.name, layout="auto", vertex={"module": module, "entry_point": "vs_fullscreen"},
            primitive={"topology": "triangle-list"},
            fragment={"module": module, "entry_point": "fs_main", "targets": [{"format": "rgba16float"}]}))
        self.bind = ctx.device.create_bind_group(layout=self.pipeline.get_bind_group_layout(0), entries=[
            {"binding": 1, "resource": {"buffer": ctx.params_buffer()}},
            {"binding": 2, "resource": ctx.view("radial_source")},
            {"binding": 3, "resource": linear_sampler(ctx)}])

    def encode(self, ctx, encoder) -> None:
        if ctx.params[self.name]["amount"] == 0.0:
            return
        ctx.params_buffer()
        size = ctx.textures["hdr_color"].size
        encoder.copy_texture_to_texture({"texture": ctx.textures["hdr_color"]},
                                        {"texture": ctx.textures["radial_source"]}, (size[0], size[1], 1))
        rp = ctx.render_pass(encoder, color_attachments=[{"view": ctx.view("hdr_color"), "load_op": "load",
                                                          "store_op": "store"}])
        rp.set_pipeline(self.pipeline)
        rp.set_bind_group(0, self.bind)
        rp.draw(3)
        rp.end()
