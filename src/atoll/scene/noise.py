"""Seeded lattice noise on regular grids, vectorised with numpy (no per-sample Python)."""

from __future__ import annotations

import numpy as np


def _fade(t: np.ndarray) -> np.ndarray:
    return t * t * t * (t * (t * 6 - 15) + 10)  # quintic: C2-continuous lattice interpolation


def value_noise(rng: np.random.Generator, n: int, cells: int) -> np.ndarray:
    """(n, n) smooth value noise in [0, 1] with `cells` lattice cells across the grid."""
    lattice = rng.random((cells + 1, cells + 1))
    u = np.linspace(0.0, cells, n, endpoint=True)
    i = np.minimum(u.astype(np.int64), cells - 1)
    t = _fade(u - i)
    tx, ty = t[None, :], t[:, None]
    # Along x on the lattice's rows first (cells + 1 of them, not n), then along y: the same
    # products and sums as the four-corner form, in the same order, so the same bits.
    rows = lattice[:, i] * (1 - tx) + lattice[:, i + 1] * tx
    return rows[i] * (1 - ty) + rows[i + 1] * ty


def fbm(rng: np.random.Generator, n: int, base_cells: int, octaves: int, gain: float = 0.5,
        ridged: bool = False) -> np.ndarray:
    """Fractional Brownian motion of value noise, normalised to [0, 1]."""
    total = np.zeros((n, n))
    amp, norm, cells = 1.0, 0.0, base_cells
    for _ in range(octaves):
        v = value_noise(rng, n, min(cells, n - 1))
        if ridged:
            v = (1.0 - np.abs(2.0 * v - 1.0)) ** 2
        total += amp * v
        norm += amp
        amp *= gain
        cells *= 2
    return total / norm


def smoothstep(e0: float, e1: float, x: np.ndarray) -> np.ndarray:
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3 - 2 * t)
