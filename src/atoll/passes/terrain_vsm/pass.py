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
"""

from __future__ import annotations

import numpy as np
import wgpu

from ...draw import View
from ...draw.terrain import LIGHT_SLOT, light_view_bind_group, light_view_pipeline
from ...graph import Pass, Tex
from ...graph.context import unchanged
from ...scene.light_space import columns, scene_bounds, terrain_box

SIZE = 1024
UNDER_SEA_FLOOR = -6.0  # metres: patches whose top is deeper than this cast nothing we can see


class TerrainVsmPass(Pass):
    name = "terrain_vsm"
    purpose = "terrain variance shadow map: depth moments from the sun over the island, Gaussian-blurred"
    creates = (
        Tex("terrain_vsm_moments", "rg32float", fixed=(SIZE, SIZE), about="terrain depth moments (z, z^2), raw"),
        Tex("terrain_vsm_blur_h", "rg32float", fixed=(SIZE, SIZE), storage=True, about="moments after the horizontal blur"),
        Tex("terrain_vsm", "rg32float", fixed=(SIZE, SIZE), storage=True, about="moments after both blur passes"),
        Tex("terrain_vsm_light", "rgba32float", fixed=(8, 1),
            about="VSM box view-projection columns, (valid, texel m, depth range m, min sigma m)"),
    )
    params = {
        "blur_radius": 2,      # texels (sigma = radius / 2)
        "lod": 1,              # terrain LOD step index drawn into the map (1: 2 m cells)
        "min_sigma_m": 0.3,    # metres: variance floor (float precision of z^2 over the depth range)
    }
    limits = {"blur_radius": (0, 32), "lod": (0, 8)}

    def setup(self, ctx) -> None:
        self.module = ctx.shader(__file__, "vsm_moments.wgsl")
        self.views = ctx.device.create_buffer(label="vsm-light-view", size=LIGHT_SLOT,
                                              usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST)
        self.bind = light_view_bind_group(ctx, self.views, 80)
        self.depth = ctx.device.create_texture(label="terrain-vsm-depth", size=(SIZE, SIZE, 1), format="depth32float",
                                               usage=wgpu.TextureUsage.RENDER_ATTACHMENT)
        blur = ctx.shader(__file__, "vsm_blur.wgsl")
        self.blur = {}
        for entry, src, dst in (("blur_h", "terrain_vsm_moments", "terrain_vsm_blur_h"),
                                ("blur_v", "terrain_vsm_blur_h", "terrain_vsm")):
            pipe = ctx.pipeline((self.name, entry), lambda entry=entry: ctx.device.create_compute_pipeline(
                label=f"{self.name}-{entry}", layout="auto", compute={"module": blur, "entry_point": entry}))
            self.blur[entry] = (pipe, ctx.device.create_bind_group(layout=pipe.get_bind_group_layout(0), entries=[
                {"binding": 0, "resource": {"buffer": ctx.params_buffer(self.name)}},
                {"binding": 1, "resource": ctx.view(src)}, {"binding": 2, "resource": ctx.view(dst)}]))
        self.box = None
        self.key = None   # what the maps were last rendered for (new textures: none yet)

    def encode(self, ctx, encoder) -> None:
        p = ctx.inputs.params[self.name]
        ctx.params_buffer(self.name)  # refresh this frame's blur radius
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
        ctx.device.queue.write_buffer(self.views, 0, slot.tobytes())
        table = np.zeros((1, 8, 4), np.float32)
        table[0, :4] = columns(m)
        table[0, 4] = (1.0, 2.0 * half / SIZE, depth_range, p["min_sigma_m"])
        ctx.device.queue.write_texture({"texture": ctx.textures["terrain_vsm_light"], "mip_level": 0, "origin": (0, 0, 0)},
                                       table.tobytes(), {"offset": 0, "bytes_per_row": 8 * 16, "rows_per_image": 1}, (8, 1, 1))
        # Far from the light everything reads lit: clear to the far end with zero variance.
        rp = ctx.render_pass(encoder, color_attachments=[{
            "view": ctx.view("terrain_vsm_moments"), "clear_value": (1.0, 1.0, 0.0, 0.0),
            "load_op": "clear", "store_op": "store"}],
            depth_stencil_attachment={"view": self.depth.create_view(), "depth_clear_value": 1.0,
                                      "depth_load_op": "clear", "depth_store_op": "store"})
        if ctx.inputs.scene.sun.direction()[2] > -0.05:
            rp.set_pipeline(light_view_pipeline(ctx, self.module, self.name, "depth32float", cull_mode="back",
                                                color_format="rg32float"))
            rp.set_bind_group(0, self.bind, [0])
            lod = int(np.clip(p["lod"], 0, len(ctx.inputs.scene.terrain.patches[0].lod_ranges) - 1))
            draws = [q.lod_ranges[lod] for q in ctx.inputs.scene.terrain.patches if q.aabb_max[2] > UNDER_SEA_FLOOR]
            ctx.inputs.drawables.terrain.draw(ctx, rp, View.light(ctx.inputs.camera.eye, m, (self.bind, [0]), draws),
                                              "shadow")
        rp.end()
        cp = ctx.compute_pass(encoder)
        for entry in ("blur_h", "blur_v"):
            pipe, bind = self.blur[entry]
            cp.set_pipeline(pipe)
            cp.set_bind_group(0, bind)
            cp.dispatch_workgroups(*ctx.groups(SIZE, SIZE))
        cp.end()

    def report(self, ctx) -> dict:
        if self.box is None:
            return {}
        m, half, depth_range = self.box
        return {"size": SIZE, "half_size_m": half, "texel_m": 2 * half / SIZE, "depth_range_m": depth_range,
                "view_proj": m.tolist(), "blur_radius": ctx.inputs.params[self.name]["blur_radius"]}
