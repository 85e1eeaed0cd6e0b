"""The procedural island: heightmap, normals, materials, patches with AABBs, LOD index ranges.

Heights are a (N, N) grid indexed [j, i] (j along +Y / north, i along +X / east), spacing metres
apart, centred on the world origin. Sea level is 0. Patches are square runs of cells (64, 128 or
256 m: deep, featureless sea floor is merged into larger patches); each has its AABB, which the
Terrain AO pass needs, and index ranges for every LOD step. Skirts hang below patch edges so that
neighbours at different LOD steps never show a crack.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .noise import fbm, smoothstep, value_noise
from .terrain_info import bake as bake_terrain_info
from .vegetation_density import clumping, placement_density

BASE_PATCH = 64          # cells per side of the smallest patch
LOD_STEPS = (1, 2, 4, 8, 16)
SKIRT_DEPTH = 12.0       # metres; more than the height error of any LOD step next to its neighbour
SEA_FLOOR = -30.0


@dataclass
class Patch:
    i0: int      # first cell along X
    j0: int      # first cell along Y
    cells: int   # cells per side
    aabb_min: tuple[float, float, float]
    aabb_max: tuple[float, float, float]
    lod_ranges: list[tuple[int, int]] = field(default_factory=list)  # (first_index, count) per LOD step


@dataclass
class Terrain:
    seed: int
    heights: np.ndarray      # (N, N) float32, metres
    spacing: float           # metres between vertices
    origin: tuple[float, float]  # world (x, y) of vertex [0, 0]
    normals: np.ndarray      # (N, N, 3) float32
    materials: np.ndarray    # (N, N, 4) uint8: sand, grass, rock weights (sum 255), forest cover
    patches: list[Patch]
    vertices: np.ndarray     # structured vertex array (grid, then skirts)
    indices: np.ndarray      # uint32, every patch at every LOD
    landmarks: dict = field(default_factory=dict)
    generation_s: float = 0.0
    info: object = None      # scene.terrain_info.TerrainInfo: TerrainInfo0/1 per patch (Terrain AO)

    @property
    def size_m(self) -> float:
        return (self.heights.shape[0] - 1) * self.spacing

    def height_at(self, x, y) -> np.ndarray:
        """Bilinear height at world positions (NaN outside the grid)."""
        x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        n = self.heights.shape[0]
        u = (x - self.origin[0]) / self.spacing
        v = (y - self.origin[1]) / self.spacing
        inside = (u >= 0) & (v >= 0) & (u <= n - 1) & (v <= n - 1)
        i = np.clip(np.floor(u).astype(np.int64), 0, n - 2)
        j = np.clip(np.floor(v).astype(np.int64), 0, n - 2)
        tu, tv = np.clip(u - i, 0, 1), np.clip(v - j, 0, 1)
        h = self.heights
        z = (h[j, i] * (1 - tu) + h[j, i + 1] * tu) * (1 - tv) + (h[j + 1, i] * (1 - tu) + h[j + 1, i + 1] * tu) * tv
        return np.where(inside, z, np.nan)

    def select_draws(self, eye, planes: np.ndarray, lod_distance: float = 96.0) -> list[tuple[int, int]]:
        """(first_index, count) for every patch in the frustum, at a LOD step by its distance.
        The last views' answers are kept (a still camera and sun ask the same each frame)."""
        planes = np.asarray(planes, np.float64)
        key = (tuple(map(float, eye)), planes.tobytes(), float(lod_distance))
        kept = self.__dict__.setdefault("_selected", {})
        hit = kept.get(key)
        if hit is not None and hit[0] is self.patches:
            return list(hit[1])
        out = self._select_draws(eye, planes, lod_distance)
        if len(kept) >= 32:   # views of a frame: camera, cascades, reflection, lamp faces
            kept.pop(next(iter(kept)))
        kept[key] = (self.patches, tuple(out))
        return out

    def _select_draws(self, eye, planes: np.ndarray, lod_distance: float) -> list[tuple[int, int]]:
        mins, maxs, lods = self._patch_arrays()
        # The two halves kept apart: a frame's views share one eye (the LOD levels), and a lamp's
        # faces keep their planes while the eye moves (the frustum test).
        keep = self._in_planes(planes, mins, maxs)
        level = self._levels(eye, lod_distance, mins, maxs)
        return list(map(tuple, lods[keep, level[keep]].tolist()))

    def _in_planes(self, planes: np.ndarray, mins, maxs) -> np.ndarray:
        """Indices of the patches whose AABB is inside all planes (the last views' kept)."""
        kept = self.__dict__.setdefault("_inside", {})
        key = planes.tobytes()
        hit = kept.get(key)
        if hit is not None and hit[0] is mins:
            return hit[1]
        # AABB vs planes: the corner farthest along each plane normal must be inside.
        pos = np.where(planes[None, :, :3] >= 0, maxs[:, None, :], mins[:, None, :])
        visible = np.all(np.einsum("pkc,kc->pk", pos, planes[:, :3]) + planes[None, :, 3] >= 0, axis=1)
        keep = np.flatnonzero(visible)
        if len(kept) >= 32:
            kept.pop(next(iter(kept)))
        kept[key] = (mins, keep)
        return keep

    def _levels(self, eye, lod_distance: float, mins, maxs) -> np.ndarray:
        """Every patch's LOD step seen from the eye (kept for the last eyes: a frame's views ask
        from the camera's eye and the mirrored one, in turns)."""
        key = (tuple(map(float, eye)), float(lod_distance))
        kept = self.__dict__.setdefault("_level_of", {})
        hit = kept.get(key)
        if hit is not None and hit[0] is mins:
            return hit[1]
        eye = np.asarray(eye, dtype=np.float64)
        dist = np.linalg.norm(np.maximum(np.maximum(mins - eye, 0), eye - maxs), axis=1)
        level = np.clip(np.floor(np.log2(np.maximum(dist, 1e-6) / lod_distance) + 1), 0, len(LOD_STEPS) - 1)
        level = level.astype(np.int64)
        if len(kept) >= 4:
            kept.pop(next(iter(kept)))
        kept[key] = (mins, level)
        return level

    def _patch_arrays(self):
        """The patches' AABBs and LOD ranges as arrays, built once (several views select per
        frame; a Python loop over the patches each time cost ~1 ms a view)."""
        kept = self.__dict__.get("_arrays")
        if kept is None or kept[0] is not self.patches or len(kept[1]) != len(self.patches):
            steps = max(len(p.lod_ranges) for p in self.patches)
            lods = np.array([[p.lod_ranges[min(k, len(p.lod_ranges) - 1)] for k in range(steps)]
                             for p in self.patches], np.int64).reshape(len(self.patches), steps, 2)
            kept = self.__dict__["_arrays"] = (self.patches, np.array([p.aabb_min for p in self.patches]),
                                               np.array([p.aabb_max for p in self.patches]), lods)
        return kept[1:]

    def to_dict(self) -> dict:
        sizes = sorted({p.cells for p in self.patches})
        return {
            "seed": self.seed,
            "grid": list(self.heights.shape),
            "spacing_m": self.spacing,
            "size_m": self.size_m,
            "origin": list(self.origin),
            "height_range_m": [float(self.heights.min()), float(self.heights.max())],
            "patches": len(self.patches),
            "patch_sizes_m": [s * self.spacing for s in sizes],
            "vertices": int(len(self.vertices)),
            "generation_s": round(self.generation_s, 3),
        }


VERTEX_DTYPE = np.dtype([("position", np.float32, 3), ("normal", np.float32, 3), ("material", np.uint8, 4)])


def island_heights(seed: int, n: int, spacing: float) -> tuple[np.ndarray, dict]:
    """fBm hills on an island falloff, with beaches at sea level and a cliff on one side.

    Returns the heights and landmarks (summit and cliff directions) for the camera presets."""
    rng = np.random.default_rng(seed)
    size = (n - 1) * spacing
    c = (np.arange(n) * spacing - size / 2)
    x, y = c[None, :], c[:, None]
    radius = 0.37 * size
    r = np.sqrt(x * x + y * y) / radius
    ang = np.arctan2(y, x)

    warp = value_noise(rng, n, 5) - 0.5                       # irregular coastline
    rw = r * (1.0 + 0.45 * warp + 0.15 * (value_noise(rng, n, 11) - 0.5))
    hills = fbm(rng, n, 4, 7)
    ridges = fbm(rng, n, 3, 6, ridged=True)
    detail = fbm(rng, n, 32, 4) - 0.5

    # A volcanic summit off-centre, ridges running down from it, and rolling hills.
    peak_a = rng.uniform(0, 2 * math.pi)
    px, py = 0.22 * radius * math.cos(peak_a), 0.22 * radius * math.sin(peak_a)
    summit = np.exp(-(((x - px) ** 2 + (y - py) ** 2) / (0.55 * radius) ** 2))
    land = 1.0 - smoothstep(0.55, 1.08, rw)
    h_land = (3.0 + 120.0 * summit ** 1.6 * (0.45 + hills) + 48.0 * ridges * land * (0.35 + summit)
              + 10.0 * (hills - 0.5) * land + 2.5 * detail)
    h = SEA_FLOOR + (h_land - SEA_FLOOR) * land

    # Beaches: flatten the band just above the sea into a gentle shelf of sand.
    band = 3.0
    shore = np.clip(h / band, 0.0, 1.0)
    h = np.where(h > 0, np.where(h < band, band * shore ** 1.8, h), h * 0.55)

    # The cliff: in one sector of the coast the land stops at a wall straight into the sea.
    cliff_a = peak_a + math.pi * rng.uniform(0.6, 1.4)
    da = np.abs(np.angle(np.exp(1j * (ang - cliff_a))))
    sector = smoothstep(0.75, 0.35, da)
    inside = smoothstep(0.86, 0.80, rw)
    plateau = 26.0 + 8.0 * hills
    h = np.where(sector > 0, np.maximum(h, plateau * sector * inside + h * (1 - sector)), h)
    h = np.where(sector * (1 - inside) > 0.02, h * (1 - sector * (1 - inside)) + (-8.0) * sector * (1 - inside), h)
    # Keep the grid's border under water so the island floats in open sea.
    edge = smoothstep(0.96, 1.0, np.maximum(np.abs(x), np.abs(y)) / (size / 2))
    h = h * (1 - edge) + SEA_FLOOR * edge
    # The shelf drops off toward the grid's border, so the square edge of the sea floor sinks
    # out of sight under the water instead of showing as a turquoise square from above.
    # Only ground already under water sinks, the deeper the more: beaches and shallows keep.
    drop = smoothstep(0.80, 1.0, np.sqrt(x * x + y * y) / (size / 2))
    h = h - 60.0 * drop * np.clip(-h / 10.0, 0.0, 1.0)
    marks = {"summit_xy": (px, py), "cliff_angle": float(cliff_a), "radius_m": radius}
    return h.astype(np.float32), marks


def _normals(h: np.ndarray, spacing: float) -> np.ndarray:
    gy, gx = np.gradient(h.astype(np.float64), spacing)
    n = np.stack([-gx, -gy, np.ones_like(gx)], axis=-1)
    return (n / np.linalg.norm(n, axis=-1, keepdims=True)).astype(np.float32)


def _materials(seed: int, h: np.ndarray, normals: np.ndarray) -> np.ndarray:
    rng = np.random.default_rng(seed + 7919)
    jitter = (fbm(rng, h.shape[0], 48, 3) - 0.5)
    slope = 1.0 - normals[..., 2]
    rock = smoothstep(0.20 + 0.08 * jitter, 0.33 + 0.08 * jitter, slope)
    sand = (1.0 - smoothstep(1.8, 3.8, h + 2.5 * jitter)) * (1.0 - rock)
    grass = np.clip(1.0 - rock - sand, 0.0, 1.0)
    w = np.stack([sand, grass, rock], axis=-1)
    w = w / np.maximum(w.sum(-1, keepdims=True), 1e-6)
    out = np.zeros(h.shape + (4,), np.uint8)
    out[..., :3] = np.round(w * 255).astype(np.uint8)
    # Forest cover (palms and bushes, the densities Terrain AO's canopy comes from): where it is
    # high the main pass lays forest floor over the grass.
    dens = placement_density(h, slope, clumping(seed, h.shape[0]))
    out[..., 3] = np.round(np.clip(np.maximum(dens[..., 0], dens[..., 1]), 0, 1) * 255).astype(np.uint8)
    return out


def _patches(h: np.ndarray) -> list[tuple[int, int, int]]:
    """(i0, j0, cells) squares: 64-cell patches, merged 2x2 (twice) where the sea floor is deep."""
    cells = h.shape[0] - 1
    nb = cells // BASE_PATCH
    zmax = h[:-1, :-1].reshape(nb, BASE_PATCH, nb, BASE_PATCH).max(axis=(1, 3))
    deep = zmax < -6.0
    taken = np.zeros((nb, nb), bool)
    out = []
    for k in (4, 2):  # 256 m then 128 m blocks of deep water
        for bj in range(0, nb - k + 1, k):
            for bi in range(0, nb - k + 1, k):
                if deep[bj:bj + k, bi:bi + k].all() and not taken[bj:bj + k, bi:bi + k].any():
                    taken[bj:bj + k, bi:bi + k] = True
                    out.append((bi * BASE_PATCH, bj * BASE_PATCH, k * BASE_PATCH))
    for bj in range(nb):
        for bi in range(nb):
            if not taken[bj, bi]:
                out.append((bi * BASE_PATCH, bj * BASE_PATCH, BASE_PATCH))
    return out


def _grid_indices(n: int, i0: int, j0: int, cells: int, step: int) -> np.ndarray:
    ii, jj = np.meshgrid(np.arange(i0, i0 + cells, step), np.arange(j0, j0 + cells, step))
    v00 = (jj * n + ii).ravel()
    v10, v01 = v00 + step, v00 + step * n
    v11 = v01 + step
    # Counter-clockwise seen from above (+Z): front faces point up.
    return np.stack([v00, v10, v11, v00, v11, v01], axis=1).ravel()


def _skirt_indices(n: int, skirt_id: np.ndarray, i0: int, j0: int, cells: int, step: int) -> np.ndarray:
    r = np.arange(0, cells + 1, step)
    edges = [
        (np.full_like(r, j0), i0 + r),            # south
        (np.full_like(r, j0 + cells), i0 + r),    # north
        (j0 + r, np.full_like(r, i0)),            # west
        (j0 + r, np.full_like(r, i0 + cells)),    # east
    ]
    tris = []
    for jj, ii in edges:
        top = jj * n + ii
        bot = skirt_id[jj, ii]
        a, b, a2, b2 = top[:-1], top[1:], bot[:-1], bot[1:]
        # Both windings: a skirt is seen from either side, and it is tiny next to the patch.
        tris.append(np.stack([a, a2, b2, a, b2, b, a, b2, a2, a, b, b2], axis=1).ravel())
    return np.concatenate(tris)


def generate_island(seed: int = 1, size_m: float = 1024.0, spacing: float = 1.0) -> Terrain:
    t0 = time.perf_counter()
    cells = int(round(size_m / spacing))
    if cells % (BASE_PATCH * 4):
        raise ValueError(f"terrain size {size_m} m / {spacing} m must be a multiple of {BASE_PATCH * 4} cells")
    h, marks = island_heights(seed, cells + 1, spacing)
    return build_terrain(h, spacing, seed, marks, t0)


def build_terrain(h: np.ndarray, spacing: float, seed: int, marks: dict | None = None,
                  t0: float | None = None) -> Terrain:
    """The renderer's terrain (normals, materials, patches, LOD indices, skirts, Terrain AO info)
    from an (N, N) height grid, N - 1 a multiple of 4 patches: the procedural island and
    heightmaps (scene/heightmap.py) both come through here."""
    t0 = time.perf_counter() if t0 is None else t0
    n = h.shape[0]
    cells = n - 1
    if h.shape != (n, n) or cells % (BASE_PATCH * 4):
        raise ValueError(f"terrain grid {h.shape}: must be square with N - 1 a multiple of {BASE_PATCH * 4}")
    h = np.ascontiguousarray(h, np.float32)
    size_m = cells * spacing
    marks = dict(marks or {})
    normals = _normals(h, spacing)
    materials = _materials(seed, h, normals)
    origin = (-size_m / 2, -size_m / 2)

    # Grid vertices, then one skirt vertex under every vertex on a patch boundary line.
    jj, ii = np.mgrid[0:n, 0:n]
    on_edge = (ii % BASE_PATCH == 0) | (jj % BASE_PATCH == 0)
    skirt_id = np.full((n, n), -1, np.int64)
    skirt_id[on_edge] = n * n + np.arange(int(on_edge.sum()))
    verts = np.zeros(n * n + int(on_edge.sum()), VERTEX_DTYPE)
    pos = np.stack([origin[0] + ii * spacing, origin[1] + jj * spacing, h], axis=-1).reshape(-1, 3)
    verts["position"][: n * n] = pos
    verts["normal"][: n * n] = normals.reshape(-1, 3)
    verts["material"][: n * n] = materials.reshape(-1, 4)
    edge_flat = on_edge.ravel()
    skirt = verts[: n * n][edge_flat].copy()
    skirt["position"][:, 2] -= SKIRT_DEPTH
    verts[n * n:] = skirt

    patches: list[Patch] = []
    chunks: list[np.ndarray] = []
    offset = 0
    for i0, j0, c in _patches(h):
        block = h[j0:j0 + c + 1, i0:i0 + c + 1]
        x0, y0 = origin[0] + i0 * spacing, origin[1] + j0 * spacing
        p = Patch(i0, j0, c, (x0, y0, float(block.min())), (x0 + c * spacing, y0 + c * spacing, float(block.max())))
        for step in LOD_STEPS:
            idx = np.concatenate([_grid_indices(n, i0, j0, c, step), _skirt_indices(n, skirt_id, i0, j0, c, step)])
            chunks.append(idx)
            p.lod_ranges.append((offset, len(idx)))
            offset += len(idx)
        patches.append(p)
    indices = np.concatenate(chunks).astype(np.uint32)
    terrain = Terrain(seed, h, spacing, origin, normals, materials, patches, verts, indices, landmarks=marks)
    terrain.info = bake_terrain_info(terrain)  # baked with the terrain: it needs the patches
    terrain.generation_s = time.perf_counter() - t0
    return terrain
