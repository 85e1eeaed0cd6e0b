"""In-place full-screen filters of the HDR image (chroma shift, radial blur, wet screen): the
target is copied to the pass's own source texture, then a full-screen triangle draws the
filtered image back over the target. (A fragment pass: WebGPU cannot read and write one
rgba16float storage texture in a pass.)"""

from __future__ import annotations

import sys

from .compute import linear_sampler
from .pass_base import Pass


def fullscreen_pipeline(ctx, module, label: str, target_format: str = "rgba16float"):
    """A pipeline over shaders/fullscreen.wgsl's vs_fullscreen and the module's fs_main."""
    return ctx.pipeline(label, lambda: ctx.device.create_render_pipeline(
        label=label, layout="auto", vertex={"module": module, "entry_point": "vs_fullscreen"},
        primitive={"topology": "triangle-list"},
        fragment={"module": module, "entry_point": "fs_main", "targets": [{"format": target_format}]}))


def filter_in_place(ctx, encoder, target: str, source: str, pipeline, bind) -> None:
    size = ctx.textures[target].size
    encoder.copy_texture_to_texture({"texture": ctx.textures[target]}, {"texture": ctx.textures[source]},
                                    (size[0], size[1], 1))
    rp = ctx.render_pass(encoder, color_attachments=[{"view": ctx.view(target), "load_op": "load",
                                                      "store_op": "store"}])
    rp.set_pipeline(pipeline)
    rp.set_bind_group(0, bind)
    rp.draw(3)
    rp.end()


class HdrFilterPass(Pass):
    """A filter of hdr_color with bindings 1 = the pass's params, 2 = `source` (hdr_color as it
    was), 3 = a linear clamp sampler. Runs only while its `amount` parameter is not 0."""

    wgsl: str = ""
    source: str = ""
    modifies = ("hdr_color",)

    def active(self, ctx) -> bool:
        return ctx.params[self.name]["amount"] != 0.0

    def setup(self, ctx) -> None:
        module = ctx.shader(sys.modules[type(self).__module__].__file__, self.wgsl)
        self.pipeline = fullscreen_pipeline(ctx, module, self.name)
        self.bind = ctx.device.create_bind_group(layout=self.pipeline.get_bind_group_layout(0), entries=[
            {"binding": 1, "resource": {"buffer": ctx.params_buffer()}},
            {"binding": 2, "resource": ctx.view(self.source)},
            {"binding": 3, "resource": linear_sampler(ctx)}])

    def encode(self, ctx, encoder) -> None:
        if not self.active(ctx):
            return
        ctx.params_buffer()
        filter_in_place(ctx, encoder, "hdr_color", self.source, self.pipeline, self.bind)
