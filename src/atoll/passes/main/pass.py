"""The HDR main pass: geometry shaded once per pixel into rgba16float, depth EQUAL, no depth writes.

For now: sun diffuse and a hemispheric sky ambient over materials by height and slope, and a plain
sea. Shadows, AO, metals, vegetation, the ocean and fog arrive with their own issues.
"""

from __future__ import annotations

from ...gpu.mesh import frame_bind_group, geometry_pipeline
from ...graph import Pass


class MainPass(Pass):
    name = "main"
    purpose = "HDR lighting of all geometry, depth test EQUAL against the prepass, no depth writes"
    reads = ("depth", "linear_depth")
    modifies = ("hdr_color",)

    def setup(self, ctx) -> None:
        module = ctx.shader(__file__, "main.wgsl")
        self.pipeline = geometry_pipeline(ctx, module, self.name, "rgba16float", depth_write=False, depth_compare="equal")
        self.bind = frame_bind_group(ctx, self.pipeline)

    def encode(self, ctx, encoder) -> None:
        rp = ctx.render_pass(
            encoder,
            color_attachments=[{"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"}],
            depth_stencil_attachment={"view": ctx.view("depth"), "depth_read_only": True,
                                      "stencil_read_only": True})
        rp.set_pipeline(self.pipeline)
        rp.set_bind_group(0, self.bind)
        ctx.scene_gpu.draw(ctx, rp)
        rp.end()
