"""The HDR main pass: geometry shaded once per pixel into rgba16float, depth EQUAL, no depth writes.

For now: sun diffuse and a hemispheric sky ambient over materials by height and slope, and a plain
sea. AO (`ao`: min of SSAO in R and terrain AO in G) darkens the ambient term only. The deferred
shadow mask (`shadow_mask`, binding 2) scales the sun's diffuse (R) and each point light's diffuse
(G, B, A; shaders/point_lights.wgsl, lights in group 1 from scene/lights.py). Metals,
vegetation, the ocean and fog arrive with their own issues.
"""

from __future__ import annotations

import wgpu

from ...gpu.mesh import geometry_pipeline
from ...gpu.objects import draw_objects
from ...gpu.vegetation import draw as draw_vegetation
from ...graph import Pass
from ...scene.lights import pack_lights


class MainPass(Pass):
    name = "main"
    purpose = "HDR lighting of all geometry, depth test EQUAL against the prepass, no depth writes"
    reads = ("depth", "linear_depth", "ao", "shadow_mask")
    modifies = ("hdr_color",)

    def setup(self, ctx) -> None:
        module = ctx.shader(__file__, "main.wgsl")
        self.pipeline = geometry_pipeline(ctx, module, self.name, "rgba16float", depth_write=False, depth_compare="equal")
        entries = [{"binding": 0, "resource": {"buffer": ctx.frame_buffer}},
                   {"binding": 1, "resource": ctx.view("ao")},  # R SSAO, G terrain AO; 1 = open
                   {"binding": 2, "resource": ctx.view("shadow_mask")}]  # R sun, G/B/A lamps; 1 = lit
        self.bind = ctx.device.create_bind_group(layout=self.pipeline.get_bind_group_layout(0), entries=entries)
        # Group 1: the scene's point lights (shaders/point_lights.wgsl), refreshed every frame.
        self.lights = ctx.device.create_buffer(label="point-lights", size=len(pack_lights([])),
                                               usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST)
        self.light_bind = ctx.device.create_bind_group(layout=self.pipeline.get_bind_group_layout(1), entries=[
            {"binding": 0, "resource": {"buffer": self.lights}}])

    def encode(self, ctx, encoder) -> None:
        rp = ctx.render_pass(
            encoder,
            color_attachments=[{"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"}],
            depth_stencil_attachment={"view": ctx.view("depth"), "depth_read_only": True,
                                      "stencil_read_only": True})
        rp.set_pipeline(self.pipeline)
        rp.set_bind_group(0, self.bind)
        ctx.device.queue.write_buffer(self.lights, 0, pack_lights(ctx.inputs.scene.lights))
        rp.set_bind_group(1, self.light_bind)
        ctx.inputs.scene_gpu.draw(ctx, rp)
        draw_vegetation(ctx, rp, "main")
        draw_objects(ctx, rp, "main")
        rp.end()
