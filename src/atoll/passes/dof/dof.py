"""Depth of field (crysis-techniques.md section 23): the scene downsampled and blurred, blended
with the sharp image by a blur factor from depth around a focus distance.

1. `dof_down` (1/2 size): 2x2 box of hdr_color, each texel capped at 16x the exposed white
   (a sun disc would otherwise spread into the square footprint of the truncated Gaussian);
   alpha = the near-field factor of the block (its largest), so the blur below spreads it past
   the foreground's edges;
2. separable Gaussian (9 taps, sigma `sigma` half-size pixels) -> `dof_blur_h` -> `dof_blurred`;
3. composite into hdr_color (a full-screen fragment pass over a copy, `dof_source`):
       far  = saturate((z - F) / (F far_ratio)),   near = saturate((F - z) / (F near_ratio))
       blur = amount * max(far, near, saturate(2 near_spread))     (z, F in metres)
       out  = lerp(sharp, blurred, blur)
   near_spread is the blurred alpha: a foreground edge blurs over the in-focus pixels behind it
   instead of staying sharp (CE5's "near boost"). `dof_coc` holds blur per pixel.

F = `focus` metres, or with focus 0 (the default) auto-focus: the mean linear depth of five
taps around the screen centre, capped at `max_focus`. These are CE5's scale/offset pairs
(far = saturate(z a + b)) written with distances relative to the focus.

Choices (Crysis defaults unconfirmed): the effect is off by default (amount 0; Crysis used it
for moments such as the binoculars and cut-scenes), `atoll render --dof AMOUNT` turns it on;
near_ratio 0.5 (fully blurred at half the focus distance), far_ratio 3, sigma 2.5.
"""

from __future__ import annotations

from ...graph import Pass, Tex
from ...graph.compute import Dispatch, linear_sampler


def _half(name: str, about: str) -> Tex:
    return Tex(name, "rgba16float", scale=0.5, storage=True, display="hdr", about=about)


class DofPass(Pass):
    name = "dof"
    purpose = "depth of field: half-size Gaussian copy blended by a blur factor around the focus"
    reads = ("linear_depth", "adapted_luminance")
    modifies = ("hdr_color",)
    creates = (
        Tex("dof_source", "rgba16float", display="hdr", about="hdr_color before depth of field"),
        _half("dof_down", "1/2-size scene, alpha = near-field blur factor"),
        _half("dof_blur_h", "horizontal Gaussian of dof_down"),
        _half("dof_blurred", "the blurred scene (alpha: the near field spread past its edges)"),
        Tex("dof_coc", "r16float", display="unit", about="blur factor per pixel (0 sharp, 1 blurred)"),
    )
    params = {"amount": 0.0, "focus": 0.0, "near_ratio": 0.5, "far_ratio": 3.0, "sigma": 2.5, "max_focus": 2000.0}

    def setup(self, ctx) -> None:
        params = ctx.params_buffer()
        lin = linear_sampler(ctx)
        self.down = Dispatch(ctx, __file__, "dof_down.wgsl", [params, "hdr_color", "linear_depth", "adapted_luminance", "dof_down"], "dof_down")
        self.blur = [Dispatch(ctx, __file__, "dof_blur.wgsl", [params, src, dst], dst, defines={"AXIS": axis})
                     for src, dst, axis in (("dof_down", "dof_blur_h", "vec2i(1, 0)"),
                                            ("dof_blur_h", "dof_blurred", "vec2i(0, 1)"))]
        module = ctx.shader(__file__, "dof_composite.wgsl")
        self.pipeline = ctx.pipeline(self.name, lambda: ctx.device.create_render_pipeline(
            label=self.name, layout="auto",
            vertex={"module": module, "entry_point": "vs_fullscreen"},
            primitive={"topology": "triangle-list"},
            fragment={"module": module, "entry_point": "fs_main",
                      "targets": [{"format": "rgba16float"}, {"format": "r16float"}]}))
        self.bind = ctx.device.create_bind_group(layout=self.pipeline.get_bind_group_layout(0), entries=[
            {"binding": 0, "resource": {"buffer": ctx.frame_buffer}},
            {"binding": 1, "resource": {"buffer": params}},
            {"binding": 2, "resource": ctx.view("dof_source")},
            {"binding": 3, "resource": ctx.view("linear_depth")},
            {"binding": 4, "resource": ctx.view("dof_blurred")},
            {"binding": 5, "resource": lin},
        ])

    def encode(self, ctx, encoder) -> None:
        if ctx.inputs.params[self.name]["amount"] <= 0.0:  # off: hdr_color untouched, nothing blurred
            ctx.render_pass(encoder, color_attachments=[{"view": ctx.view("dof_coc"), "clear_value": (0, 0, 0, 0),
                                                         "load_op": "clear", "store_op": "store"}]).end()
            return
        ctx.params_buffer()
        size = ctx.textures["hdr_color"].size
        encoder.copy_texture_to_texture({"texture": ctx.textures["hdr_color"]}, {"texture": ctx.textures["dof_source"]},
                                        (size[0], size[1], 1))
        cp = ctx.compute_pass(encoder)
        self.down.run(cp)
        for b in self.blur:
            b.run(cp)
        cp.end()
        rp = ctx.render_pass(encoder, color_attachments=[
            {"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"},
            {"view": ctx.view("dof_coc"), "clear_value": (0, 0, 0, 0), "load_op": "clear", "store_op": "store"}])
        rp.set_pipeline(self.pipeline)
        rp.set_bind_group(0, self.bind)
        rp.draw(3)
        rp.end()
