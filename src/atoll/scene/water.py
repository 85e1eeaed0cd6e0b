"""The water plane: its level and the mirror that the reflection pass and the ocean share."""

from __future__ import annotations

import numpy as np

WATER_LEVEL = 0.0  # metres: the sea surface (the island's heights are relative to it)


def mirror_matrix(level: float = WATER_LEVEL) -> np.ndarray:
    """World -> world reflection about the plane z = level (z -> 2 level - z); det = -1."""
    m = np.eye(4)
    m[2, 2] = -1.0
    m[2, 3] = 2.0 * level
    return m


def reflection_view_proj(camera, level: float = WATER_LEVEL) -> np.ndarray:
    """The camera's view-projection applied to the mirrored world: a point above the water lands
    where its mirror image would be seen, and a flat water pixel's reflection lies at its own UV."""
    return camera.view_proj() @ mirror_matrix(level)


def reflection_frustum_planes(camera, level: float = WATER_LEVEL) -> np.ndarray:
    """Frustum planes of reflection_view_proj in world space (a, b, c, d): x inside iff M x is
    inside the camera's frustum, so the planes are the camera's composed with the mirror."""
    planes = camera.frustum_planes() @ mirror_matrix(level)
    return planes / np.linalg.norm(planes[:, :3], axis=1, keepdims=True)


def mirrored_eye(camera, level: float = WATER_LEVEL) -> np.ndarray:
    e = np.asarray(camera.eye, dtype=np.float64).copy()
    e[2] = 2.0 * level - e[2]
    return e
