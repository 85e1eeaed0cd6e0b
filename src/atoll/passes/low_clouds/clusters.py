"""Low cloud clusters (numpy): cumulus heaps of puffs from a seed, and their lighting from the key light.

Lighting pre-pass (CryEngine's, after Harris & Lastra 2001, docs/sky.md#low_clouds):
for each particle, the light toward the sun is attenuated by the particles in front of it on the
way to the sun. CryEngine rendered the sorted particles from the sun and read the attenuation
back; here the same sum is analytic: each particle is a Gaussian puff, so the optical depth it
adds to a ray passing at distance d from its centre is k e^(-d^2 / r^2), counted when it lies
ahead along the light. Recomputed only when the light moves (the slot's re-render).

Shape (#21 item 6): a cumulus is a flat base at the condensation level (~1.2 km over a tropical
sea) under a cauliflower dome a few hundred metres to ~1.5 km wide, built of two to four
towers; big puffs fill the core, small ones roughen the top and the rim.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ...scene import atmosphere


@dataclass
class Cluster:
    centre: np.ndarray        # (3,) world metres (the middle of its bounds)
    offsets: np.ndarray       # (n, 3) particle centres relative to `centre`
    radii: np.ndarray         # (n,) puff radii
    radius: float             # bounding sphere
    base: float               # the flat base's height relative to `centre` (negative)


CLUSTERS = 12     # clusters around the island (one impostor slot each)
PARTICLES = 72    # puffs per cluster


def _heap(rng, width: float, particles: int):
    """Puff centres and radii of one cumulus, base at z = 0."""
    towers = rng.integers(2, 5)
    tx = rng.uniform(-0.32, 0.32, (towers, 2)) * width * np.array([1.0, 0.6])
    th = width * rng.uniform(0.35, 0.75, towers)                        # tower heights
    th[0] = width * rng.uniform(0.6, 0.8)                               # one main tower
    tr = width * rng.uniform(0.22, 0.34, towers)                        # tower half-widths
    pick = rng.integers(0, towers, particles)
    # a point in the tower's dome: radius rho in its footprint, height up to the dome's top
    ang = rng.uniform(0, 2 * np.pi, particles)
    rho = np.sqrt(rng.uniform(0, 1, particles))
    xy = tx[pick] + (rho * tr[pick])[:, None] * np.stack([np.cos(ang), np.sin(ang)], 1)
    top = th[pick] * np.sqrt(np.clip(1 - rho ** 2, 0.05, 1))
    z = top * rng.uniform(0.1, 1.0, particles) ** 0.6
    # big puffs in the core, small ones at the top and the rim (the cauliflower edge)
    outer = np.clip(0.6 * rho + 0.5 * z / th[pick], 0, 1)
    radii = width * rng.uniform(0.10, 0.16, particles) * (1.25 - 0.7 * outer)
    z = np.maximum(z, 0.55 * radii)                                     # puffs sit on the base
    return np.column_stack([xy, z]), radii


@lru_cache(maxsize=4)
def clusters(seed: int = 1, count: int = CLUSTERS, particles: int = PARTICLES) -> tuple[Cluster, ...]:
    rng = np.random.default_rng(1000 + seed)
    out = []
    for k in range(count):
        a = 2 * np.pi * (k + rng.uniform(0.1, 0.9)) / count
        dist = rng.uniform(2200.0, 5800.0)
        width = rng.uniform(500.0, 1500.0)
        p, radii = _heap(rng, width, particles)
        base = atmosphere.LOW_CLOUD_HEIGHT + rng.uniform(-100.0, 150.0)
        mid = 0.5 * (p.min(0) + p.max(0))
        u = p - mid
        bound = float((np.linalg.norm(u, axis=1) + radii).max())
        centre = np.array([dist * np.cos(a), dist * np.sin(a), base + mid[2]])
        out.append(Cluster(centre, u, radii, bound, float(-mid[2])))
    return tuple(out)


def optical_depth_to_light(offsets: np.ndarray, radii: np.ndarray, light: np.ndarray, k: float = 0.6) -> np.ndarray:
    """(n,) sum over the puffs ahead of each particle toward `light` of k e^(-d^2 / r^2)."""
    rel = offsets[None, :, :] - offsets[:, None, :]            # i -> j
    along = rel @ light
    perp2 = (rel * rel).sum(-1) - along ** 2
    ahead = along > 0
    return (k * np.exp(-perp2 / radii[None, :] ** 2) * ahead).sum(1)


def transmittance_to_light(cluster: Cluster, key_dir) -> np.ndarray:
    """(n,) the key light reaching each puff. Two lobes: the single-scattered exp(-tau), and a
    long tail for the light scattered many times inside the cloud (so the core is dim, not black)."""
    tau = optical_depth_to_light(cluster.offsets, cluster.radii, np.asarray(key_dir, np.float64))
    return np.maximum(np.exp(-tau), 0.3 * np.exp(-0.15 * tau))


def phase_hg(c: float, g: float) -> float:
    return (1 - g * g) / (4 * np.pi * (1 + g * g - 2 * g * c) ** 1.5)


def light_particles(cluster: Cluster, key_dir, key, sky) -> tuple[np.ndarray, np.ndarray]:
    """(n, 3) key light reaching each puff and (n, 3) its sky light (the top of the heap sees
    more of the sky than its base, which sees the darker sea)."""
    t = transmittance_to_light(cluster, key_dir)
    h = np.clip((cluster.offsets[:, 2] - cluster.base) / max(cluster.offsets[:, 2].max() - cluster.base, 1e-6), 0, 1)
    return t[:, None] * np.asarray(key)[None], np.asarray(sky)[None] * (0.35 + 0.65 * h[:, None])
