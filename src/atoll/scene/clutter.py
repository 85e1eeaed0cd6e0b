"""The report's scale: `--clutter N` scatters N DISTINCT objects over the island, each with its own
mesh (the report's frame holds about 2 million triangles and some 2000 draw calls). Every object is
a boulder whose shape comes from its own random lumps, about 1000 triangles each, so 2000 of them
hold 2 million triangles and none can be drawn as an instance of another.

Generation is vectorised over all objects at once (objects.lumpy_rocks, which also makes the
island's own rocks): every boulder is a displaced UV sphere on the same (rings x segments) grid, so
all of them share ONE index template and differ by their vertices (a draw's base_vertex picks the
object).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .grounding import ROCK_EMBED, ground
from .objects import MAT, lumpy_rocks

RINGS, SEGMENTS = 20, 26          # 1040 triangles, 567 vertices per object
MAX_CLUTTER = 20000
# Mostly stone; one in eight is painted metal (Cook-Torrance), for the metal path at scale.
MATERIAL_CHOICES = (MAT["rock"],) * 7 + (MAT["container_paint"],)


@dataclass
class Clutter:
    vertices: np.ndarray      # (N * V,) OBJECT_VERTEX: object k's vertices are [k V, (k + 1) V)
    indices: np.ndarray       # (3 T,) uint32: the one index template every object shares
    vertex_count: int         # V
    matrices: np.ndarray      # (N, 4, 4) float32 model matrices
    tints: np.ndarray         # (N, 4) float32
    radii: np.ndarray         # (N,) float32: local bounding radius (before the model's scale)

    @property
    def count(self) -> int:
        return len(self.matrices)

    @property
    def triangles(self) -> int:
        return self.count * len(self.indices) // 3


def boulders(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """n distinct lumpy boulders in their unit frames, each squashed its own way: (vertices (n*V,),
    index template, radii (n,), lowest z (n,))."""
    material = np.asarray(MATERIAL_CHOICES, np.float32)[
        np.random.default_rng(seed + 2).integers(0, len(MATERIAL_CHOICES), n)]
    return lumpy_rocks(n, seed, material, RINGS, SEGMENTS)


def scatter(terrain, n: int, seed: int = 7) -> Clutter:
    """n boulders on dry ground (above 1 m) anywhere on the island, 0.8-4 m across, bedded
    into the ground like the island's rocks (scene/grounding.py: ROCK_EMBED of its height below
    its lowest footprint corner), each turned and tinted its own way."""
    if not 0 <= n <= MAX_CLUTTER:
        raise ValueError(f"clutter {n}: must be within 0..{MAX_CLUTTER}")
    verts, idx, radii, bottoms = boulders(n, seed)
    rng = np.random.default_rng(seed + 1)
    half = terrain.size_m * 0.45
    xy = np.zeros((0, 2))
    while len(xy) < n:                       # rejection sampling: a few rounds at most
        cand = rng.uniform(-half, half, (4 * max(n, 16), 2))
        h = np.nan_to_num(terrain.height_at(cand[:, 0], cand[:, 1]), nan=-1.0)
        xy = np.concatenate([xy, cand[h > 1.0]])
    xy = xy[:n]
    scale = rng.uniform(0.4, 2.0, n)
    yaw = rng.uniform(0, 2 * np.pi, n)
    c, s = np.cos(yaw), np.sin(yaw)
    m = np.zeros((n, 4, 4))
    m[:, 0, 0], m[:, 0, 1], m[:, 1, 0], m[:, 1, 1] = c * scale, -s * scale, s * scale, c * scale
    m[:, 2, 2], m[:, 3, 3] = scale, 1.0
    m[:, :2, 3] = xy
    m = ground(terrain, m, verts["position"].reshape(n, -1, 3), 0.0, ROCK_EMBED)
    tint = np.column_stack([rng.uniform(0.75, 1.1, (n, 3)), np.ones(n)])
    return Clutter(verts, idx, (RINGS + 1) * (SEGMENTS + 1), m.astype(np.float32), tint.astype(np.float32), radii)

