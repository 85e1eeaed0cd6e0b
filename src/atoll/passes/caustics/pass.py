"""Water caustics (crysis-techniques.md section 4) in the terrain's second pass.

The report's two-pass terrain: the main pass lays down the base colour, then this pass draws the
terrain patches that reach below (or up to 2 m above) the water again with the same vertex maths,
depth EQUAL, and adds albedo x caustic light onto `hdr_color` (blended as dst x (1 + light / lighting), so
the terrain's albedo need not be evaluated again). It has the real interpolated
terrain normal and world position (no reconstruction), so caustics land on underwater terrain
and on steep faces just above the water, only where N.L > 0, scaled by the sun's shadow mask,
fading with water depth (`depth_fade`) and distance (k / (0.075 d^2), CE5).

The pattern: CE5 refracts a normal-mapped sun vector per channel and looks the result up in a
caustic texture; here the same ingredients come from the FFT waves themselves (ocean_waves:
`wave_slope` / `wave_displacement` carry the height's second derivatives): the sun ray refracted
into the water is followed to the surface point it entered through, and the focusing there is
1 / |det(I - D k H)| with k = 1 - 1/eta spread per channel (dispersion), clamped to 10 and raised
to `sharpness`. Choices (unconfirmed): the FFT tile shrunk to `scale` metres, two rotated copies,
focus depth capped at 3 m. The caustic light alone goes to `caustics` (captured, tested).
"""

from __future__ import annotations

import numpy as np
import wgpu

from ...draw import View
from ...draw.terrain import VERTEX_LAYOUT
from ...graph import Pass, Tex
from ...scene.water import WATER_LEVEL

MAX_HEIGHT = 2.0  # metres above the water where steep faces still catch caustics


class CausticsPass(Pass):
    name = "caustics"
    purpose = "terrain second pass: FFT-wave caustics added on underwater terrain (depth EQUAL)"
    reads = ("depth", "shadow_mask", "wave_displacement", "wave_slope")
    creates = (Tex("caustics", "rgba16float", display="hdr",
                   about="caustic light on the terrain (before its albedo)"),)
    modifies = ("hdr_color",)
    params = {"strength": 0.6, "sharpness": 2.0, "scale": 8.0, "focus": 100.0,
              "depth_fade": 6.0, "distance_k": 400.0}

    def setup(self, ctx) -> None:
        module = ctx.shader(__file__, "caustics.wgsl")
        dfmt = ctx.formats["depth"]
        add = {"color": {"src_factor": "dst", "dst_factor": "one", "operation": "add"},  # dst (1 + src)
               "alpha": {"src_factor": "zero", "dst_factor": "one", "operation": "add"}}
        self.pipeline = ctx.pipeline(("caustics", dfmt), lambda: ctx.device.create_render_pipeline(
            label="caustics", layout="auto",
            vertex={"module": module, "entry_point": "vs_main", "buffers": [VERTEX_LAYOUT]},
            primitive={"topology": "triangle-list", "cull_mode": "back", "front_face": "ccw"},
            depth_stencil={"format": dfmt, "depth_write_enabled": False, "depth_compare": "equal"},
            fragment={"module": module, "entry_point": "fs_main",
                      "targets": [{"format": "rgba16float", "blend": add}, {"format": "rgba16float"}]}))
        sampler = ctx.pipeline(("sampler", "linear-repeat"), lambda: ctx.device.create_sampler(
            mag_filter="linear", min_filter="linear", address_mode_u="repeat", address_mode_v="repeat"))
        self.bind = ctx.device.create_bind_group(layout=self.pipeline.get_bind_group_layout(0), entries=[
            {"binding": 0, "resource": {"buffer": ctx.frame_buffer}},
            {"binding": 1, "resource": {"buffer": ctx.params_buffer()}},
            {"binding": 2, "resource": ctx.view("shadow_mask")},
            {"binding": 3, "resource": ctx.view("wave_displacement")},
            {"binding": 4, "resource": ctx.view("wave_slope")},
            {"binding": 5, "resource": sampler}])
        self._terrain = None   # the patches near the water: picked per terrain in encode

    def _wet(self, terrain) -> dict:
        """{LOD range: AABB} of the patches reaching below the highest waves, once per terrain."""
        if self._terrain is not terrain:
            low = [p for p in terrain.patches if p.aabb_min[2] < WATER_LEVEL + MAX_HEIGHT]
            self.wet = {tuple(r): (np.asarray(p.aabb_min), np.asarray(p.aabb_max)) for p in low for r in p.lod_ranges}
            self._terrain = terrain
        return self.wet

    def encode(self, ctx, encoder) -> None:
        ctx.params_buffer()
        # lavapipe shades vertices on one thread: skip patches where the caustics have faded below
        # 2% anyway (deeper than 3.9 depth_fade, or farther than k / (0.075 d^2) = 0.02).
        deepest = WATER_LEVEL - 3.9 * ctx.param("depth_fade")
        farthest = float(np.sqrt(ctx.param("distance_k") / (0.075 * 0.02)))
        eye = np.asarray(ctx.inputs.camera.eye, dtype=np.float64)
        draws = []
        wet = self._wet(ctx.inputs.scene.terrain)
        camera = ctx.inputs.drawables.camera
        for d in camera.patches:
            box = wet.get(tuple(d))
            if box is not None and box[1][2] > deepest and \
                    np.linalg.norm(np.maximum(np.maximum(box[0] - eye, 0), eye - box[1])) < farthest:
                draws.append(d)
        rp = ctx.render_pass(
            encoder,
            color_attachments=[{"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"},
                               {"view": ctx.view("caustics"), "clear_value": (0, 0, 0, 0),
                                "load_op": "clear", "store_op": "store"}],
            depth_stencil_attachment={"view": ctx.view("depth"), "depth_read_only": True,
                                      "stencil_read_only": True})
        rp.set_pipeline(self.pipeline)
        rp.set_bind_group(0, self.bind)
        ctx.inputs.drawables.terrain.draw(ctx, rp, View(camera.planes, camera.eye, draws), "caustics")
        rp.end()
