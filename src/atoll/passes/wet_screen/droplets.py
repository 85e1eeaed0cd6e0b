"""A tileable droplet normal map, made with numpy at start-up (no texture asset): spherical-cap
drops of random size at random places, heights max-combined, normals from the height gradient."""

from __future__ import annotations

import numpy as np


def droplet_normals(size: int = 256, drops: int = 90, seed: int = 7) -> np.ndarray:
    """(size, size, 4) uint8: xyz = normal * 0.5 + 0.5 (z toward the viewer), a = 255 on a drop."""
    rng = np.random.default_rng(seed)
    centres = rng.uniform(0, size, (drops, 2))
    radii = rng.uniform(2.5, 11.0, drops) * rng.choice([1.0, 1.0, 1.6], drops)
    y, x = np.mgrid[0:size, 0:size].astype(np.float32) + 0.5
    # all drops at once as a (drops, size, size) batch; wrapped offsets make the map tile
    dx = (x[None] - centres[:, 0, None, None] + size / 2) % size - size / 2
    dy = (y[None] - centres[:, 1, None, None] + size / 2) % size - size / 2
    r2 = (dx * dx + dy * dy) / radii[:, None, None] ** 2
    caps = np.sqrt(np.clip(1.0 - r2, 0.0, None)) * radii[:, None, None]
    height = caps.max(axis=0)
    gx = (np.roll(height, -1, 1) - np.roll(height, 1, 1)) * 0.5
    gy = (np.roll(height, -1, 0) - np.roll(height, 1, 0)) * 0.5
    n = np.stack([-gx, -gy, np.ones_like(gx)], -1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    out = np.empty((size, size, 4), np.uint8)
    out[..., :3] = np.round((n * 0.5 + 0.5) * 255)
    out[..., 3] = np.where(height > 0, 255, 0)
    return out
