"""Low cloud clusters (numpy): sprite positions from a seed, and their lighting from the key light.

Lighting pre-pass (CryEngine's, after Harris & Lastra 2001, docs/sky.md#low_clouds):
for each particle, the light toward the sun is attenuated by the particles in front of it on the
way to the sun. CryEngine rendered the sorted particles from the sun and read the attenuation
back; here the same sum is analytic: each particle is a Gaussian puff, so the optical depth it
adds to a ray passing at distance d from its centre is k e^(-d^2 / r^2), counted when it lies
ahead along the light. Recomputed only when the light moves (cached by its direction).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ...scene import atmosphere


@dataclass
class Cluster:
    centre: np.ndarray        # (3,) world metres
    offsets: np.ndarray       # (n, 3) particle centres relative to `centre`
    radii: np.ndarray         # (n,) puff radii
    radius: float             # bounding sphere


CLUSTERS = 8      # clusters around the island (one impostor slot each)
PARTICLES = 56    # puffs per cluster


@lru_cache(maxsize=4)
def clusters(seed: int = 1, count: int = CLUSTERS, particles: int = PARTICLES) -> tuple[Cluster, ...]:
    rng = np.random.default_rng(1000 + seed)
    out = []
    for k in range(count):
        a = 2 * np.pi * (k + rng.uniform(0.1, 0.9)) / count
        dist = rng.uniform(2600.0, 5600.0)
        centre = np.array([dist * np.cos(a), dist * np.sin(a), atmosphere.LOW_CLOUD_HEIGHT + rng.uniform(-150, 200)])
        size = rng.uniform(280.0, 480.0)
        # A flat-bottomed heap: wide ellipsoid, particles denser low, bigger in the middle.
        u = rng.normal(size=(particles, 3)) * np.array([1.0, 0.8, 0.45]) * size * 0.5
        u[:, 2] = np.abs(u[:, 2])
        radii = size * rng.uniform(0.18, 0.32, particles) * (1.2 - 0.5 * np.linalg.norm(u, axis=1) / size)
        bound = float((np.linalg.norm(u, axis=1) + radii).max())
        out.append(Cluster(centre, u, radii, bound))
    return tuple(out)


def optical_depth_to_light(offsets: np.ndarray, radii: np.ndarray, light: np.ndarray, k: float = 1.2) -> np.ndarray:
    """(n,) sum over the puffs ahead of each particle toward `light` of k e^(-d^2 / r^2)."""
    rel = offsets[None, :, :] - offsets[:, None, :]            # i -> j
    along = rel @ light
    perp2 = (rel * rel).sum(-1) - along ** 2
    ahead = along > 0
    return (k * np.exp(-perp2 / radii[None, :] ** 2) * ahead).sum(1)


def light_particles(cluster: Cluster, key_dir, key, sky, view_dir) -> np.ndarray:
    """(n, 3) lit colour of each particle: attenuated key light with a forward-scattering lobe
    toward the viewer, plus sky light brighter on the top of the heap."""
    light = np.asarray(key_dir, np.float64)
    t = np.exp(-optical_depth_to_light(cluster.offsets, cluster.radii, light))
    cos_v = float(np.dot(np.asarray(view_dir), light))         # viewer looking toward the light
    lobe = 0.35 * (1.0 + 2.0 * max(cos_v, 0.0) ** 4)
    h = np.clip(cluster.offsets[:, 2] / max(cluster.offsets[:, 2].max(), 1e-6), 0, 1)
    return t[:, None] * np.asarray(key)[None] * lobe + np.asarray(sky)[None] * (0.45 + 0.35 * h[:, None])
