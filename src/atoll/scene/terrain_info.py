"""TerrainInfo0 / TerrainInfo1: the per-patch textures Terrain AO reads, baked with the terrain.

Per patch, a 65x65 texel tile (vertex-aligned: texel k sits on the patch's k/64 line, so bilinear
filtering inside [0.5, 64.5] never reads a neighbour tile), packed into one atlas per texture.
Rows run along +Y (north), columns along +X: our heightmap is not stored transposed, so the
report's swapped patch UV (P.y, P.x) becomes (P.x, P.y) here.

TerrainInfo0 (rgba8unorm): static, coarse sky occlusion. The report reads the static AO from R,
the Crysis shader from A: both hold it here. R = A = sky access of terrain and canopy,
G = sky access of the bare terrain (horizon angles), B = tall-canopy cover.
TerrainInfo1 (rgba16float, so the height keeps ~5 cm in a 100 m patch range): A = terrain height
normalised to the patch's [z_min, z_max] (R holds it too, so a capture's picture of R shows it),
G = vegetation height / 32 m (the shader's unit), B = 0.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .vegetation_density import KINDS, canopy_height, clumping, placement_density

TILE = 65             # texels per patch side (64 intervals + 1)
ATLAS_TILES = 16      # tiles per atlas side: up to 256 patches
ATLAS = TILE * ATLAS_TILES
VEG_UNIT_M = 32.0     # TerrainInfo1.G * 32 m = vegetation height (the Crysis shader's scale)
HORIZON_RADII_M = (2.0, 4.0, 8.0, 16.0, 32.0, 64.0)
HORIZON_DIRECTIONS = 8
CANOPY_OCCLUSION = {"palm": 0.45, "bush": 0.15, "grass": 0.0}  # sky blocked by a closed cover


@dataclass
class TerrainInfo:
    info0: np.ndarray   # (ATLAS, ATLAS, 4) uint8
    info1: np.ndarray   # (ATLAS, ATLAS, 4) float16
    tiles: np.ndarray   # (patches, 2) int: tile origin in atlas texels (x, y), patch order
    bake_s: float = 0.0


def _shift(a: np.ndarray, dx: int, dy: int) -> np.ndarray:
    """a[j + dy, i + dx], edges clamped."""
    p = max(abs(dx), abs(dy))
    q = np.pad(a, p, mode="edge")
    n0, n1 = a.shape
    return q[p + dy:p + dy + n0, p + dx:p + dx + n1]


def sky_access(h: np.ndarray, spacing: float) -> np.ndarray:
    """Cosine-weighted sky visibility of an upward surface from the terrain's horizon angles:
    per direction 1 / (1 + tan^2) = cos^2 of the highest horizon, averaged over directions."""
    vis = np.zeros_like(h, dtype=np.float64)
    for k in range(HORIZON_DIRECTIONS):
        a = 2 * np.pi * k / HORIZON_DIRECTIONS
        best = np.zeros_like(vis)
        for r in HORIZON_RADII_M:
            dx, dy = int(round(r * np.cos(a) / spacing)), int(round(r * np.sin(a) / spacing))
            dist = np.hypot(dx, dy) * spacing
            if dist == 0:   # a radius under half a sample (coarse grids): no horizon there
                continue
            best = np.maximum(best, (_shift(h, dx, dy) - h) / dist)
        vis += 1.0 / (1.0 + best * best)
    return vis / HORIZON_DIRECTIONS


def _upsample2(a: np.ndarray, n: int) -> np.ndarray:
    """Bilinear x2 of a half-resolution grid back to (n, n) (n = 2 * len(a) - 1)."""
    out = np.empty((n, n), a.dtype)
    out[::2, ::2] = a
    out[1::2, ::2] = 0.5 * (a[:-1] + a[1:])
    out[:, 1::2] = 0.5 * (out[:, :-1:2] + out[:, 2::2])
    return out


def static_maps(terrain) -> dict[str, np.ndarray]:
    """Full-resolution (N, N) maps: sky access, canopy cover, static AO, vegetation height (m)."""
    h = terrain.heights.astype(np.float64)
    n = h.shape[0]
    slope = 1.0 - terrain.normals[..., 2].astype(np.float64)
    density = placement_density(h, slope, clumping(terrain.seed, n))
    veg = canopy_height(density)
    # Horizon search at 2 m: coarse occlusion is all Crysis stored, and it halves the bake.
    sky = _upsample2(sky_access(h[::2, ::2], 2 * terrain.spacing), n) if n % 2 else sky_access(h, terrain.spacing)
    cover = sum(CANOPY_OCCLUSION[k.name] * density[..., i] for i, k in enumerate(KINDS))
    static_ao = np.clip(sky * (1.0 - cover), 0.0, 1.0)
    return {"sky": sky, "cover": density[..., 0], "static_ao": static_ao, "veg_height": veg, "density": density}


def bake(terrain) -> TerrainInfo:
    """The two atlases for every patch of `terrain` (scene/terrain.py), in patch order."""
    t0 = time.perf_counter()
    if len(terrain.patches) > ATLAS_TILES ** 2:
        raise ValueError(f"{len(terrain.patches)} patches do not fit a {ATLAS_TILES}x{ATLAS_TILES} atlas")
    m = static_maps(terrain)
    h = terrain.heights
    info0 = np.zeros((ATLAS, ATLAS, 4), np.uint8)
    info1 = np.zeros((ATLAS, ATLAS, 4), np.float16)
    tiles = np.zeros((len(terrain.patches), 2), np.int64)
    ti = np.arange(TILE)
    for k, p in enumerate(terrain.patches):
        step = p.cells // (TILE - 1)
        jj = (p.j0 + ti * step)[:, None]
        ii = (p.i0 + ti * step)[None, :]
        tx, ty = (k % ATLAS_TILES) * TILE, (k // ATLAS_TILES) * TILE
        tiles[k] = (tx, ty)
        zmin, zmax = p.aabb_min[2], p.aabb_max[2]
        t0_ = np.stack([m["static_ao"][jj, ii], m["sky"][jj, ii], m["cover"][jj, ii], m["static_ao"][jj, ii]], -1)
        info0[ty:ty + TILE, tx:tx + TILE] = np.round(np.clip(t0_, 0, 1) * 255).astype(np.uint8)
        rel = (h[jj, ii] - zmin) / max(zmax - zmin, 1e-6)
        info1[ty:ty + TILE, tx:tx + TILE, 1] = np.clip(m["veg_height"][jj, ii] / VEG_UNIT_M, 0, 1)
        info1[ty:ty + TILE, tx:tx + TILE, 3] = info1[ty:ty + TILE, tx:tx + TILE, 0] = np.clip(rel, 0, 1)
    return TerrainInfo(info0, info1, tiles, time.perf_counter() - t0)


def shade_terrain_ao(pz, z_terrain, z_veg, static_ao, dist_m, canopy_scale: float, fade_m: float,
                     strength: float = 1.0) -> np.ndarray:
    """numpy version of the terrain_ao shader's combination (for tests and for reading it):
    darker the deeper under the canopy, opened up by static sky access, blended to the static AO
    within 2 m of the ground, faded out with distance."""
    pz, zt, zv, s0 = (np.asarray(x, dtype=np.float64) for x in (pz, z_terrain, z_veg, static_ao))
    a = np.clip(1.0 - canopy_scale * (zv - pz), 0.0, 1.0)
    s = s0 * np.clip(1.0 - 0.025 * (zt - pz), 0.0, 1.0)
    a = a + (1.0 - a) * s
    hb = np.clip(0.5 * (pz - zt), 0.0, 1.0)
    a = s + (a - s) * hb
    f = np.clip((np.asarray(dist_m, dtype=np.float64) / fade_m) ** 3, 0.0, 1.0)
    return 1.0 + (a - 1.0) * strength * (1.0 - f)


__all__ = ["TerrainInfo", "bake", "static_maps", "sky_access", "shade_terrain_ao",
           "TILE", "ATLAS", "ATLAS_TILES", "VEG_UNIT_M"]
