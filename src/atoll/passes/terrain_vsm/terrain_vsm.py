"""Terrain variance shadow maps: the island's depth moments from the sun, blurred separably.

The report: terrain shadows use VSM, blurred by a simple blur instead of summed-area tables.
Our choices (unconfirmed in the sources): one 1024^2 map over the whole island (the AABB of the
patches that reach above the sea floor, seen from the sun: 0.7-1.3 m per texel), the terrain
drawn at LOD step 2 (2 m cells); moments (z, z^2) of the light box's clip depth in
rg32float (rg16float would not hold z^2 of a 1.5 km depth range); a Gaussian of radius
`blur_radius` texels (sigma = radius / 2) as two compute passes. The shadow mask evaluates
Chebyshev's bound with a variance floor of `min_sigma_m` metres and light-bleeding reduction,
and takes the darker of this and the sun cascades: crisp shadows near the camera, soft terrain
shadows out to the far shore where the cascades end.

Writes `terrain_vsm_moments` (raw), `terrain_vsm_blur_h` (after the horizontal pass),
`terrain_vsm` (blurred: what the mask reads) and `terrain_vsm_light` (rgba32float 8 x 1: the box's
view-projection as 4 column texels, then (valid, metres per texel, depth range m, min sigma m)).
Disabled: moments 0 and table 0: lit. The terrain is static, so the maps are re-rendered only
when the sun, the terrain or the parameters change (timings of repeated frames show ~0).
See docs/shadows.md.
"""

from __future__ import annotations

import numpy as np

from ...draw import View
from ...draw.terrain import LIGHT_SLOT, light_view_pipeline
from ...graph import Buffer, Compute, Pass, Program, Setting, Tex, Use, write
from ...graph.context import unchanged
from ...scene.light_space import columns, scene_bounds, terrain_box

SIZE = 1024
UNDER_SEA_FLOOR = -6.0  # metres: patches whose top is deeper than this cast nothing we can see


class TerrainVsmPass(Pass):
    name = "terrain_vsm"
    purpose = "terrain variance shadow map: depth moments from the sun over the island, Gaussian-blurred"
    outputs = (
        Tex("terrain_vsm_moments", "rg32float", fixed=(SIZE, SIZE), about="terrain depth moments (z, z^2), raw"),
        Tex("terrain_vsm_blur_h", "rg32float", fixed=(SIZE, SIZE), storage=True, about="moments after the horizontal blur"),
        Tex("terrain_vsm", "rg32float", fixed=(SIZE, SIZE), storage=True, about="moments after both blur passes"),
        Tex("terrain_vsm_light", "rgba32float", fixed=(8, 1),
            about="VSM box view-projection columns, (valid, texel m, depth range m, min sigma m)"),
    )
    transients = (Tex("terrain_vsm_depth", "depth32float", fixed=(SIZE, SIZE), neutral=(1.0,), display="unit",
                      about="the depth buffer the moments are drawn with"),)
    settings = {
        "blur_radius": Setting(2, "texels (sigma = radius / 2)", range=(0, 32)),
        "lod": Setting(1, "terrain LOD step drawn into the map (1: 2 m cells)", range=(0, 8)),
        "min_sigma_m": Setting(0.3, "metres: variance floor (float precision of z^2 over the depth range)",
                               range=(0, 100)),
    }
    buffers = (Buffer("light", "LightView", size=LIGHT_SLOT, dynamic=80),)
    programs = {
        "moments": Program("vsm_moments.wgsl", ("frame", "light")),
        "blur_h": Compute("vsm_blur.wgsl", ("settings", Use("terrain_vsm_moments", "src"),
                                            write("terrain_vsm_blur_h", "dst")), grid="terrain_vsm", entry="blur_h"),
        "blur_v": Compute("vsm_blur.wgsl", ("settings", Use("terrain_vsm_blur_h", "src"), write("terrain_vsm", "dst")),
                          grid="terrain_vsm", entry="blur_v"),
    }

    def setup(self, ctx) -> None:
        self.box = None
        self.key = None   # what the maps were last rendered for (new textures: none yet)

    def neutralised(self, ctx) -> None:
        self.key = None   # the maps were cleared: render them again when the pass is back

    def encode(self, ctx, encoder) -> None:
        p = self.values(ctx)
        sun = ctx.inputs.scene.sun.direction()
        key = (ctx.inputs.scene.terrain, ctx.inputs.drawables.terrain,
               (tuple(np.round(sun, 9)), p["blur_radius"], p["lod"], p["min_sigma_m"]))
        if self.key is not None and unchanged(self.key[:2], key[:2]) and self.key[2] == key[2]:
            return  # the terrain and the sun stand still: last frame's map is still right
        self.key = key
        bounds = scene_bounds(ctx.inputs.scene, above=UNDER_SEA_FLOOR)
        m, half, depth_range = terrain_box(sun, bounds)
        self.box = (m, half, depth_range)
        slot = np.zeros(LIGHT_SLOT // 4, np.float32)
        slot[:16] = m.T.ravel()
        ctx.write_buffer(self, "light", slot.tobytes())
        table = np.zeros((1, 8, 4), np.float32)
        table[0, :4] = columns(m)
        table[0, 4] = (1.0, 2.0 * half / SIZE, depth_range, p["min_sigma_m"])
        ctx.device.queue.write_texture({"texture": ctx.textures["terrain_vsm_light"], "mip_level": 0, "origin": (0, 0, 0)},
                                       table.tobytes(), {"offset": 0, "bytes_per_row": 8 * 16, "rows_per_image": 1}, (8, 1, 1))
        # Far from the light everything reads lit: clear to the far end with zero variance.
        rp = ctx.render_pass(encoder, color_attachments=[{
            "view": ctx.view("terrain_vsm_moments"), "clear_value": (1.0, 1.0, 0.0, 0.0),
            "load_op": "clear", "store_op": "store"}],
            depth_stencil_attachment={"view": ctx.view("terrain_vsm_depth"), "depth_clear_value": 1.0,
                                      "depth_load_op": "clear", "depth_store_op": "store"})
        if ctx.inputs.scene.sun.direction()[2] > -0.05:
            prog = ctx.program(self, "moments")
            rp.set_pipeline(light_view_pipeline(ctx, prog, self.name, "depth32float", cull_mode="back",
                                                color_format="rg32float"))
            rp.set_bind_group(0, prog.bind_group(ctx), [0])
            lod = int(np.clip(p["lod"], 0, len(ctx.inputs.scene.terrain.patches[0].lod_ranges) - 1))
            draws = [q.lod_ranges[lod] for q in ctx.inputs.scene.terrain.patches if q.aabb_max[2] > UNDER_SEA_FLOOR]
            ctx.inputs.drawables.terrain.draw(ctx, rp, View.light(ctx.inputs.camera.eye, m, None, draws), "shadow")
        rp.end()
        cp = ctx.compute_pass(encoder)
        for entry in ("blur_h", "blur_v"):
            ctx.program(self, entry).dispatch(ctx, cp)
        cp.end()

    def report(self, ctx) -> dict:
        if self.box is None:
            return {}
        m, half, depth_range = self.box
        return {"size": SIZE, "half_size_m": half, "texel_m": 2 * half / SIZE, "depth_range_m": depth_range,
                "view_proj": m.tolist(), "blur_radius": self.value(ctx, "blur_radius")}
