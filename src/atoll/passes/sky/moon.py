"""A procedural moon texture (numpy): the visible hemisphere's albedo with maria and craters.

rgb: albedo relative to the disc's mean, halved (so 1.0 in the shader is texel * 2); alpha: the
disc, anti-aliased. Features live on the sphere (3D positions), so nothing stretches at the limb.
- maria: low-frequency smooth noise (a sum of random plane waves on the sphere) thresholded
  softly into dark, slightly blue-grey basins over the brighter, warmer highlands;
- craters: a power-law population of bowls (dark floor, bright rim, soft ejecta), young ones
  with bright rays; fewer inside maria, as on the real moon (younger surfaces).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np


def _waves(p: np.ndarray, rng, count: int, freq: float) -> np.ndarray:
    """Smooth noise on the sphere: random plane waves, zero mean, unit-ish amplitude."""
    w = rng.normal(size=(count, 3))
    w /= np.linalg.norm(w, axis=1, keepdims=True)
    f = freq * rng.uniform(0.6, 1.4, count)
    phase = rng.uniform(0, 2 * np.pi, count)
    return np.cos((p @ w.T) * f + phase).sum(-1) / np.sqrt(count / 2)


@lru_cache(maxsize=2)
def moon_texture(size: int = 256, seed: int = 7) -> np.ndarray:
    rng = np.random.default_rng(seed)
    c = (np.arange(size) + 0.5) / size * 2 - 1
    x, y = np.meshgrid(c, -c)                     # texture row 0 is the top of the disc
    r2 = x * x + y * y
    z = np.sqrt(np.clip(1 - r2, 0, 1))
    p = np.stack([x, y, z], -1)                   # the visible hemisphere, z toward the viewer

    maria_field = _waves(p, rng, 24, 3.0) + 0.5 * _waves(p, rng, 24, 7.0)
    maria = 1 / (1 + np.exp(-(maria_field - 0.1) * 3))
    albedo = 1.2 - 0.7 * maria + 0.06 * _waves(p, rng, 64, 40.0)

    n = 260
    centres = rng.normal(size=(n, 3))
    centres[:, 2] = np.abs(centres[:, 2]) - 0.2   # mostly on the visible side
    centres /= np.linalg.norm(centres, axis=1, keepdims=True)
    radii = 0.015 * (1 - rng.uniform(0, 0.97, n)) ** -0.55   # many small, few large
    radii = np.minimum(radii, 0.22)
    young = rng.uniform(size=n) < 0.012
    keep = 1 - 0.6 * maria                        # maria are younger: fewer craters
    for k in range(n):                            # one slice per crater: only the pixels it touches
        cx, cy, cz = centres[k]
        ext = 3.2 * radii[k]
        j0, j1 = np.clip(np.floor(((-cy - ext) + 1) / 2 * size), 0, size).astype(int), np.clip(np.ceil(((-cy + ext) + 1) / 2 * size), 0, size).astype(int)
        i0, i1 = np.clip(np.floor(((cx - ext) + 1) / 2 * size), 0, size).astype(int), np.clip(np.ceil(((cx + ext) + 1) / 2 * size), 0, size).astype(int)
        if cz < -0.1 or j1 <= j0 or i1 <= i0:
            continue
        sub = p[j0:j1, i0:i1]
        ang = np.arccos(np.clip(sub @ centres[k], -1, 1))
        q = ang / radii[k]                        # distance in crater radii
        shape = -0.22 * np.clip(1 - q, 0, 1) ** 0.5 + 0.28 * np.exp(-((q - 1.0) / 0.18) ** 2) \
            + 0.08 * np.exp(-np.maximum(q - 1, 0) * 1.5) * (q > 1)
        albedo[j0:j1, i0:i1] += shape * keep[j0:j1, i0:i1]
    if young.any():
        # Rays: bright streaks radiating from young craters, by azimuth noise around the centre.
        for k in np.flatnonzero(young):
            cdir = centres[k]
            t1 = np.cross(cdir, [0.0, 0.0, 1.0] if abs(cdir[2]) < 0.9 else [1.0, 0.0, 0.0])
            t1 /= np.linalg.norm(t1)
            t2 = np.cross(cdir, t1)
            az = np.arctan2(p @ t2, p @ t1)
            streak = np.clip(np.cos(az[..., None] * rng.integers(5, 11, 3) + rng.uniform(0, 6, 3)).max(-1), 0, 1) ** 40
            ang = np.arccos(np.clip(p @ cdir, -1, 1))
            albedo += 0.18 * streak * np.exp(-ang / (radii[k] * 6))

    albedo = np.clip(albedo, 0.2, 2.0)
    disc = np.clip((1 - np.sqrt(r2)) * size / 2 + 0.5, 0, 1)
    albedo /= (albedo * disc).sum() / disc.sum()
    tint = np.array([1.03, 1.0, 0.95]) + np.array([-0.05, 0.0, 0.06]) * maria[..., None]
    rgb = np.clip(albedo[..., None] * tint / 2, 0, 1)
    out = np.concatenate([rgb, disc[..., None]], -1)
    return np.round(out * 255).astype(np.uint8)
