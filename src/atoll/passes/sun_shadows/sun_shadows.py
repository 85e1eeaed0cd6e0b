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

Quality presets choose the cascade count (`cascades`, 1-5: fewer cascades end the sun's shadows
nearer, as CryEngine's lower specs do; 3 at low) and the map size (`map_size`: 512 at low, 2048
at high and very_high); the layers past the count are cleared and marked invalid in the table.

Writes `sun_shadow_maps` (depth32float, 1024^2 by default, one layer per cascade) and `sun_cascades`
(rgba32float, 8 x 5: per cascade its view-projection as 4 column texels, then (valid, metres per
texel, depth range in metres, slice far end), then the slice sphere (centre, radius)); the shadow
mask reads both. A disabled pass leaves the maps at depth 1 and the table at 0 = no cascade: lit.
See docs/shadows.md.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...draw import View, draw_scene
from ...draw.terrain import LIGHT_SLOT, light_view_pipeline
from ...graph import Buffer, Input, Pass, Program, Setting, Tex
from ...graph.context import unchanged
from ...scene.light_space import columns, fit_cascades, scene_bounds

CASCADES = 5
RESOLUTION = 1024
TABLE_WIDTH = 8
RECEIVER_MARGIN_M = 1.0   # past a cascade's receivers: the mask's normal offset moves a lookup a little


class SunShadowPass(Pass):
    name = "sun_shadows"
    purpose = "sun cascaded shadow maps: 5 texel-snapped boxes around slices of the view frustum"
    inputs = (Input("vegetation_batches", optional=True),)   # this frame's plants (passes/vegetation)
    outputs = (
        Tex("sun_shadow_maps", "depth32float", fixed=("map_size", "map_size"), layers=CASCADES, neutral=(1.0,),
            display="unit", about="sun cascades: light-space depth, one array layer per cascade"),
        Tex("sun_cascades", "rgba32float", fixed=(TABLE_WIDTH, CASCADES),
            about="per cascade: view-projection columns, (valid, texel m, depth range m, far m), sphere"),
    )
    settings = {
        "first_split": Setting(6.0, "metres: camera depth where cascade 0 ends", range=(0.01, 1e4)),
        "split_ratio": Setting(3.0, "each slice ends this many times farther than the last (they must grow)",
                               range=(1.01, 100)),
        "depth_bias": Setting(40, "rasteriser constant bias (depth32float units)", range=(-100000, 100000)),
        "slope_bias": Setting(1.5, "rasteriser slope-scaled bias", range=(-100, 100)),
        "snap": Setting(1, "1: snap boxes to whole texels (0 shows the shimmer it prevents)", choices=(0, 1)),
        "cascades": Setting(CASCADES, "how many of the array's layers are fitted and drawn",
                            choices=(1, 2, 3, 4, 5), presets={"low": 3}),
        "terrain": Setting(0, "1: the terrain casts into the cascades too (0: objects and vegetation only; the "
                           "terrain's own shadow comes from the terrain VSM, as the report does)", choices=(0, 1)),
        "far_refresh": Setting(3, "cascades from this one on whose box and sun stand still are redrawn in turn, "
                                  "one a frame (their static casters are unchanged; 5: all every frame)",
                               choices=(1, 2, 3, 4, 5)),
        "cull_receivers": Setting(1, "1: each cascade draws the plants whose shadow reaches the pixels it serves "
                                     "(view depth up to the next slice's end); 0: all in its box that shadow the view",
                                  choices=(0, 1)),
        "map_size": Setting(RESOLUTION, "texels a side of each cascade's map", choices=(256, 512, 1024, 2048, 4096),
                            presets={"low": 512, "high": 2048, "very_high": 2048}),
    }
    buffers = (Buffer("light", "LightView", size=LIGHT_SLOT * CASCADES, dynamic=80),)   # one view per cascade
    programs = {"depth": Program("shadow_map.wgsl", ("frame", "light"))}

    def __init__(self, focus=None):
        self.focus = focus     # fit the cascades to this camera instead of the frame's (tests, debugging)
        self.cascades = []

    def setup(self, ctx) -> None:
        self._fitted = None    # (terrain, fit key, cascades): a still camera and sun fit nothing
        self._views = None     # (cascades, per cascade (View, patches key), slots bytes, table bytes)
        self.drawn = {}        # cascade -> what its layer was last drawn for (see _stale)
        self.turn = 0          # which of the standing far cascades is redrawn this frame
        self.skipped = []      # this frame's cascades kept from an earlier frame (report)

    def neutralised(self, ctx) -> None:
        self.drawn = {}
        if getattr(self, "_views", None) is not None:
            self._views["table_in"] = None   # the neutral clear zeroed the table

    def _stale(self, ctx, p, sun_up: bool) -> list[bool]:
        """Per fitted cascade, whether its layer must be drawn this frame. A cascade from
        `far_refresh` on whose box, sun and casters are what its layer was drawn for is kept,
        except for one such cascade a frame, in turn (the wind-bent plants move a little; at that
        range much less than a texel). Everything else is drawn."""
        keys = []
        for c in self.cascades:
            keys.append((ctx.textures["sun_shadow_maps"], ctx.inputs.drawables.terrain, ctx.inputs.drawables.objects,
                         (c.view_proj.tobytes(), sun_up, int(p["terrain"]), int(p["depth_bias"]),
                          float(p["slope_bias"]), int(p["cull_receivers"]))))
        standing = [k for k, key in enumerate(keys) if k >= int(p["far_refresh"]) and k in self.drawn
                    and unchanged(self.drawn[k][:3], key[:3]) and self.drawn[k][3] == key[3]]
        redraw = standing[self.turn % len(standing)] if standing else None
        self.turn += 1
        for k, key in enumerate(keys):
            if k not in standing or k == redraw:
                self.drawn[k] = key
        self.skipped = [k for k in standing if k != redraw]
        return [k not in self.skipped for k in range(len(keys))]

    def _fit(self, ctx) -> list:
        """The cascades, fitted again only when the camera, the sun, the terrain or the settings
        changed (the boxes depend on nothing else)."""
        camera = self.focus or ctx.inputs.camera
        p = self.values(ctx)
        count = int(p["cascades"])
        sun = ctx.inputs.scene.sun.direction()
        terrain = ctx.inputs.scene.terrain
        key = (tuple(map(float, camera.eye)), tuple(map(float, camera.target)), float(camera.fov_y_deg),
               float(camera.near), float(camera.far), float(camera.aspect), tuple(map(float, sun)),
               self.resolution(ctx), float(p["first_split"]), float(p["split_ratio"]), count, bool(p["snap"]))
        kept = getattr(self, "_fitted", None)
        if kept is None or kept[0] is not terrain or kept[1] != key:
            cascades = fit_cascades(camera, sun, scene_bounds(ctx.inputs.scene), self.resolution(ctx),
                                    p["first_split"], p["split_ratio"], count, snap=bool(p["snap"]))
            kept = self._fitted = (terrain, key, cascades)
        return kept[2]

    def receiver_reach(self, k: int, p) -> float | None:
        """The farthest view depth of the pixels cascade k can shadow (None: all): the shadow mask
        starts its search one cascade before a pixel's own slice, so cascade k serves slices up to
        k + 1 only: plants whose shadow ends farther away shadow none of them, however much of
        its box (its column toward the sun, across the island at a low sun) they stand in."""
        if not int(p["cull_receivers"]) or k + 1 >= len(self.cascades):
            return None
        return self.cascades[k + 1].far + RECEIVER_MARGIN_M

    @staticmethod
    def resolution(ctx) -> int:
        return ctx.textures["sun_shadow_maps"].size[0]

    def encode(self, ctx, encoder) -> None:
        p = self.values(ctx)
        self.cascades = self._fit(ctx)
        prog = ctx.program(self, "depth")
        pipeline = light_view_pipeline(ctx, prog, self.name, "depth32float", cull_mode="front",
                                       depth_bias=int(p["depth_bias"]), slope_bias=float(p["slope_bias"]))
        bind = prog.bind_group(ctx)
        table_tex = ctx.textures["sun_cascades"]
        views = self._cascade_views(ctx, bind)
        ctx.write_buffer(self, "light", views["slots"])
        if views.get("table_in") is not table_tex:   # the table changes with the boxes only
            ctx.device.queue.write_texture({"texture": table_tex, "mip_level": 0, "origin": (0, 0, 0)},
                                           views["table"], {"offset": 0, "bytes_per_row": TABLE_WIDTH * 16,
                                                            "rows_per_image": CASCADES}, (TABLE_WIDTH, CASCADES, 1))
            views["table_in"] = table_tex
        sun_up = ctx.inputs.scene.sun.direction()[2] > -0.05
        terrain = bool(p["terrain"])
        stale = self._stale(ctx, p, sun_up)
        veg = ctx.get("vegetation_batches")
        if veg is not None and sun_up:   # the plants in each box, culled on the GPU before the draws
            # every cascade, kept ones too: each keeps its slot, so a still camera culls nothing
            veg.cull_lights(ctx, encoder, [c.view_proj for c in self.cascades],
                            [self.receiver_reach(k, p) for k in range(len(self.cascades))])
        for k in range(len(self.cascades), CASCADES):   # past the preset's count: cleared, unused
            self.drawn.pop(k, None)
            ctx.render_pass(encoder, color_attachments=[], depth_stencil_attachment={
                "view": ctx.view("sun_shadow_maps", k), "depth_clear_value": 1.0,
                "depth_load_op": "clear", "depth_store_op": "store"}).end()
        for k, c in enumerate(self.cascades):
            if not stale[k]:
                continue       # the layer still holds this box's casters (far_refresh)
            rp = ctx.render_pass(encoder, color_attachments=[], depth_stencil_attachment={
                "view": ctx.view("sun_shadow_maps", k), "depth_clear_value": 1.0,
                "depth_load_op": "clear", "depth_store_op": "store"})
            if sun_up:  # below the horizon the sun casts nothing: the cleared map says lit, N.L says dark
                rp.set_pipeline(pipeline)
                rp.set_bind_group(0, bind, [k * LIGHT_SLOT])
                view = views["views"][k]
                if terrain:   # the patches follow the eye's LOD rings: selected each frame
                    view = replace(view, patches=ctx.inputs.scene.terrain.select_draws(view.eye, view.planes))
                draw_scene(ctx, rp, view, "shadow", ctx.get("vegetation_batches"))
            rp.end()

    def _cascade_views(self, ctx, bind) -> dict:
        """Per fitted cascade its light View (planes, view-projection, group 0), the light slots'
        bytes and the table's: made again only when the cascades were fitted again (or the eye or
        the bind group changed)."""
        eye = tuple(map(float, ctx.inputs.camera.eye))
        kept = self._views
        if kept is not None and kept["cascades"] is self.cascades and kept["eye"] == eye and kept["bind"] is bind:
            return kept
        slots = np.zeros((CASCADES, LIGHT_SLOT // 4), np.float32)
        table = np.zeros((CASCADES, TABLE_WIDTH, 4), np.float32)
        for k, c in enumerate(self.cascades):
            slots[k, :16] = c.view_proj.T.ravel()
            table[k, :4] = columns(c.view_proj)
            table[k, 4] = (1.0, c.texel, c.depth_range, c.far)
            table[k, 5] = (*c.center, c.radius)
        views = [View.light(eye, c.view_proj, (bind, [k * LIGHT_SLOT])) for k, c in enumerate(self.cascades)]
        self._views = {"cascades": self.cascades, "eye": eye, "bind": bind, "views": views,
                       "slots": slots.tobytes(), "table": table.tobytes(), "table_in": None}
        return self._views

    def report(self, ctx) -> dict:
        p = self.values(ctx)
        return {"resolution": self.resolution(ctx), "count": len(self.cascades), "splits_m": [self.cascades[0].near] + [c.far for c in self.cascades]
                if self.cascades else [], "cascades": [c.to_dict() for c in self.cascades],
                "split_ratio": p["split_ratio"], "kept_from_earlier_frame": list(self.skipped)}
