"""Point-light shadows: each light's six cube faces unfolded into one regular 2D depth texture.

The report: cube shadows stored in a regular 2D texture. The layout is unconfirmed; ours: per
light a 3 x 2 block of square tiles (faces +X, -X, +Y, -Y, +Z, -Z; face k at column k % 3, row
k // 3), lights stacked downwards. A tile is 256 texels of face plus a 4-texel border on every
side, rendered with the face's frustum widened to cover the border, so filter taps near a face's
edge read real depths of the neighbouring directions and never the next tile. Lookups pick the
face by the largest component of (receiver - light) (shaders/shadow_sampling.wgsl cube_face).
Depth is linear distance / radius, written by the fragment stage (CryEngine compares distances).
The lamps and their casters (terrain and objects; vegetation casts no lamp shadow) stand still,
so the atlas is drawn again only when the lights, the casters, the patches each face selects
(their LOD follows the camera) or the textures change: a still camera redraws nothing.

Writes `point_shadow_atlas` (depth32float) and `point_shadow_lights` (rgba32float, 32 x 3: per
light 6 face view-projections as 4 column texels each, then (position, radius), then (valid,
face texels, border texels, tile texels)). Disabled: atlas at 1 and table at 0: lit.
See docs/shadows.md.
"""

from __future__ import annotations

import numpy as np

from ...draw import View, draw_scene
from ...draw.terrain import LIGHT_SLOT, light_view_pipeline
from ...graph import Buffer, Pass, Program, Tex
from ...graph.context import unchanged
from ...scene.light_space import ATLAS_COLUMNS, cube_face_matrix, frustum_planes
from ...scene.lights import MAX_POINT_LIGHTS

FACE = 256
BORDER = 4
TILE = FACE + 2 * BORDER
NEAR = 0.05
TABLE_WIDTH = 32


def light_box_planes(position, radius: float) -> np.ndarray:
    """The six planes of the cube around a light's sphere of influence (patch culling)."""
    p = np.asarray(position, dtype=np.float64)
    rows = []
    for axis in range(3):
        n = np.zeros(3)
        n[axis] = 1.0
        rows += [(*n, -(p[axis] - radius)), (*(-n), p[axis] + radius)]
    return np.array(rows)


class PointShadowPass(Pass):
    name = "point_shadows"
    purpose = "point-light cube shadows: six faces per light unfolded into one 2D atlas with borders"
    outputs = (
        Tex("point_shadow_atlas", "depth32float", fixed=(ATLAS_COLUMNS * TILE, 2 * TILE * MAX_POINT_LIGHTS),
            neutral=(1.0,), display="unit", about="cube faces 3 x 2 per light: distance / radius"),
        Tex("point_shadow_lights", "rgba32float", fixed=(TABLE_WIDTH, MAX_POINT_LIGHTS),
            about="per light: 6 face view-projections, (position, radius), (valid, face, border, tile)"),
    )

    buffers = (Buffer("light", "LightView", size=LIGHT_SLOT * 6 * MAX_POINT_LIGHTS, dynamic=80),)  # one per face
    programs = {"depth": Program("point_shadow.wgsl", ("frame", "light"))}

    def __init__(self):
        self.faces = []

    def setup(self, ctx) -> None:
        self._lights = None    # (light key, table texture) the face matrices were uploaded for
        self._drawn = None     # what the atlas was last drawn for
        self._selected = None  # (lights and eye, terrain, the faces' patch selections)
        self._planes = None    # (light key, per light its box's and its faces' planes)
        self.kept = False      # this frame kept the atlas of an earlier frame

    def neutralised(self, ctx) -> None:
        self._lights = self._drawn = None

    def _upload_faces(self, ctx, lights, key) -> None:
        """The faces' view-projections into the pass's light views and the lookup table, when
        the lights change."""
        widen = (FACE / 2 + BORDER) / (FACE / 2)   # tan of the widened half angle
        slots = np.zeros((6 * MAX_POINT_LIGHTS, LIGHT_SLOT // 4), np.float32)
        table = np.zeros((MAX_POINT_LIGHTS, TABLE_WIDTH, 4), np.float32)
        self.faces = []
        for i, light in enumerate(lights):
            mats = [cube_face_matrix(light.position, f, NEAR, light.radius, widen) for f in range(6)]
            self.faces.append(mats)
            for f, m in enumerate(mats):
                slots[6 * i + f, :16] = m.T.ravel()
                slots[6 * i + f, 16:20] = (*light.position, light.radius)
                table[i, 4 * f:4 * f + 4] = m.T
            table[i, 24] = (*light.position, light.radius)
            table[i, 25] = (1.0, FACE, BORDER, TILE)
        ctx.write_buffer(self, "light", slots.tobytes())
        ctx.device.queue.write_texture(
            {"texture": ctx.textures["point_shadow_lights"], "mip_level": 0, "origin": (0, 0, 0)}, table.tobytes(),
            {"offset": 0, "bytes_per_row": TABLE_WIDTH * 16, "rows_per_image": MAX_POINT_LIGHTS},
            (TABLE_WIDTH, MAX_POINT_LIGHTS, 1))
        self._lights = (key, ctx.textures["point_shadow_lights"], ctx.pass_buffer(self, "light"))

    def _face_draws(self, ctx, lights) -> list:
        """Per light and face, the terrain patches in the face's frustum and the light's box
        (kept while the lights, the terrain and the eye stay)."""
        terrain, eye = ctx.inputs.scene.terrain, ctx.inputs.camera.eye
        key = (self._lights[0], tuple(map(float, eye)))
        kept = self._selected
        if kept is not None and kept[0] == key and kept[1] is terrain:
            return kept[2]
        # the lights' planes follow the lights only: made once per light key (a moving eye
        # selects again with the same planes)
        planes = self._planes
        if planes is None or planes[0] != self._lights[0]:
            planes = self._planes = (self._lights[0], [
                (light_box_planes(light.position, light.radius), [frustum_planes(m) for m in self.faces[i]])
                for i, light in enumerate(lights)])
        out = []
        for box, faces in planes[1]:
            keep = set(terrain.select_draws(eye, box))
            out.append([tuple(filter(keep.__contains__, terrain.select_draws(eye, f))) for f in faces])
        self._selected = (key, terrain, out)
        return out

    def encode(self, ctx, encoder) -> None:
        lights = ctx.inputs.scene.lights[:MAX_POINT_LIGHTS]
        key = tuple((tuple(map(float, light.position)), float(light.radius)) for light in lights)
        if self._lights is None or self._lights[0] != key or not unchanged(
                self._lights[1:], (ctx.textures["point_shadow_lights"], ctx.pass_buffer(self, "light"))):
            self._upload_faces(ctx, lights, key)
        draws = self._face_draws(ctx, lights)
        params = tuple(sorted(ctx.inputs.params.get(self.name, {}).items()))
        drawn = ((key, params), draws, ctx.textures["point_shadow_atlas"], ctx.inputs.drawables.terrain,
                 ctx.inputs.drawables.objects)
        self.kept = self._drawn is not None and self._drawn[:2] == drawn[:2] and unchanged(self._drawn[2:], drawn[2:])
        if self.kept:
            return
        self._drawn = drawn
        rp = ctx.render_pass(encoder, color_attachments=[], depth_stencil_attachment={
            "view": ctx.view("point_shadow_atlas"), "depth_clear_value": 1.0,
            "depth_load_op": "clear", "depth_store_op": "store"})
        prog = ctx.program(self, "depth")
        terrain_pipe = light_view_pipeline(ctx, prog, self.name, "depth32float", cull_mode="front", fragment=True)
        bind = prog.bind_group(ctx)
        for i, light in enumerate(lights):
            for f, m in enumerate(self.faces[i]):
                x, y = (f % ATLAS_COLUMNS) * TILE, (2 * i + f // ATLAS_COLUMNS) * TILE
                rp.set_viewport(x, y, TILE, TILE, 0.0, 1.0)
                rp.set_pipeline(terrain_pipe)   # per face: the objects' draw below sets its own
                rp.set_bind_group(0, bind, [(6 * i + f) * LIGHT_SLOT])
                view = View.light(ctx.inputs.camera.eye, m, (bind, [(6 * i + f) * LIGHT_SLOT]),
                                  list(draws[i][f]), reach=(*light.position, light.radius))
                draw_scene(ctx, rp, view, "point_shadow")
        rp.end()

    def report(self, ctx) -> dict:
        return {"face_texels": FACE, "border_texels": BORDER, "tile_texels": TILE, "layout": "3x2 per light",
                "lights": [{**light.to_dict(), "faces_view_proj": [m.tolist() for m in mats]}
                           for light, mats in zip(ctx.inputs.scene.lights, self.faces)]}
