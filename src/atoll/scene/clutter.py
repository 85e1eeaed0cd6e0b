"""The report's scale: `--clutter N` scatters N DISTINCT objects over the island, each with its own
mesh (the report's frame holds about 2 million triangles and some 2000 draw calls). Every object is
a boulder whose shape comes from its own random lumps, about 1000 triangles each, so 2000 of them
hold 2 million triangles and none can be drawn as an instance of another.

Generation is vectorised over all objects at once (numpy, no per-object loop): every boulder is a
displaced UV sphere on the same (rings x segments) grid, so all of them share ONE index template
and differ by their vertices (a draw's base_vertex picks the object). Normals come from the grid's
analytic tangents (central differences, wrapping around the seam), not from a face scatter.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .objects import MAT, OBJECT_VERTEX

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


def grid_indices(rings: int = RINGS, segments: int = SEGMENTS) -> np.ndarray:
    jj, ii = np.mgrid[0:rings, 0:segments]
    a = (jj * (segments + 1) + ii).ravel()
    b, c = a + 1, a + segments + 1
    return np.stack([a, c, c + 1, a, c + 1, b], -1).ravel().astype(np.uint32)


def boulders(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """n distinct lumpy boulders in their unit frames: (vertices (n*V,), index template, radii (n,),
    lowest z (n,))."""
    rng = np.random.default_rng(seed)
    th = np.linspace(0, np.pi, RINGS + 1)
    ph = np.linspace(0, 2 * np.pi, SEGMENTS + 1)
    T, P = np.meshgrid(th, ph, indexing="ij")
    d = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], -1)      # (R+1, S+1, 3)
    lumps = rng.normal(size=(n, 8, 3))
    lumps /= np.linalg.norm(lumps, axis=-1, keepdims=True)
    amp = rng.uniform(-1, 1, (n, 8)) * np.array([0.28] * 4 + [0.1] * 4)
    sharp = np.array([2.0] * 4 + [6.0] * 4)                    # 4 broad lumps, 4 small ones
    # float32 and matmul: 2000 objects x 567 vertices x 8 lumps in about 0.1 s
    lump = np.tanh(np.matmul(lumps.astype(np.float32), d.reshape(-1, 3).T.astype(np.float32))
                   * sharp.astype(np.float32)[:, None])                       # (n, 8, V)
    r = 1.0 + np.matmul(amp.astype(np.float32)[:, None, :], lump)[:, 0].reshape(n, RINGS + 1, SEGMENTS + 1)
    aspect = np.column_stack([np.ones(n), rng.uniform(0.7, 1.0, n), rng.uniform(0.45, 0.8, n)]).astype(np.float32)
    p = d.astype(np.float32)[None] * r[..., None] * aspect[:, None, None, :]   # (n, R+1, S+1, 3)
    # Tangents of the grid: around (phi, wrapping over the duplicated seam column) and down (theta).
    ring = p[:, :, :-1]
    dphi = np.roll(ring, -1, axis=2) - np.roll(ring, 1, axis=2)
    dphi = np.concatenate([dphi, dphi[:, :, :1]], axis=2)
    dth = np.gradient(p, axis=1)
    nrm = np.cross(dth, dphi)
    # The poles collapse a ring to a point (dphi = 0): their normals point straight out.
    nrm[:, 0] = (0.0, 0.0, 1.0)
    nrm[:, -1] = (0.0, 0.0, -1.0)
    nrm /= np.maximum(np.linalg.norm(nrm, axis=-1, keepdims=True), 1e-12)
    nrm *= np.where(np.sum(nrm * p, -1, keepdims=True) < 0, -1.0, 1.0)     # outward
    tan = np.cross([0.0, 0.0, 1.0], nrm)
    tan = np.where(np.linalg.norm(tan, axis=-1, keepdims=True) < 1e-6, [1.0, 0.0, 0.0], tan)
    tan /= np.linalg.norm(tan, axis=-1, keepdims=True)
    uv = np.broadcast_to(np.stack([P * 1.2, T * 1.2], -1), p.shape[:3] + (2,))
    material = np.asarray(MATERIAL_CHOICES, np.float32)[rng.integers(0, len(MATERIAL_CHOICES), n)]
    count = n * (RINGS + 1) * (SEGMENTS + 1)
    v = np.zeros(count, OBJECT_VERTEX)
    v["position"] = p.reshape(-1, 3)
    v["normal"] = nrm.reshape(-1, 3)
    v["tangent"][:, :3] = tan.reshape(-1, 3)
    v["tangent"][:, 3] = 1.0
    v["uv"] = uv.reshape(-1, 2)
    v["material"] = np.repeat(material, (RINGS + 1) * (SEGMENTS + 1))
    radii = np.linalg.norm(p.reshape(n, -1, 3), axis=-1).max(axis=1)
    bottoms = p[..., 2].reshape(n, -1).min(axis=1)
    return v, grid_indices(), radii.astype(np.float32), bottoms.astype(np.float32)


def scatter(terrain, n: int, seed: int = 7) -> Clutter:
    """n boulders on dry ground (above 1 m) anywhere on the island, 0.8-4 m across, bedded
    into the ground, each turned and tinted its own way."""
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
    # The lowest point a quarter of the boulder's lower half into the ground (on a slope, more).
    z = np.nan_to_num(terrain.height_at(xy[:, 0], xy[:, 1]), nan=0.0) - 0.75 * bottoms * scale
    c, s = np.cos(yaw), np.sin(yaw)
    m = np.zeros((n, 4, 4))
    m[:, 0, 0], m[:, 0, 1], m[:, 1, 0], m[:, 1, 1] = c * scale, -s * scale, s * scale, c * scale
    m[:, 2, 2], m[:, 3, 3] = scale, 1.0
    m[:, :3, 3] = np.column_stack([xy, z])
    tint = np.column_stack([rng.uniform(0.75, 1.1, (n, 3)), np.ones(n)])
    return Clutter(verts, idx, (RINGS + 1) * (SEGMENTS + 1), m.astype(np.float32), tint.astype(np.float32), radii)

