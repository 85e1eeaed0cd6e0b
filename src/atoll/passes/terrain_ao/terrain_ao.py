"""Terrain AO as the report describes it (docs/ambient-occlusion.md#terrain_ao), into the AO target's G.

Per terrain patch the frame draws, in one render pass over the prepass depth-stencil (depth read
only): its AABB, bottom at the patch's lowest point and stretched upward to where its AO is open
everywhere (over its canopy and 2 m over its ground: open_above), at most `box_height` m, twice with
depth test on (less-equal), depth and colour writes off, stencil ALWAYS, KEEP except
depth-fail = REPLACE: first culling front faces with reference 6 (marks every pixel whose surface
is in front of the box's back faces), then culling back faces, ZERO on depth-fail (clears the
pixels whose surface is in front of its front faces: the weapon, objects before the box). Stencil
6 is left exactly where the visible surface lies inside the box. Then the box's screen rectangle
with stencil EQUAL 6 writes G only, and its stencil pass op zeroes the marks, so the next patch's
rectangle never sees them. The same rectangle draw writes 1 into `terrain_ao_mask`: the stencil
mask made visible. Where the whole box lies in front of the near plane (all but the patches at
the eye), the second and third draws are one: the front faces with stencil EQUAL 6 shade where
the depth test passes and zero where it fails (each pixel the box covers has one front-face
fragment), over the box's own pixels instead of its bounding rectangle.

`batched` 1 (high and very_high, the GPU presets) draws the same boxes and rectangles without the
patch order: every box in one instanced draw, both faces, counting where the depth test fails (a
back face behind the surface +1, a front face -1, wrapping). The count is 1 exactly where the
surface lies inside a box and 0 in front of it or beyond, in any order and with the eye inside a
box (as z-fail shadow volumes). Then every rectangle in one instanced draw with NOT-EQUAL 0, each
taking the surface over its own footprint (the boxes stand side by side; elsewhere it discards).
Two draws a frame instead of ~300 commands; on the software rasteriser the rectangles then shade
every marked pixel under them before discarding, so the pass took about twice as long there
(35 -> 60-80 cpu-ms at 640x360), hence patch by patch at low and medium.

The shader: P = camera + per-vertex view vector * d; patch UV = (P.xy - the patch's min corner) /
patch size (the report's "corner nearest the world origin": Crysis's terrain starts at the origin;
ours is centred on it, so the min corner is the one meant); TerrainInfo0/1
(scene/terrain_info.py, baked with the terrain) give the static AO, terrain and vegetation height;
darker the deeper under the canopy top, opened by static sky access, the ground itself taking the
static AO, faded out with view depth (Crysis's cubic fade).

Choices where the reference says "unconfirmed": depth compare less-equal; the static AO read
from TerrainInfo0.A (R holds the same value); canopy_darkening 0.1 / m (TerrainAOInfo.g),
strength 1 (TerrainAOInfo.r = 0), fade 1024 m (Crysis's constant); 65x65 texels per patch;
box stretched 40 m (above any canopy the density rule grows) and grown 5 cm on the other faces
(a surface exactly on the face two patches share otherwise falls in neither through rounding). Patches whose terrain lies wholly
below -2 m are skipped: only the opaque sea plane can be in their boxes, and it reads 1 there
(above the ground, no vegetation under water).
"""

from __future__ import annotations

import numpy as np
import wgpu

from ...graph import Buffer, Pass, Program, Sampler, Setting, Tex, Use
from ...graph.context import unchanged
from ...scene.terrain_info import ATLAS, TILE, VEG_UNIT_M, bake as bake_terrain_info

_STENCIL_MARK = 6
_SKIP_BELOW_M = -2.0
_OPEN_MARGIN_M = 0.1
_BOX_MARGIN_M = 0.05   # terrain_ao.wgsl BOX_MARGIN_M


def open_above(info, patches) -> np.ndarray:
    """Per patch, the height above which its terrain AO is exactly 1 (open), so its box needs to
    reach no higher: over both its canopy top and 2 m over its ground (shade_terrain_ao: above
    the vegetation the canopy term is 1, so is the static-AO blend 2 m up). The shader's bilinear
    taps stay within the tile's texels; the margin covers their float16 rounding. Most patches
    then stand a few metres tall instead of box_height: their boxes and rectangles cover far
    fewer pixels (beach sand: ~2 m above the ground instead of 40)."""
    out = np.empty(len(patches), np.float32)
    for k, p in enumerate(patches):
        tx, ty = info.tiles[k]
        t = info.info1[ty:ty + TILE, tx:tx + TILE].astype(np.float64)
        zt = t[..., 3] * (p.aabb_max[2] - p.aabb_min[2]) + p.aabb_min[2]
        out[k] = max((zt + VEG_UNIT_M * t[..., 1]).max(), zt.max() + 2.0) + _OPEN_MARGIN_M
    return out


def _unit_box() -> np.ndarray:
    """36 vertices of the unit cube, triangles counter-clockwise seen from outside."""
    tris = []
    for axis in range(3):
        for side in (0.0, 1.0):
            u, v = (axis + 1) % 3, (axis + 2) % 3
            quad = []
            for a, b in ((0, 0), (1, 0), (1, 1), (0, 1)):
                p = np.zeros(3)
                p[axis], p[u], p[v] = side, a, b
                quad.append(p)
            q = [quad[0], quad[1], quad[2], quad[0], quad[2], quad[3]]
            normal = np.zeros(3)
            normal[axis] = 1.0 if side else -1.0
            if np.cross(q[1] - q[0], q[2] - q[0]) @ normal < 0:   # wound inward: flip
                q = [q[0], q[2], q[1], q[3], q[5], q[4]]
            tris += q
    return np.array(tris, np.float32)


def _stencil(compare: str, depth_fail: str = "keep", pass_op: str = "keep") -> dict:
    return {"compare": compare, "fail_op": "keep", "depth_fail_op": depth_fail, "pass_op": pass_op}


class TerrainAoPass(Pass):
    name = "terrain_ao"
    purpose = "terrain AO into the AO target's G: per-patch stencil boxes, screen rectangle, TerrainInfo"
    inputs = ("depth", "linear_depth")
    modifies = ("ao",)
    # The TerrainInfo atlases are uploaded once per terrain, so they live across frames (outputs,
    # which the frame report captures), though no later pass reads them.
    outputs = (
        Tex("terrain_info0", "rgba8unorm", fixed=(ATLAS, ATLAS), neutral=(1.0, 1.0, 0.0, 1.0),
            about="TerrainInfo0 atlas (65x65 texels a patch): R = A = static AO, G = terrain sky access, B = canopy"),
        Tex("terrain_info1", "rgba16float", fixed=(ATLAS, ATLAS), display="unit",
            about="TerrainInfo1 atlas: R = A = height in the patch's z range, G = vegetation height / 32 m"),
        Tex("terrain_ao_mask", "r8unorm", display="unit",
            about="the Terrain AO stencil mask (the surface inside a patch box), made visible"),
    )
    settings = {
        "canopy_darkening": Setting(0.1, "TerrainAOInfo.g: 1 / metres under the vegetation top to go dark",
                                    range=(0, 100)),
        "fade_distance": Setting(1024.0, "metres (view depth) where the effect has faded out", range=(1, 1e6)),
        "strength": Setting(1.0, "1 - TerrainAOInfo.r", range=(0, 4)),
        "box_height": Setting(40.0, "metres the AABB is stretched above the patch's highest point", range=(0, 1e4)),
        "batched": Setting(0, "1: all boxes in one draw counting in the stencil, all rectangles in another (2 draws "
                              "a frame, for GPUs); 0: patch by patch, 3 draws each (the software rasteriser: its "
                              "stencil test rejects the other patches' pixels before they are shaded, ~half the "
                              "pass's time)", choices=(0, 1), presets={"high": 1, "very_high": 1}),
    }
    buffers = (Buffer("patches", "array<Patch>", kind="storage", size=48),)   # per patch: lo, hi, tile (grows)
    samplers = (Sampler("bilinear"),)
    programs = {"terrain_ao": Program("terrain_ao.wgsl", ("frame", "settings", "patches", "linear_depth",
                                                          Use("terrain_info0", "info0"), Use("terrain_info1", "info1"),
                                                          "bilinear"))}

    def setup(self, ctx) -> None:
        dev = ctx.device
        prog = ctx.program(self, "terrain_ao")
        module, self.layout = prog.module, prog.pipeline_layout
        depth_fmt = ctx.formats["depth"]
        silent = [{"format": "rgba8unorm", "write_mask": 0}, {"format": "r8unorm", "write_mask": 0}]

        def boxes(cull: str, front: dict, back: dict, label: str):
            return ctx.pipeline((self.name, label, depth_fmt), lambda: dev.create_render_pipeline(
                label=f"{self.name}:{label}", layout=self.layout,
                vertex={"module": module, "entry_point": "vs_box", "buffers": [
                    {"array_stride": 12, "step_mode": "vertex",
                     "attributes": [{"format": "float32x3", "offset": 0, "shader_location": 0}]}]},
                primitive={"topology": "triangle-list", "cull_mode": cull, "front_face": "ccw"},
                depth_stencil={"format": depth_fmt, "depth_write_enabled": False, "depth_compare": "less-equal",
                               "stencil_front": front, "stencil_back": back,
                               "stencil_read_mask": 0xFF, "stencil_write_mask": 0xFF},
                fragment={"module": module, "entry_point": "fs_box", "targets": silent}))

        def face():   # front faces: shade where the surface is inside (stencil 6, depth passes)
            st = _stencil("equal", depth_fail="zero", pass_op="zero")
            return ctx.pipeline((self.name, "face", depth_fmt), lambda: dev.create_render_pipeline(
                label=f"{self.name}:face", layout=self.layout,
                vertex={"module": module, "entry_point": "vs_face", "buffers": [
                    {"array_stride": 12, "step_mode": "vertex",
                     "attributes": [{"format": "float32x3", "offset": 0, "shader_location": 0}]}]},
                primitive={"topology": "triangle-list", "cull_mode": "back", "front_face": "ccw"},
                depth_stencil={"format": depth_fmt, "depth_write_enabled": False, "depth_compare": "less-equal",
                               "stencil_front": st, "stencil_back": st,
                               "stencil_read_mask": 0xFF, "stencil_write_mask": 0xFF},
                fragment={"module": module, "entry_point": "fs_face", "targets": [
                    {"format": "rgba8unorm", "write_mask": wgpu.ColorWrite.GREEN},
                    {"format": "r8unorm", "write_mask": wgpu.ColorWrite.RED}]}))

        def rect(compare: str, entry: str):
            st = _stencil(compare, pass_op="zero")
            return ctx.pipeline((self.name, "rect", compare, depth_fmt), lambda: dev.create_render_pipeline(
                label=f"{self.name}:rect-{compare}", layout=self.layout,
                vertex={"module": module, "entry_point": "vs_rect"},
                primitive={"topology": "triangle-list", "cull_mode": "none"},
                depth_stencil={"format": depth_fmt, "depth_write_enabled": False, "depth_compare": "always",
                               "stencil_front": st, "stencil_back": st,
                               "stencil_read_mask": 0xFF, "stencil_write_mask": 0xFF},
                fragment={"module": module, "entry_point": entry, "targets": [
                    {"format": "rgba8unorm", "write_mask": wgpu.ColorWrite.GREEN},
                    {"format": "r8unorm", "write_mask": wgpu.ColorWrite.RED}]}))

        # Patch by patch: the back faces mark 6 (the reference), the front faces clear, the
        # rectangle takes EQUAL 6 and zeroes.
        self._patchwise = lambda: (boxes("front", *[_stencil("always", depth_fail="replace")] * 2, "box-back"),
                                   boxes("back", *[_stencil("always", depth_fail="zero")] * 2, "box-front"),
                                   rect("equal", "fs_rect"), face())
        # Batched: both faces in one draw counting (front -1, back +1), the rectangles NOT-EQUAL 0.
        self._batched = lambda: (boxes("none", _stencil("always", depth_fail="decrement-wrap"),
                                       _stencil("always", depth_fail="increment-wrap"), "boxes"),
                                 rect("not-equal", "fs_rect_own"))
        self.box_vb = ctx.pipeline(("terrain-ao-box",), lambda: dev.create_buffer_with_data(
            label="terrain-ao-box", data=_unit_box().tobytes(), usage=wgpu.BufferUsage.VERTEX))
        self._terrain = None      # the terrain whose patches and TerrainInfo are on the GPU
        self._bundle_key = None   # the objects the patch-by-patch bundles were recorded with
        self._bundles: dict = {}  # patch index -> its bundle, all recorded at once (a fixed pool)

    def _upload_terrain(self, ctx, terrain) -> None:
        """Patch records and the TerrainInfo atlases, once per terrain (and per allocation)."""
        dev = ctx.device
        if terrain.info is None:   # a terrain built without generate_island (crafted scenes)
            terrain.info = bake_terrain_info(terrain)
        info = terrain.info
        rec = np.zeros((len(terrain.patches), 3, 4), np.float32)
        for k, p in enumerate(terrain.patches):
            size = p.aabb_max[0] - p.aabb_min[0]
            rec[k, 0] = (p.aabb_min[0], p.aabb_min[1], p.aabb_min[2], 1.0 / size)
            rec[k, 1] = (p.aabb_max[0], p.aabb_max[1], p.aabb_max[2], float(p.aabb_max[2] >= _SKIP_BELOW_M))
            rec[k, 2, :2] = info.tiles[k]
        self.reach = rec[:, 2, 2] = open_above(info, terrain.patches) - rec[:, 1, 2]
        ctx.write_buffer(self, "patches", rec.tobytes())
        # Which patch a terrain draw belongs to: its LOD ranges' first indices.
        self.patch_of = {first: k for k, p in enumerate(terrain.patches) for first, _ in p.lod_ranges}
        self.skip = {k for k, p in enumerate(terrain.patches) if p.aabb_max[2] < _SKIP_BELOW_M}
        for name, data in (("terrain_info0", info.info0), ("terrain_info1", info.info1)):
            dev.queue.write_texture({"texture": ctx.textures[name], "mip_level": 0, "origin": (0, 0, 0)},
                                    data.tobytes(), {"offset": 0, "bytes_per_row": data.shape[1] * data.strides[1],
                                                     "rows_per_image": data.shape[0]}, (data.shape[1], data.shape[0], 1))
        self._terrain = terrain

    def patches_drawn(self, ctx) -> list[int]:
        """Indices of the patches whose boxes are drawn: patch by patch, those the camera draws;
        batched, all of them (the frustum clips the rest). Never those wholly under the sea."""
        if self.value(ctx, "batched"):
            return [k for k in range(len(ctx.inputs.scene.terrain.patches)) if k not in self.skip]
        ks = (self.patch_of.get(first) for first, _ in ctx.inputs.drawables.camera.patches)
        return [k for k in ks if k is not None and k not in self.skip]

    def encode(self, ctx, encoder) -> None:
        terrain = ctx.inputs.scene.terrain
        if self._terrain is not terrain:
            self._upload_terrain(ctx, terrain)
        rp = ctx.render_pass(
            encoder,
            color_attachments=[
                {"view": ctx.view("ao"), "load_op": "load", "store_op": "store"},
                {"view": ctx.view("terrain_ao_mask"), "clear_value": (0, 0, 0, 0), "load_op": "clear",
                 "store_op": "store"}],
            depth_stencil_attachment={"view": ctx.view("depth"), "depth_read_only": True,
                                      "stencil_load_op": "load", "stencil_store_op": "store"})
        rp.set_bind_group(0, ctx.program(self, "terrain_ao").bind_group(ctx))
        rp.set_vertex_buffer(0, self.box_vb)
        if self.value(ctx, "batched"):
            boxes, rect = self._batched()
            n = len(terrain.patches)   # the patches under the sea are flagged off in their records
            rp.set_stencil_reference(0)
            rp.set_pipeline(boxes)
            rp.draw(36, n, 0, 0)
            rp.set_pipeline(rect)
            rp.draw(6, n, 0, 0)
            drawn = n - len(self.skip)
            ctx.count(draws=2, triangles=14 * drawn)
        else:
            bundles = self._patch_bundles(ctx, terrain)
            drawn, listed, n_ahead = self._listed(ctx, terrain, bundles)
            # The stencil reference is pass state, which the bundles inherit; wgpu records it for
            # the GPU only once a pipeline that reads it is set in the pass itself (a bundle's own
            # set_pipeline does not), so one is set here first.
            rp.set_pipeline(self._patchwise()[0])
            rp.set_stencil_reference(_STENCIL_MARK)
            if drawn:
                rp.execute_bundles(listed)
            ctx.count(draws=3 * len(drawn) - n_ahead, triangles=26 * len(drawn) - 2 * n_ahead)
        rp.end()

    def _listed(self, ctx, terrain, bundles) -> tuple:
        """(drawn patches, their bundles, how many are ahead of the eye): made again only for a
        new camera View (draw/__init__.py keeps a still camera's), bundles, terrain or box height."""
        view = ctx.inputs.drawables.camera
        key = (view, bundles, terrain, float(self.value(ctx, "box_height")))
        kept = getattr(self, "_listing", None)
        if kept is not None and all(a is b for a, b in zip(kept[0][:3], key[:3])) and kept[0][3] == key[3]:
            return kept[1]
        drawn = self.patches_drawn(ctx)
        ahead = self._ahead_of_eye(ctx, terrain, drawn)
        out = (drawn, [bundles[k][int(f)] for k, f in zip(drawn, ahead)], int(ahead.sum()))
        self._listing = (key, out)
        return out

    def _ahead_of_eye(self, ctx, terrain, drawn: list[int]) -> np.ndarray:
        """Per drawn patch: its whole box lies in front of the near plane (with a centimetre to
        spare), so its front faces cover every pixel its back faces mark and the two-draw bundle
        serves; otherwise (the eye in or by the box) the three-draw one with the rectangle,
        which falls back to the whole screen there."""
        height = float(self.value(ctx, "box_height"))
        kept = getattr(self, "_corners", None)
        if kept is None or kept[0] is not terrain or kept[1] != height:
            lo = np.array([p.aabb_min for p in terrain.patches], np.float64) - _BOX_MARGIN_M
            hi = np.array([p.aabb_max for p in terrain.patches], np.float64)
            hi[:, :2] += _BOX_MARGIN_M
            hi[:, 2] += np.minimum(height, self.reach)
            unit = np.array([[(c >> a) & 1 for a in range(3)] for c in range(8)], np.float64)
            corners = lo[:, None, :] + (hi - lo)[:, None, :] * unit[None]           # (patches, 8, 3)
            kept = self._corners = (terrain, height, np.concatenate([corners, np.ones(corners.shape[:2] + (1,))], -1))
        cam = ctx.inputs.camera
        w = kept[2][drawn] @ np.asarray(cam.view_proj(), np.float64)[3]           # clip w of each corner
        return (w > cam.near + 0.01).all(axis=1)

    def _patch_bundles(self, ctx, terrain) -> dict:
        """The patch-by-patch commands (6 a patch, ~580 a frame at medium) as one render bundle
        per patch, every patch's recorded at once when the objects they bind change (a new
        allocation, a reloaded shader): the camera's patches, still or moving, are then replayed
        by one call, and no frame after that records or creates anything (a pool recorded as
        patches first show up grew for as long as a moving camera found new ones)."""
        back, front, rect, face = self._patchwise()
        bind = ctx.program(self, "terrain_ao").bind_group(ctx)
        objs = (bind, self.box_vb, back, front, rect, face, terrain)
        if unchanged(self._bundle_key, objs):
            return self._bundles
        bundles = {}
        for k in range(len(terrain.patches)):
            if k in self.skip:
                continue
            pair = []
            for steps in (((back, 36), (front, 36), (rect, 6)), ((back, 36), (face, 36))):
                be = ctx.device.create_render_bundle_encoder(
                    label=f"{self.name}:patch", color_formats=["rgba8unorm", "r8unorm"],
                    depth_stencil_format=ctx.formats["depth"], depth_read_only=True, stencil_read_only=False)
                be.set_bind_group(0, bind)   # a bundle starts with no state of its own
                be.set_vertex_buffer(0, self.box_vb)
                for pipeline, vertices in steps:
                    be.set_pipeline(pipeline)
                    be.draw(vertices, 1, 0, k)
                pair.append(be.finish(label=f"{self.name}:patch"))
            bundles[k] = tuple(pair)   # (with the rectangle, front faces only)
        self._bundles, self._bundle_key = bundles, objs
        return bundles
