"""Point lights of the scene. The default island has one: a lamp on a post by a hut on the beach.

The hut itself comes with a later materials issue: `hut_site(terrain)` is where it stands (dry sand
just above the water's edge that the "beach" camera looks across at the default 17:00), and the
lamp hangs beside it. The site depends on the terrain only, never on the time of day, so the lamp
stays put when `--time` moves the sun (and the beach camera with it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .sun import Sun

MAX_POINT_LIGHTS = 3      # shadow-mask channels G, B, A (R is the sun)
LAMP_HEIGHT = 2.4         # metres above the sand
HUT_GROUND = 2.5          # metres: the hut stands where the sand has risen this far above the sea
HUT_SIDEWAYS = 7.0        # metres to the side of the beach view line, so the camera sees past it


@dataclass(frozen=True)
class PointLight:
    position: tuple[float, float, float]
    color: tuple[float, float, float] = (1.0, 0.72, 0.42)  # a warm oil-lamp tint
    intensity: float = 10.0   # HDR units at 1 m (the sun at noon is about 6)
    radius: float = 24.0      # metres: light and shadow end here
    name: str = "lamp"

    def to_dict(self) -> dict:
        return {"name": self.name, "position": list(self.position), "color": list(self.color),
                "intensity": self.intensity, "radius": self.radius}


def hut_site(terrain) -> tuple[float, float, float, float]:
    """(x, y, ground height, facing angle in radians) of the beach hut: on the sand above the
    shore opposite the default afternoon sun, facing the sea."""
    s = Sun().direction()
    away = -s[:2] / max(float(np.linalg.norm(s[:2])), 1e-6)
    t = np.arange(0.0, terrain.size_m / 2, 0.5)
    h = np.nan_to_num(terrain.height_at(t * away[0], t * away[1]), nan=-1.0)
    dry = np.flatnonzero(h > HUT_GROUND)
    shore = float(t[dry[-1]]) if len(dry) else 0.0
    side = np.array([-away[1], away[0]])
    x, y = away * shore + side * HUT_SIDEWAYS
    ground = float(np.nan_to_num(terrain.height_at(x, y), nan=0.0))
    return float(x), float(y), max(ground, 0.0), math.atan2(away[1], away[0])


def default_lights(terrain) -> list[PointLight]:
    x, y, z, facing = hut_site(terrain)
    # The lamp hangs 2 m seaward of the hut's centre, where the hut will cast its shadow inland.
    lx, ly = x + 2.0 * math.cos(facing), y + 2.0 * math.sin(facing)
    lz = max(float(np.nan_to_num(terrain.height_at(lx, ly), nan=0.0)), 0.0) + LAMP_HEIGHT
    return [PointLight((lx, ly, lz))]


def pack_lights(lights) -> bytes:
    """The PointLights uniform of shaders/point_lights.wgsl: a count, then per light
    (position, radius) and (colour * intensity, 0)."""
    data = np.zeros(4 + 8 * MAX_POINT_LIGHTS, np.float32)
    data[0] = min(len(lights), MAX_POINT_LIGHTS)
    for i, light in enumerate(lights[:MAX_POINT_LIGHTS]):
        data[4 + 8 * i: 8 + 8 * i] = (*light.position, light.radius)
        data[8 + 8 * i: 12 + 8 * i] = (*(np.asarray(light.color) * light.intensity), 0.0)
    return data.tobytes()
