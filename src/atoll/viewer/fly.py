"""The viewer's fly camera: a position and yaw/pitch (Z up), moved by held keys and turned by the mouse.

W/S forward and back, A/D left and right, E/Q up and down, Shift five times faster; dragging with a
mouse button turns it. It hands the renderer an eye and a look-at point, as the presets do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

MOVES = {"w": (1, 0, 0), "s": (-1, 0, 0), "d": (0, 1, 0), "a": (0, -1, 0), "e": (0, 0, 1), "q": (0, 0, -1)}
FAST = 5.0
PITCH_LIMIT = math.radians(89.0)


@dataclass
class FlyCamera:
    eye: np.ndarray
    yaw: float = 0.0          # radians from +X toward +Y
    pitch: float = 0.0        # radians above the horizon
    speed: float = 25.0       # metres per second
    sensitivity: float = 0.004  # radians per pixel of mouse motion

    @classmethod
    def looking(cls, eye, target, **kw) -> FlyCamera:
        eye = np.asarray(eye, np.float64)
        d = np.asarray(target, np.float64) - eye
        yaw = math.atan2(d[1], d[0])
        pitch = math.atan2(d[2], math.hypot(d[0], d[1]))
        return cls(eye=eye, yaw=yaw, pitch=max(-PITCH_LIMIT, min(PITCH_LIMIT, pitch)), **kw)

    def forward(self) -> np.ndarray:
        cp = math.cos(self.pitch)
        return np.array([cp * math.cos(self.yaw), cp * math.sin(self.yaw), math.sin(self.pitch)])

    def right(self) -> np.ndarray:
        return np.array([math.sin(self.yaw), -math.cos(self.yaw), 0.0])

    def look_at(self) -> tuple[float, float, float]:
        return tuple(map(float, self.eye + self.forward() * 100.0))

    def move(self, keys, dt: float, fast: bool = False) -> bool:
        """Advance by the held keys over dt seconds; True when the camera moved."""
        f = r = u = 0.0
        for k in keys:
            m = MOVES.get(k.lower() if isinstance(k, str) else k)
            if m:
                f, r, u = f + m[0], r + m[1], u + m[2]
        if not (f or r or u) or dt <= 0:
            return False
        step = self.speed * (FAST if fast else 1.0) * dt
        horiz = np.array([math.cos(self.yaw), math.sin(self.yaw), 0.0])
        self.eye = self.eye + step * (f * horiz + r * self.right() + u * np.array([0.0, 0.0, 1.0]))
        return True

    def turn(self, dx: float, dy: float) -> None:
        """Mouse motion in pixels: right turns right, up looks up."""
        self.yaw -= dx * self.sensitivity
        self.pitch = max(-PITCH_LIMIT, min(PITCH_LIMIT, self.pitch - dy * self.sensitivity))
