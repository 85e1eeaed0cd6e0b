"""Sun shadows: cascaded shadow maps in a depth texture array (the report's CSM for the sun).

Five cascades (CryEngine's count), each slice about 3x the depth of the last: camera depths
0.25-6-18-54-162-486 m by default (CryEngine 2's exact ranges are unconfirmed; CE5's defaults
grow 3x from a 3 m half-size, and ours match that growth). Each cascade is a square box around
the bounding sphere of its slice of the view frustum: the sphere's size depends on the slice and
the field of view only, so the box never changes size as the camera turns, and its centre is
snapped to whole shadow texels in the sun's light space (scene/light_space.py), so a moving
camera never makes the shadow edges shimmer. The box's depth reaches from every caster in the
scene toward the sun down to the back of the sphere.

Bias (our choice; the report gives none): casters are drawn with their front faces culled, i.e.
the map stores the surfaces facing away from the sun (for the closed, heightfield-like terrain
those lie behind the lit surface, which then cannot shadow itself: no acne); a small rasteriser
depth + slope bias covers the terminator, where front and back faces meet. The shadow mask adds
a receiver bias of a fraction of a texel.

Quality presets (frame/presets.py) choose the cascade count (`cascades`, 1-5: fewer cascades end
the sun's shadows nearer, as CryEngine's lower specs do) and the map size (a `fixed` override of
sun_shadow_maps); the layers past the count are cleared and marked invalid in the table.

Writes `sun_shadow_maps` (depth32float, 1024^2 by default, one layer per cascade) and `sun_cascades`
(rgba32float, 8 x 5: per cascade its view-projection as 4 column texels, then (valid, metres per
texel, depth range in metres, slice far end), then the slice sphere (centre, radius)); the shadow
mask reads both. A disabled pass leaves the maps at depth 1 and the table at 0 = no cascade: lit.
"""

from __future__ import annotations

import numpy as np
import wgpu

from ...draw import View, draw_scene
from ...draw.terrain import LIGHT_SLOT, light_view_bind_group, light_view_pipeline
from ...graph import Input, Pass, Tex
from ...scene.light_space import columns, fit_cascades, frustum_planes, scene_bounds

CASCADES = 5
RESOLUTION = 1024
TABLE_WIDTH = 8


class SunShadowPass(Pass):
    name = "sun_shadows"
    purpose = "sun cascaded shadow maps: 5 texel-snapped boxes around slices of the view frustum"
    inputs = (Input("vegetation_batches", optional=True),)   # this frame's plants (passes/vegetation)
    creates = (
        Tex("sun_shadow_maps", "depth32float", fixed=(RESOLUTION, RESOLUTION), layers=CASCADES, neutral=(1.0,),
            display="unit", about="sun cascades: light-space depth, one array layer per cascade"),
        Tex("sun_cascades", "rgba32float", fixed=(TABLE_WIDTH, CASCADES),
            about="per cascade: view-projection columns, (valid, texel m, depth range m, far m), sphere"),
    )
    params = {
        "first_split": 6.0,    # metres: camera depth where cascade 0 ends
        "split_ratio": 3.0,    # each slice ends this many times farther than the last
        "depth_bias": 40,      # rasteriser constant bias (depth32float units of 2^-23 scaled)
        "slope_bias": 1.5,     # rasteriser slope-scaled bias
        "snap": 1,             # 1: snap boxes to whole texels (0 shows the shimmer it prevents)
        "cascades": CASCADES,  # how many of the array's layers are fitted and drawn (1..5)
    }
    limits = {"first_split": (0.01, 1e4), "split_ratio": (1.01, 100)}  # cascades must grow

    def __init__(self, focus=None):
        self.focus = focus     # fit the cascades to this camera instead of the frame's (tests, debugging)
        self.cascades = []

    def setup(self, ctx) -> None:
        self.module = ctx.shader(__file__, "shadow_map.wgsl")
        self.views = ctx.device.create_buffer(label="sun-light-views", size=LIGHT_SLOT * CASCADES,
                                              usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST)
        self.bind = light_view_bind_group(ctx, self.views, 80)

    def _fit(self, ctx) -> list:
        camera = self.focus or ctx.inputs.camera
        p = ctx.inputs.params[self.name]
        count = int(min(max(p["cascades"], 1), CASCADES))
        return fit_cascades(camera, ctx.inputs.scene.sun.direction(), scene_bounds(ctx.inputs.scene), self.resolution(ctx),
                            p["first_split"], p["split_ratio"], count, snap=bool(p["snap"]))

    @staticmethod
    def resolution(ctx) -> int:
        return ctx.textures["sun_shadow_maps"].size[0]

    def encode(self, ctx, encoder) -> None:
        p = ctx.inputs.params[self.name]
        self.cascades = self._fit(ctx)
        pipeline = light_view_pipeline(ctx, self.module, self.name, "depth32float", cull_mode="front",
                                       depth_bias=int(p["depth_bias"]), slope_bias=float(p["slope_bias"]))
        slots = np.zeros((CASCADES, LIGHT_SLOT // 4), np.float32)
        table = np.zeros((CASCADES, TABLE_WIDTH, 4), np.float32)
        for k, c in enumerate(self.cascades):
            slots[k, :16] = c.view_proj.T.ravel()
            table[k, :4] = columns(c.view_proj)
            table[k, 4] = (1.0, c.texel, c.depth_range, c.far)
            table[k, 5] = (*c.center, c.radius)
        ctx.device.queue.write_buffer(self.views, 0, slots.tobytes())
        ctx.device.queue.write_texture({"texture": ctx.textures["sun_cascades"], "mip_level": 0, "origin": (0, 0, 0)},
                                       table.tobytes(), {"offset": 0, "bytes_per_row": TABLE_WIDTH * 16,
                                                         "rows_per_image": CASCADES}, (TABLE_WIDTH, CASCADES, 1))
        sun_up = ctx.inputs.scene.sun.direction()[2] > -0.05
        for k in range(len(self.cascades), CASCADES):   # past the preset's count: cleared, unused
            ctx.render_pass(encoder, color_attachments=[], depth_stencil_attachment={
                "view": ctx.view("sun_shadow_maps", k), "depth_clear_value": 1.0,
                "depth_load_op": "clear", "depth_store_op": "store"}).end()
        for k, c in enumerate(self.cascades):
            rp = ctx.render_pass(encoder, color_attachments=[], depth_stencil_attachment={
                "view": ctx.view("sun_shadow_maps", k), "depth_clear_value": 1.0,
                "depth_load_op": "clear", "depth_store_op": "store"})
            if sun_up:  # below the horizon the sun casts nothing: the cleared map says lit, N.L says dark
                rp.set_pipeline(pipeline)
                rp.set_bind_group(0, self.bind, [k * LIGHT_SLOT])
                eye = ctx.inputs.camera.eye
                view = View.light(eye, c.view_proj, (self.bind, [k * LIGHT_SLOT]),
                                  ctx.inputs.scene.terrain.select_draws(eye, frustum_planes(c.view_proj)))
                draw_scene(ctx, rp, view, "shadow", ctx.get("vegetation_batches"))
            rp.end()

    def report(self, ctx) -> dict:
        p = ctx.inputs.params[self.name]
        return {"resolution": self.resolution(ctx), "count": len(self.cascades), "splits_m": [self.cascades[0].near] + [c.far for c in self.cascades]
                if self.cascades else [], "cascades": [c.to_dict() for c in self.cascades],
                "split_ratio": p["split_ratio"]}
