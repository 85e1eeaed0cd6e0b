"""The terrain as a drawable: its indexed vertex buffers (lavapipe reuses shaded vertices only for
indexed draws) and the draw loop every geometry pass shares so their depths match exactly; the
pipelines of the passes that draw it (their own shaders over its vertex layout) and the group 0
layout of light views (Frame + one LightView at a dynamic offset)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import wgpu

from ..scene.terrain import VERTEX_DTYPE
from .indirect import IndirectSlots, view_key

VERTEX_LAYOUT = {
    "array_stride": VERTEX_DTYPE.itemsize,
    "step_mode": "vertex",
    "attributes": [
        {"format": "float32x3", "offset": VERTEX_DTYPE.fields["position"][1], "shader_location": 0},
        {"format": "float32x3", "offset": VERTEX_DTYPE.fields["normal"][1], "shader_location": 1},
        {"format": "unorm8x4", "offset": VERTEX_DTYPE.fields["material"][1], "shader_location": 2},
    ],
}


@dataclass
class Mesh:
    vertices: object
    indices: object
    index_count: int


def upload_mesh(device, vertices: np.ndarray, indices: np.ndarray, label: str) -> Mesh:
    vb = device.create_buffer_with_data(label=f"{label}-vertices", data=vertices.tobytes(),
                                        usage=wgpu.BufferUsage.VERTEX)
    ib = device.create_buffer_with_data(label=f"{label}-indices", data=indices.astype(np.uint32).tobytes(),
                                        usage=wgpu.BufferUsage.INDEX)
    return Mesh(vb, ib, int(len(indices)))


def terrain_buffers(terrain) -> tuple[np.ndarray, np.ndarray]:
    """The terrain's vertices and indices as the GPU draws them: every draw range (a patch at one
    LOD step) over its own copy of its vertices, numbered in the order its triangles first use
    them, at the same index positions (the patches' lod_ranges hold). The triangles are the same
    and in the same order, except that the rows of a range wider than STRIP cells are drawn in
    strips STRIP cells wide (a height field's triangles do not overlap: the same pixels).

    Why: lavapipe shades an indexed draw's vertices in runs of 1024 indices and reuses a shaded
    vertex only while it keeps its slot in a 256-entry table keyed by index % 256. Numbered over
    the whole island a grid row is 1025 vertices long, so a vertex and its neighbour in the next
    row (index + 1025) share a slot and evict each other: a vertex was shaded ~3.8 times in a
    full-detail patch, 1.5 times now. Two rows of a strip (at most 130 vertices) never collide.
    Costs ~40 % more vertex memory (each LOD step and each patch border has its own copies)."""
    idx = np.empty(len(terrain.indices), np.uint32)
    src = []
    for first, local, base, scene_ids in _draw_ranges(terrain):
        np.add(local, np.uint32(base), out=idx[first:first + len(local)])
        src.append(scene_ids())
    v = np.ascontiguousarray(terrain.vertices)
    words = v.view(np.uint32).reshape(len(v), -1)   # rows of words: a record gather is ~10x slower
    return words[np.concatenate(src)].view(v.dtype).ravel(), idx


def _draw_ranges(terrain):
    """terrain_buffers' ranges in index order: (first index, local indices, the range's first
    vertex in the uploaded buffer, a function giving its local vertices' ids in terrain.vertices)."""
    from ..scene.terrain import BASE_PATCH, LOD_STEPS, _grid_indices, _skirt_indices

    n = terrain.heights.shape[0]
    # the skirt vertex under each patch-border grid vertex, as build_terrain numbers them
    jj, ii = np.mgrid[0:n, 0:n]
    on_edge = (ii % BASE_PATCH == 0) | (jj % BASE_PATCH == 0)
    skirt_id = np.full((n, n), -1, np.int64)
    skirt_id[on_edge] = n * n + np.arange(int(on_edge.sum()))
    templates = {}   # (cells, step) -> local indices, each local vertex's grid offsets and skirt flag
    base, pos = 0, 0
    for p in terrain.patches:
        for (first, count), step in zip(p.lod_ranges, LOD_STEPS):
            key = (p.cells, step)
            if key not in templates:
                templates[key] = _range_template(p.cells // step, step, _grid_indices, _skirt_indices)
            local, ga, gb, is_skirt = templates[key]
            if first != pos or count != len(local):
                raise ValueError("terrain index ranges do not match the patches' grids")

            def scene_ids(jj=p.j0 + gb, ii=p.i0 + ga, is_skirt=is_skirt):
                return np.where(is_skirt, skirt_id[jj, ii], jj * n + ii)

            yield first, local, base, scene_ids
            base += len(ga)
            pos += count


def range_triangles(terrain, wanted):
    """For the draw ranges whose (first, count) are in `wanted`, in index order: (first, the
    range's triangles as uploaded (m, 3), the same as ids in terrain.vertices), without building
    the whole terrain's buffers."""
    for first, local, base, scene_ids in _draw_ranges(terrain):
        if (first, len(local)) in wanted:
            tri = local.reshape(-1, 3)
            yield first, (tri + np.uint32(base)), scene_ids()[tri]


STRIP = 64   # cells: rows of wider ranges are drawn in strips this wide (terrain_buffers)


def _range_template(cells: int, step: int, grid_indices, skirt_indices):
    """One patch size's draw range at one LOD step with local numbering (scene/terrain.py's own
    triangle order, strips for wide ones): its indices, each local vertex's grid offsets from
    the patch corner (in grid cells) and whether it is a skirt vertex."""
    side = cells + 1
    b, a = np.mgrid[0:side, 0:side]
    border = (a == 0) | (b == 0) | (a == cells) | (b == cells)
    skirt_of = np.full((side, side), -1, np.int64)
    skirt_of[border] = side * side + np.arange(int(border.sum()))
    grid = grid_indices(side, 0, 0, cells, 1).reshape(-1, 6)   # one row of 6 per quad, row by row
    if cells > STRIP:
        q = np.arange(len(grid))
        grid = grid[np.lexsort((q % cells, q // cells, (q % cells) // STRIP))]   # by strip, row, column
    raw = np.concatenate([grid.ravel(), skirt_indices(side, skirt_of, 0, 0, cells, 1)])
    used, first_use, local = np.unique(raw, return_index=True, return_inverse=True)
    order = np.argsort(first_use, kind="stable")
    rank = np.empty(len(used), np.int64)
    rank[order] = np.arange(len(used))
    ids = used[order]   # the local vertices in first-use order, as raw ids
    is_skirt = ids >= side * side
    cell = np.where(is_skirt, np.flatnonzero(border.ravel())[np.maximum(ids - side * side, 0) % int(border.sum())], ids)
    return rank[local.ravel()].astype(np.uint32), (cell % side) * step, (cell // side) * step, is_skirt


def sea_mesh(extent: float, level: float = 0.0, n: int = 97) -> tuple[np.ndarray, np.ndarray]:
    """A flat grid at sea level (the ocean issue replaces it with its own surface).

    Cells grow quadratically away from the island (about 9 m at the centre, km at the rim): one
    20 km triangle would cost the rasteriser depth precision near the camera."""
    t = np.linspace(-1.0, 1.0, n)
    c = np.sign(t) * t * t * extent
    x, y = np.meshgrid(c, c)
    v = np.zeros(n * n, VERTEX_DTYPE)
    v["position"] = np.stack([x.ravel(), y.ravel(), np.full(n * n, level)], axis=1)
    v["normal"] = (0, 0, 1)
    v["material"] = (0, 0, 0, 255)
    jj, ii = np.mgrid[0:n - 1, 0:n - 1]
    a = (jj * n + ii).ravel()
    b, d = a + 1, a + n
    idx = np.stack([a, b, d + 1, a, d + 1, d], axis=1).ravel().astype(np.uint32)
    return v, idx


class SkirtTable:
    """Which of a drawn range's four skirts a view needs. A range is its grid's triangles, then
    its skirts' (south, north, west, east: scene/terrain.py _skirt_indices), vertical strips
    that hide the cracks where a neighbour is drawn at another LOD step. Where every neighbour
    along a side is drawn at the range's own step, the shared border vertices coincide and there
    is no crack: that skirt is left out (the same pixels). A side without neighbours (the
    island's rim) or with one the view does not draw keeps its skirt. Per range: 1-5 draws."""

    def __init__(self, terrain):
        from ..scene.terrain import LOD_STEPS

        patches = terrain.patches
        firsts, ranges = [], []
        for k, p in enumerate(patches):
            for li, (first, count) in enumerate(p.lod_ranges):
                n = p.cells // LOD_STEPS[li]
                firsts.append(first)
                ranges.append((k, li, n * n * 6, n * 12))   # grid and per-side index counts
        order = np.argsort(firsts)
        self.firsts = np.asarray(firsts, np.int64)[order]
        self.ranges = np.asarray(ranges, np.int64)[order]
        # per patch and side, its neighbours (patches share whole cells' edges), padded with the
        # first of them; a side without any holds len(patches), whose level never matches
        i0 = np.array([p.i0 for p in patches])
        j0 = np.array([p.j0 for p in patches])
        c = np.array([p.cells for p in patches])
        width = max(1, int(c.max() // c.min()))
        self.neighbours = np.full((len(patches), 4, width), len(patches), np.int64)
        for k in range(len(patches)):
            along_x = (i0 < i0[k] + c[k]) & (i0 + c > i0[k])
            along_y = (j0 < j0[k] + c[k]) & (j0 + c > j0[k])
            sides = ((j0 + c == j0[k]) & along_x, (j0 == j0[k] + c[k]) & along_x,
                     (i0 + c == i0[k]) & along_y, (i0 == i0[k] + c[k]) & along_y)
            for side, hit in enumerate(sides):
                q = np.flatnonzero(hit)
                if len(q):
                    self.neighbours[k, side] = q[0]
                    self.neighbours[k, side, :len(q)] = q
        # per range its five slots in index order (grid, S, N, W, E): offsets and index counts
        grid, side = self.ranges[:, 2:3], self.ranges[:, 3:4]
        self.slot_offset = np.concatenate([np.zeros_like(grid), grid + side * np.arange(4)], axis=1)
        self.slot_count = np.concatenate([grid, np.repeat(side, 4, axis=1)], axis=1)
        self.level = np.full(len(patches) + 1, -1, np.int64)   # scratch: the view's steps

    def records(self, fc: np.ndarray) -> np.ndarray:
        """(first, count) rows of a view's ranges -> the same as fewer-triangle (first, count)
        rows: each range's grid with the skirts the view needs, adjacent ones merged (at most 3
        rows a range: the grid with its run of sides, then up to two more runs)."""
        row = np.searchsorted(self.firsts, fc[:, 0])
        if row.max(initial=0) >= len(self.firsts) or not np.array_equal(self.firsts[row], fc[:, 0]):
            return fc   # not whole ranges of this terrain: drawn as given
        k, li = self.ranges[row, 0], self.ranges[row, 1]
        level = self.level
        level.fill(-1)
        level[k] = li
        kept = np.ones((len(fc), 5), bool)
        kept[:, 1:] = (level[self.neighbours[k]] != li[:, None, None]).any(-1)   # a neighbour at another step
        opens = kept.copy()   # a run of kept slots is one draw
        opens[:, 1:] &= ~kept[:, :-1]
        run = np.cumsum(opens.ravel()) - 1
        total = np.bincount(run[kept.ravel()], weights=self.slot_count[row][kept]).astype(np.int64)
        return np.stack([(fc[:, :1] + self.slot_offset[row])[opens], total], axis=1)


@dataclass
class TerrainDrawable:
    terrain: Mesh
    sea: Mesh | None = None  # an extra opaque mesh (tests); the ocean is not opaque geometry
    patches: int = 0         # the terrain's patch count (a view draws at most one range of each):
                             # its draws go through an indirect buffer; 0 draws them one by one
    skirts: SkirtTable | None = None   # with it, the skirts a view needs only (indirect path)
    _indirect: IndirectSlots | None = None

    def draw(self, ctx, rp, view, phase: str) -> None:
        """Draw the view's terrain patches (the pass has set its pipeline), then, in the camera's
        phases, the `sea` mesh if there is one. The renderer leaves it None: the water is drawn
        as water by passes/ocean after the opaque pass, so the sea floor shows through (tests
        still put extra opaque meshes in that slot). Light views pass their own patch selection
        (Terrain.select_draws with the light's frustum planes); the sea receives shadows but
        casts none."""
        draws = view.patches
        rp.set_vertex_buffer(0, self.terrain.vertices)
        rp.set_index_buffer(self.terrain.indices, wgpu.IndexFormat.uint32)
        tris = 0
        if self.patches and 0 < len(draws) <= self.patches:
            records, tris = self._records(draws)
            if self._indirect is None:
                # a range is 1-3 draws with its needed skirts (SkirtTable.records)
                self._indirect = IndirectSlots(ctx.device, "terrain-indirect", self.patches * (3 if self.skirts else 1))
            self._indirect.draw(ctx, rp, view_key(ctx, phase, view), records)
        else:
            for first, count in draws:
                rp.draw_indexed(count, 1, first, 0, 0)
                tris += count // 3
        sea = phase in ("prepass", "main") and self.sea is not None
        if sea:
            rp.set_vertex_buffer(0, self.sea.vertices)
            rp.set_index_buffer(self.sea.indices, wgpu.IndexFormat.uint32)
            rp.draw_indexed(self.sea.index_count, 1, 0, 0, 0)
            tris += self.sea.index_count // 3
        ctx.count(draws=len(draws) + int(sea), triangles=tris)

    def skirted(self, draws) -> np.ndarray:
        """A patch list's (first, count) rows with the skirts it needs, from the kept records (the
        caustics draw the camera's list the prepass has already made them for)."""
        return self._records(draws)[0][:, [2, 0]].astype(np.int64)

    def _records(self, draws) -> tuple[np.ndarray, int]:
        """The indirect records of a patch list and its triangles; the last views' are kept (the
        numpy of one costs ~30 us, a frame has ~10 views, the same ones while nothing moves)."""
        key = tuple(draws)
        kept = self.__dict__.setdefault("_kept_records", {})
        hit = kept.get(key)
        if hit is None:
            fc = np.asarray(draws, np.int64).reshape(-1, 2)
            if self.skirts is not None:
                fc = self.skirts.records(fc)
            records = np.zeros((len(fc), 5), np.uint32)
            records[:, 0], records[:, 1], records[:, 2] = fc[:, 1], 1, fc[:, 0]
            if len(kept) >= 32:
                kept.pop(next(iter(kept)))
            hit = kept[key] = (records, int(fc[:, 1].astype(np.int64).sum()) // 3)
        return hit


def geometry_pipeline(ctx, prog, label: str, color_format: str, depth_write: bool, depth_compare: str):
    """A render pipeline over the scene's vertex layout from a pass's declared program (its
    module and generated layout; shared by prepass, main pass, ...)."""
    depth_fmt = ctx.formats["depth"]
    return ctx.pipeline((label, depth_fmt), lambda: ctx.device.create_render_pipeline(
        label=label, layout=prog.pipeline_layout,
        vertex={"module": prog.module, "entry_point": "vs_main", "buffers": [VERTEX_LAYOUT]},
        primitive={"topology": "triangle-list", "cull_mode": "back", "front_face": "ccw"},
        depth_stencil={"format": depth_fmt, "depth_write_enabled": depth_write, "depth_compare": depth_compare},
        fragment={"module": prog.module, "entry_point": "fs_main", "targets": [{"format": color_format}]},
    ))


LIGHT_SLOT = 256  # bytes per light view in a light pass's uniform buffer (dynamic-offset alignment)


def light_view_layout(ctx):
    """Group 0 of light-view pipelines: binding 0 the Frame uniforms (vertex animation may read
    them), binding 1 one light view (`LightView` in the pass's WGSL) at a dynamic offset."""
    vis = wgpu.ShaderStage.VERTEX | wgpu.ShaderStage.FRAGMENT
    return ctx.pipeline("light-view-layout", lambda: ctx.device.create_bind_group_layout(entries=[
        {"binding": 0, "visibility": vis, "buffer": {"type": "uniform"}},
        {"binding": 1, "visibility": vis, "buffer": {"type": "uniform", "has_dynamic_offset": True}}]))


def light_view_bind_group(ctx, views_buffer, view_size: int = 80):
    """Group 0 of a light view for the drawables' own pipelines (a pass whose shaders do not bind
    the view itself: the water reflection's objects)."""
    return ctx.device.create_bind_group(layout=light_view_layout(ctx), entries=[
        {"binding": 0, "resource": {"buffer": ctx.frame_buffer}},
        {"binding": 1, "resource": {"buffer": views_buffer, "offset": 0, "size": view_size}}])


def light_view_pipeline(ctx, prog, label: str, depth_format: str, cull_mode: str = "back",
                        depth_bias: int = 0, slope_bias: float = 0.0, color_format: str | None = None,
                        fragment: bool = False):
    """A pipeline that draws the terrain from a light (shadow maps) with a pass's declared
    program (its module and generated layout: Frame + `light` at a dynamic offset): the shared
    vertex stage (vs_main over VERTEX_LAYOUT, so later vertex animation moves shadows too),
    rasteriser depth and slope bias, and no fragment stage unless a colour target (e.g. VSM
    moments) or a fragment-written depth (`fragment=True`) is asked for."""
    key = (label, depth_format, cull_mode, depth_bias, slope_bias, color_format, fragment)
    desc = dict(
        label=label, layout=prog.pipeline_layout,
        vertex={"module": prog.module, "entry_point": "vs_main", "buffers": [VERTEX_LAYOUT]},
        primitive={"topology": "triangle-list", "cull_mode": cull_mode, "front_face": "ccw"},
        depth_stencil={"format": depth_format, "depth_write_enabled": True, "depth_compare": "less",
                       "depth_bias": int(depth_bias), "depth_bias_slope_scale": float(slope_bias),
                       "depth_bias_clamp": 0.0},
    )
    if color_format or fragment:
        targets = [{"format": color_format}] if color_format else []
        desc["fragment"] = {"module": prog.module, "entry_point": "fs_main", "targets": targets}
    return ctx.pipeline(key, lambda: ctx.device.create_render_pipeline(**desc))
