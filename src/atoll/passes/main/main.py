"""The HDR main pass: geometry shaded once per pixel into rgba16float, depth EQUAL, no depth writes.

For now: sun diffuse and a hemispheric sky ambient over materials by height and slope, and a plain
sea. AO (`ao`: min of SSAO in R and terrain AO in G) darkens the ambient term only. The deferred
shadow mask (`shadow_mask`) scales the sun's diffuse (R) and each point light's diffuse
(G, B, A; shaders/point_lights.wgsl, the lights from scene/lights.py, uploaded every frame).
Metals, vegetation, the ocean and fog arrive with their own issues.
"""

from __future__ import annotations

from ...draw import draw_scene
from ...draw.terrain import geometry_pipeline
from ...graph import Buffer, Input, Pass, Program
from ...scene.lights import pack_lights


class MainPass(Pass):
    name = "main"
    purpose = "HDR lighting of all geometry, depth test EQUAL against the prepass, no depth writes"
    inputs = ("depth", "linear_depth", "ao", "shadow_mask", Input("vegetation_batches", optional=True))
    modifies = ("hdr_color",)
    buffers = (Buffer("point_lights", "PointLights", size=len(pack_lights([]))),)
    programs = {"terrain": Program("main.wgsl", ("frame", "ao", "shadow_mask", "point_lights"))}

    def setup(self, ctx) -> None:
        self.pipeline = geometry_pipeline(ctx, ctx.program(self, "terrain"), self.name, "rgba16float",
                                          depth_write=False, depth_compare="equal")

    def update(self, ctx) -> None:
        ctx.write_buffer(self, "point_lights", pack_lights(ctx.inputs.scene.lights))

    def encode(self, ctx, encoder) -> None:
        rp = ctx.render_pass(
            encoder,
            color_attachments=[{"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"}],
            depth_stencil_attachment={"view": ctx.view("depth"), "depth_read_only": True,
                                      "stencil_read_only": True})
        rp.set_pipeline(self.pipeline)
        rp.set_bind_group(0, ctx.program(self, "terrain").bind_group(ctx))
        draw_scene(ctx, rp, ctx.inputs.drawables.camera, "main", ctx.get("vegetation_batches"))
        rp.end()
