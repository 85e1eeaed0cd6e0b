"""Where vegetation grows: a placement density per kind by terrain height and slope (numpy).

One rule, two users: the Terrain AO bake turns it into the vegetation height map of TerrainInfo1
(scene/terrain_info.py), and the vegetation issue places its instances from the same densities,
so the canopy the AO darkens under is the canopy that gets drawn.

Densities are in [0, 1]: the fraction of ground a kind covers (1 = closed canopy / full cover).
Height is metres above sea level, slope is 1 - n.z of the terrain normal (0 flat, 1 vertical).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .noise import fbm, smoothstep


@dataclass(frozen=True)
class VegetationKind:
    name: str
    height_m: float          # typical top height above the ground
    band_m: tuple[float, float, float, float]  # height window: fade in, full, full, fade out (m above sea)
    max_slope: float         # 1 - n.z above which it does not grow
    groves: tuple[float, float]  # clumping threshold window (0..1 of the clumping field)


KINDS = (
    VegetationKind("palm", 11.0, (1.2, 3.0, 22.0, 45.0), 0.18, (0.40, 0.62)),
    VegetationKind("bush", 1.6, (2.0, 5.0, 70.0, 95.0), 0.32, (0.30, 0.55)),
    VegetationKind("grass", 0.5, (2.5, 4.0, 100.0, 120.0), 0.40, (0.15, 0.35)),
)


def clumping(seed: int, n: int) -> np.ndarray:
    """(n, n) in [0, 1]: groves and clearings, from the seed (one field for every kind)."""
    return fbm(np.random.default_rng(seed + 4241), n, 24, 3)


def placement_density(height: np.ndarray, slope: np.ndarray, clump: np.ndarray | None = None) -> np.ndarray:
    """(..., len(KINDS)) density of each kind at terrain points of the given height and slope.

    Each kind: a trapezoid over height (sand and the sea stay bare, the summit too), a cut-off by
    slope (nothing on cliffs), and, with a clumping field, groves instead of an even carpet."""
    height = np.asarray(height, dtype=np.float64)
    slope = np.asarray(slope, dtype=np.float64)
    out = []
    for k in KINDS:
        a, b, c, d = k.band_m
        by_height = smoothstep(a, b, height) * (1.0 - smoothstep(c, d, height))
        by_slope = 1.0 - smoothstep(0.6 * k.max_slope, k.max_slope, slope)
        dens = by_height * by_slope
        if clump is not None:
            dens = dens * smoothstep(k.groves[0], k.groves[1], np.asarray(clump, dtype=np.float64))
        out.append(dens)
    return np.stack(out, axis=-1)


def canopy_height(density: np.ndarray) -> np.ndarray:
    """Vegetation top above the ground (m) from the densities: the tallest kind's height weighted
    by how much ground it covers (a sparse grove reads as a lower, thinner canopy)."""
    heights = np.array([k.height_m for k in KINDS])
    return (np.asarray(density) * heights).max(axis=-1)
