"""Objects that sit on the ground: every placed object is lowered (or raised) until the lowest
corner of its footprint touches the terrain, then sunk by a small embed, so that no corner floats
over a slope.

- The footprint is the oriented bounding box, in the world's xy, of the object's BASE: its mesh's
  vertices (at the object's rotation and scale) within `embed` (at least 2 cm) of its lowest
  vertex, oriented along the object's own x axis. The base, not the whole mesh: a roof's overhang
  or a model's wide top does not push its walls or trunk into the ground.
- The terrain's own bilinear `height_at` is sampled at the footprint's 4 corners and its centre;
  the object's lowest vertex goes to the LOWEST of those heights minus the embed. Heights are the
  terrain's, under water too: an object whose footprint reaches into the sea rests on the sea
  floor under its lowest corner, never above the terrain. Outside the grid the ground is z = 0.
- The embed: `embed_m` metres plus `embed_fraction` of the object's height (man-made objects
  EMBED_M, rocks ROCK_EMBED of their height: a rock lies bedded in, not balanced on its lowest lump).

Vectorised over objects (chunks of at most CHUNK object-vertices); only the translation's z changes.
"""

from __future__ import annotations

import numpy as np

EMBED_M = 0.05          # metres: hut, barrels, container, crates, glTF models
ROCK_EMBED = 0.35       # rocks: this fraction of their height into the ground
MIN_SLICE = 0.02        # metres: the base is at least this thick
CHUNK = 1 << 21         # object-vertices per numpy batch


def embed_of(kind: str) -> tuple[float, float]:
    """(metres, fraction of height) a placed object of this kind sinks into the ground."""
    return (0.0, ROCK_EMBED) if kind in ("rock", "rock_b") else (EMBED_M, 0.0)


def footprints(linear: np.ndarray, points: np.ndarray, embed_m=EMBED_M, embed_fraction=0.0):
    """Footprints of N objects: linear (N, 3, 3) rotation x scale, points (V, 3) shared or
    (N, V, 3) each its own, model space. Returns (samples (N, 5, 2): xy offsets from the object's
    origin of the 4 corners and the centre, lowest z (N,) and embed (N,), both relative to it)."""
    linear = np.asarray(linear, np.float64)
    points = np.asarray(points, np.float64)
    p = np.matmul(points, linear.transpose(0, 2, 1))          # (N, V, 3); matmul: far faster than einsum
    z = p[..., 2]
    low = z.min(axis=1)
    height = z.max(axis=1) - low
    embed = np.asarray(embed_m, np.float64) + np.asarray(embed_fraction, np.float64) * height
    base = z <= (low + np.maximum(embed, MIN_SLICE))[:, None]
    # the object's x axis in the world's xy (its y axis if x points straight up, else world x)
    a = linear[:, :2, 0]
    a = np.where(np.linalg.norm(a, axis=1, keepdims=True) > 1e-6, a, linear[:, :2, 1])
    length = np.linalg.norm(a, axis=1, keepdims=True)
    a = np.where(length > 1e-6, a / np.where(length > 1e-6, length, 1.0), (1.0, 0.0))
    b = np.column_stack([-a[:, 1], a[:, 0]])
    u = np.matmul(p[..., :2], a[:, :, None])[..., 0]
    v = np.matmul(p[..., :2], b[:, :, None])[..., 0]
    u0, u1 = np.where(base, u, np.inf).min(1), np.where(base, u, -np.inf).max(1)
    v0, v1 = np.where(base, v, np.inf).min(1), np.where(base, v, -np.inf).max(1)
    cu = np.stack([u0, u1, u1, u0, (u0 + u1) / 2], 1)
    cv = np.stack([v0, v0, v1, v1, (v0 + v1) / 2], 1)
    samples = cu[..., None] * a[:, None, :] + cv[..., None] * b[:, None, :]
    return samples, low, np.broadcast_to(embed, low.shape)


def lowest_ground(terrain, xy: np.ndarray) -> np.ndarray:
    """The lowest terrain height over (..., S, 2) sample points: (...,); z = 0 where all are
    outside the grid."""
    h = terrain.height_at(xy[..., 0], xy[..., 1])
    g = np.where(np.isnan(h), np.inf, h).min(axis=-1)
    return np.where(np.isfinite(g), g, 0.0)


def ground(terrain, matrices: np.ndarray, points: np.ndarray, embed_m=EMBED_M, embed_fraction=0.0) -> np.ndarray:
    """The (N, 4, 4) model matrices with their translation's z set so that each object's lowest
    vertex lies `embed` below the lowest terrain height at its footprint's corners and centre.
    points: (V, 3) model-space vertices shared by all N, or (N, V, 3)."""
    m = np.array(matrices, np.float64, copy=True).reshape(-1, 4, 4)
    if not len(m):
        return m
    points = np.asarray(points, np.float64)
    per = max(1, CHUNK // max(points.shape[-2], 1))
    em = np.broadcast_to(np.asarray(embed_m, np.float64), (len(m),))
    ef = np.broadcast_to(np.asarray(embed_fraction, np.float64), (len(m),))
    for s in range(0, len(m), per):
        sl = slice(s, s + per)
        pts = points if points.ndim == 2 else points[sl]
        samples, low, embed = footprints(m[sl, :3, :3], pts, em[sl], ef[sl])
        g = lowest_ground(terrain, m[sl, None, :2, 3] + samples)
        m[sl, 2, 3] = g - embed - low
    return m
