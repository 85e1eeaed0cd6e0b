"""The camera: eye + look-at, a perspective projection for WebGPU's 0..1 clip z.

World: metres, Z up, right-handed. View space: right-handed, looking down -Z, so the view-space
distance along the forward axis is z_view = -(V p).z. Linear depth is d = z_view / far.
Matrices are float64 numpy arrays for column vectors (clip = P @ V @ p).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def _normalize(v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    return v / n if n > 0 else v


@dataclass
class Camera:
    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    fov_y_deg: float = 60.0
    near: float = 0.25
    far: float = 8000.0
    aspect: float = 16 / 9

    def _state(self) -> tuple:
        return (tuple(map(float, self.eye)), tuple(map(float, self.target)), self.fov_y_deg, self.near,
                self.far, self.aspect)

    def _kept(self, name: str, make):
        """`make()` once per camera state (several passes ask each frame; numpy's small-array
        calls cost ~10 us each), read-only."""
        key = self._state()
        cached = self.__dict__.get(name)
        if cached is None or cached[0] != key:
            value = make()
            for a in value if isinstance(value, tuple) else (value,):
                a.setflags(write=False)
            cached = self.__dict__[name] = (key, value)
        return cached[1]

    def basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(right, up, forward) unit vectors in world space."""
        return self._kept("_basis", self._basis)

    def _basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        eye = np.asarray(self.eye, dtype=np.float64)
        fwd = _normalize(np.asarray(self.target, dtype=np.float64) - eye)
        world_up = np.array([0.0, 0.0, 1.0])
        if abs(float(fwd @ world_up)) > 0.999:  # looking straight up or down: pick north as "up"
            world_up = np.array([0.0, 1.0, 0.0])
        right = _normalize(np.cross(fwd, world_up))
        up = np.cross(right, fwd)
        return right, up, fwd

    def view(self) -> np.ndarray:
        return self._kept("_view", self._view)

    def _view(self) -> np.ndarray:
        r, u, f = self.basis()
        eye = np.asarray(self.eye, dtype=np.float64)
        m = np.eye(4)
        m[0, :3], m[1, :3], m[2, :3] = r, u, -f
        m[:3, 3] = -m[:3, :3] @ eye
        return m

    def proj(self) -> np.ndarray:
        f = 1.0 / math.tan(math.radians(self.fov_y_deg) / 2)
        n, fa = self.near, self.far
        m = np.zeros((4, 4))
        m[0, 0] = f / self.aspect
        m[1, 1] = f
        m[2, 2] = fa / (n - fa)
        m[2, 3] = n * fa / (n - fa)
        m[3, 2] = -1.0
        return m

    def view_proj(self) -> np.ndarray:
        return self._kept("_view_proj", lambda: self.proj() @ self.view())

    def far_corners(self) -> np.ndarray:
        """Vectors from the eye to the far-plane corners, rows: top-left, top-right, bottom-left,
        bottom-right (texture origin top-left). P = eye + lerp(corners, uv) * d."""
        r, u, f = self.basis()
        th = math.tan(math.radians(self.fov_y_deg) / 2)
        out = []
        for sy in (1.0, -1.0):
            for sx in (-1.0, 1.0):
                out.append(self.far * (f + sx * th * self.aspect * r + sy * th * u))
        return np.array(out)

    def frustum_planes(self) -> np.ndarray:
        """(6, 4) planes (a, b, c, d) with a*x + b*y + c*z + d >= 0 inside (Gribb-Hartmann, 0..1 z)."""
        from .light_space import frustum_planes

        # Several passes cull against the camera each frame: compute once per camera state.
        return self._kept("_planes", lambda: frustum_planes(self.view_proj()))

    def to_dict(self) -> dict:
        return {
            "eye": list(map(float, self.eye)),
            "target": list(map(float, self.target)),
            "fov_y_deg": self.fov_y_deg,
            "near": self.near,
            "far": self.far,
            "aspect": self.aspect,
            "view": self.view().tolist(),
            "proj": self.proj().tolist(),
            "view_proj": self.view_proj().tolist(),
            "far_corners": self.far_corners().tolist(),
        }
