"""Water reflection texture: the frame's first pass (crysis-techniques.md section 8).

The camera's view-projection composed with the mirror about z = level (scene/water.py), so a point
above the water lands at the screen position of its mirror image and the ocean fetches a flat
pixel's reflection at its own screen UV. Half screen size, rgba16float ([GDC08]: half res; the
format is unconfirmed). Simplified shaders: terrain base colour lit by the unshadowed sun and the
sky ambient, then the sky dome (shaders/sky_color.wgsl) along the reflected rays. Objects join
when the objects issue brings a draw function (the report's "large objects").

Choices where the reference is silent: geometry below the plane is clipped by a fragment discard
(Crysis's method is unconfirmed; an oblique near plane would also cull, but the discard is exact
and portable); the mirror swaps the winding, so front faces are culled; patches wholly under the
water are skipped and the rest drawn at a coarser LOD (`lod_distance`); updated every frame (the
report's time-sliced "reflection update" is unconfirmed and not needed at this scene's cost).
"""

from __future__ import annotations

import numpy as np
import wgpu

from ...draw import View
from ...draw.terrain import VERTEX_LAYOUT, light_view_bind_group
from ...graph import Pass, Tex
from ...graph.compute import uniform_buffer
from ...graph.pass_base import DEPTH_STENCIL
from ...scene.water import WATER_LEVEL, mirrored_eye, reflection_frustum_planes, reflection_view_proj


class ReflectionPass(Pass):
    name = "reflection"
    purpose = "scene mirrored about the water plane (sky, terrain) into a half-size HDR target"
    creates = (
        Tex("reflection", "rgba16float", scale=0.5, display="hdr",
            about="mirrored scene for the water (half size, HDR)"),
        Tex("reflection_depth", DEPTH_STENCIL, scale=0.5, neutral=(1.0,), display="depth",
            about="depth of the mirrored scene"),
    )
    params = {"lod_distance": 48.0}  # metres per LOD step: coarser than the camera's 96

    def setup(self, ctx) -> None:
        module = ctx.shader(__file__, "reflection.wgsl")
        fmt = ctx.formats["reflection_depth"]

        def pipe(label, vs, fs, buffers, cull, compare):
            return ctx.device.create_render_pipeline(
                label=label, layout="auto",
                vertex={"module": module, "entry_point": vs, "buffers": buffers},
                primitive={"topology": "triangle-list", "cull_mode": cull, "front_face": "ccw"},
                depth_stencil={"format": fmt, "depth_write_enabled": True, "depth_compare": compare},
                fragment={"module": module, "entry_point": fs, "targets": [{"format": "rgba16float"}]})

        self.terrain = ctx.pipeline(("reflection-terrain", fmt), lambda: pipe(
            "reflection-terrain", "vs_main", "fs_main", [VERTEX_LAYOUT], "front", "less"))
        self.sky = ctx.pipeline(("reflection-sky", fmt), lambda: pipe(
            "reflection-sky", "vs_sky", "fs_sky", [], "none", "less-equal"))
        self.size = ctx.size_of("reflection")
        self.uniform = uniform_buffer(ctx, "reflection", bytes(80))
        # The objects draw the mirrored view through their light-view pipeline: a LightView
        # (view_proj, position_radius.w = the water level) at dynamic offset 0.
        self.object_view = ctx.pipeline(("reflection", "object-view"), lambda: ctx.device.create_buffer(
            label="reflection-object-view", size=256, usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST))
        self.object_bind = light_view_bind_group(ctx, self.object_view, 80)
        self.binds = [ctx.device.create_bind_group(layout=p.get_bind_group_layout(0), entries=[
            {"binding": 0, "resource": {"buffer": ctx.frame_buffer}},
            {"binding": 1, "resource": {"buffer": self.uniform}}]) for p in (self.terrain, self.sky)]
        self._terrain = None   # the patches above the water: picked per terrain in encode

    def _above(self, terrain) -> set:
        """LOD ranges of patches that rise above the water (the rest is clipped away entirely),
        once per terrain (a Renderer switches terrains with the seed or the scene)."""
        if self._terrain is not terrain:
            self.above = {tuple(r) for p in terrain.patches if p.aabb_max[2] > WATER_LEVEL for r in p.lod_ranges}
            self._terrain = terrain
        return self.above

    def encode(self, ctx, encoder) -> None:
        cam = ctx.inputs.camera
        w, h = self.size
        mirror = reflection_view_proj(cam, WATER_LEVEL)
        mirror_vp = mirror.T.ravel()
        data = np.concatenate([mirror_vp, [WATER_LEVEL, 0.0, 1.0 / w, 1.0 / h]]).astype(np.float32)
        ctx.device.queue.write_buffer(self.uniform, 0, data.tobytes())
        view = np.concatenate([mirror_vp, [0.0, 0.0, 0.0, WATER_LEVEL]]).astype(np.float32)
        ctx.device.queue.write_buffer(self.object_view, 0, view.tobytes())
        terrain = ctx.inputs.scene.terrain
        draws = [d for d in terrain.select_draws(mirrored_eye(cam, WATER_LEVEL), reflection_frustum_planes(cam),
                                                 lod_distance=ctx.param("lod_distance"))
                 if tuple(d) in self._above(terrain)]
        rp = ctx.render_pass(
            encoder,
            color_attachments=[{"view": ctx.view("reflection"), "clear_value": (0, 0, 0, 1),
                                "load_op": "clear", "store_op": "store"}],
            depth_stencil_attachment=_depth_attachment(ctx))
        rp.set_pipeline(self.terrain)
        rp.set_bind_group(0, self.binds[0])
        view = View.light(cam.eye, mirror, (self.object_bind, [0]), draws)
        ctx.inputs.drawables.terrain.draw(ctx, rp, view, "reflection")
        if ctx.inputs.drawables.objects is not None:   # the large objects
            ctx.inputs.drawables.objects.draw(ctx, rp, view, "reflection")
        rp.set_pipeline(self.sky)
        rp.set_bind_group(0, self.binds[1])
        rp.draw(3)
        rp.end()
        ctx.count(draws=1, triangles=1)   # the sky


def _depth_attachment(ctx) -> dict:
    att = {"view": ctx.view("reflection_depth"), "depth_clear_value": 1.0,
           "depth_load_op": "clear", "depth_store_op": "store"}
    if "stencil" in ctx.formats["reflection_depth"]:
        att.update(stencil_clear_value=0, stencil_load_op="clear", stencil_store_op="store")
    return att
