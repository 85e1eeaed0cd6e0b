"""Depth of field (docs/post.md#dof): the scene downsampled and blurred, blended
with the sharp image by a blur factor from depth around a focus distance.

1. `dof_down` (1/2 size): 2x2 box of hdr_color, each texel capped at 16x the exposed white
   (a sun disc would otherwise spread into the square footprint of the truncated Gaussian);
   alpha = the near-field factor of the block (its largest), so the blur below spreads it past
   the foreground's edges;
2. separable Gaussian (9 taps, sigma `sigma` half-size pixels) -> `dof_blur_h` -> `dof_blurred`;
3. composite into hdr_color (a full-screen fragment pass over the graph's copy, `hdr_color_before`):
       far  = saturate((z - F) / (F far_ratio)),   near = saturate((F - z) / (F near_ratio))
       blur = amount * max(far, near, saturate(2 near_spread))     (z, F in metres)
       out  = lerp(sharp, blurred, blur)
   near_spread is the blurred alpha: a foreground edge blurs over the in-focus pixels behind it
   instead of staying sharp (CE5's "near boost"). `dof_coc` holds blur per pixel.

F = `focus` metres, or with focus 0 (the default) auto-focus: the mean linear depth of five
taps around the screen centre, capped at `max_focus`. These are CE5's scale/offset pairs
(far = saturate(z a + b)) written with distances relative to the focus.

Choices (Crysis defaults unconfirmed): the effect is off by default (amount 0; Crysis used it
for moments such as the binoculars and cut-scenes), `atoll render --dof AMOUNT` turns it on (at 0 nothing runs:
hdr_color stays as it is and `dof_coc` is 0);
near_ratio 0.5 (fully blurred at half the focus distance), far_ratio 3, sigma 2.5.
"""

from __future__ import annotations

from ...graph import Compute, Fullscreen, Modify, Pass, Sampler, Setting, Tex, Use, write


def _half(name: str, about: str) -> Tex:
    return Tex(name, "rgba16float", scale=0.5, storage=True, display="hdr", about=about)


def _blur(src: str, dst: str, axis: str) -> Compute:
    return Compute("dof_blur.wgsl", ("settings", Use(src, "src"), write(dst, "dst")), grid=dst,
                   defines={"AXIS": axis})


class DofPass(Pass):
    name = "dof"
    purpose = "depth of field: half-size Gaussian copy blended by a blur factor around the focus"
    inputs = ("linear_depth", "adapted_luminance")
    modifies = (Modify("hdr_color", copy=True),)
    outputs = (Tex("dof_coc", "r16float", display="unit", about="blur factor per pixel (0 sharp, 1 blurred)"),)
    transients = (
        _half("dof_down", "1/2-size scene, alpha = near-field blur factor"),
        _half("dof_blur_h", "horizontal Gaussian of dof_down"),
        _half("dof_blurred", "the blurred scene (alpha: the near field spread past its edges)"),
    )
    settings = {
        "amount": Setting(0.0, "depth of field: 0 off, 1 full blur where the blur factor reaches 1; auto-focus on "
                          "the centre unless dof.focus is set", range=(0, 10), flag="dof"),
        "focus": Setting(0.0, "focus distance in metres (0: auto-focus on the screen centre)", range=(0, 1e6)),
        "near_ratio": Setting(0.5, "fully blurred at focus (1 - near_ratio) in front", range=(0.001, 1000)),
        "far_ratio": Setting(3.0, "fully blurred at focus (1 + far_ratio) behind", range=(0.001, 1000)),
        "sigma": Setting(2.5, "Gaussian sigma in half-size pixels (9 taps)", range=(0.01, 100)),
        "max_focus": Setting(2000.0, "auto-focus distance cap, metres", range=(0, 1e6)),
    }
    samplers = (Sampler("lin"),)
    programs = {
        "down": Compute("dof_down.wgsl", ("frame", "settings", Use("hdr_color", "hdr"), "linear_depth",
                                          Use("adapted_luminance", "adapted"), write("dof_down", "dst")),
                        grid="dof_down"),
        "blur_h": _blur("dof_down", "dof_blur_h", "vec2i(1, 0)"),
        "blur_v": _blur("dof_blur_h", "dof_blurred", "vec2i(0, 1)"),
        "composite": Fullscreen("dof_composite.wgsl", ("frame", "settings", Use("hdr_color_before", "sharp"),
                                                       "linear_depth", Use("dof_blurred", "blurred"), "lin"),
                                targets=("hdr_color", "dof_coc")),
    }

    def active(self, ctx) -> bool:
        return self.value(ctx, "amount") > 0.0

    def encode(self, ctx, encoder) -> None:
        cp = ctx.compute_pass(encoder)
        for name in ("down", "blur_h", "blur_v"):
            ctx.program(self, name).dispatch(ctx, cp)
        cp.end()
        rp = ctx.render_pass(encoder, color_attachments=[
            {"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"},
            {"view": ctx.view("dof_coc"), "clear_value": (0, 0, 0, 0), "load_op": "clear", "store_op": "store"}])
        ctx.program(self, "composite").draw(ctx, rp)
        rp.end()
