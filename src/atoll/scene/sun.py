"""The sun's direction from time of day, latitude and date, and its light through the air.

Direction: the standard solar-position formulas (declination from the day of the year, hour
angle from local solar time). World axes: X east, Y north, Z up.

Colour and ambient come from the atmosphere model (scene/atmosphere.py, Nishita single
scattering): the sun's light times the transmittance of the air along its path, and the sky's
irradiance on an upward surface (moonlight included at night), so they agree with the sky.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import UsageError
from . import atmosphere

SUN_ILLUMINANCE = atmosphere.SUN_INTENSITY  # the unattenuated sun, in atoll's HDR units


def parse_time(text: str) -> float:
    """'HH:MM' (or 'HH:MM:SS.s', which camera paths use for a smooth time-lapse) -> hours as a float."""
    try:
        hh, mm, *rest = text.strip().split(":")
        h, m = int(hh), int(mm)
        sec = float(rest[0]) if len(rest) == 1 else 0.0
        if len(rest) > 1 or (rest and not rest[0][:1].isdigit()):
            raise ValueError
    except (ValueError, AttributeError):  # AttributeError: not a string (the API)
        raise UsageError(f"--time {text!r}: expected HH:MM, e.g. 16:30") from None
    if not (0 <= h <= 24 and 0 <= m < 60 and 0 <= sec < 60) or (h == 24 and (m or sec)):
        raise UsageError(f"--time {text!r}: hours 0-24 and minutes 0-59")
    return h + m / 60 + sec / 3600


def format_time(hours: float) -> str:
    """Hours -> 'HH:MM:SS.ssss' that parse_time reads back (to 0.1 ms)."""
    ms = int(round(hours * 3600 * 10000))
    h, rem = divmod(ms, 3600 * 10000)
    m, rem = divmod(rem, 60 * 10000)
    return f"{h:02d}:{m:02d}:{rem / 10000:07.4f}"


@dataclass
class Sun:
    hours: float = 17.0
    latitude_deg: float = 12.0
    day_of_year: int = 172

    def _state(self) -> tuple:
        """What the sun's position follows (the key of what is kept per sun: its direction, its
        sky state, the passes' per-frame values)."""
        return (self.hours, self.latitude_deg, self.day_of_year)

    def direction(self) -> np.ndarray:
        """Unit vector toward the sun (read-only: several passes ask each frame)."""
        key = self._state()
        cached = self.__dict__.get("_direction")
        if cached is None or cached[0] != key:
            v = self._direction()
            v.setflags(write=False)
            cached = self.__dict__["_direction"] = (key, v)
        return cached[1]

    def _direction(self) -> np.ndarray:
        decl = math.radians(-23.44) * math.cos(2 * math.pi * (self.day_of_year + 10) / 365)
        ha = math.radians(15.0 * (self.hours - 12.0))
        lat = math.radians(self.latitude_deg)
        east = -math.cos(decl) * math.sin(ha)
        north = math.sin(decl) * math.cos(lat) - math.cos(decl) * math.cos(ha) * math.sin(lat)
        up = math.sin(decl) * math.sin(lat) + math.cos(decl) * math.cos(ha) * math.cos(lat)
        v = np.array([east, north, up])
        return v / np.linalg.norm(v)

    def elevation_deg(self) -> float:
        return math.degrees(math.asin(float(self.direction()[2])))

    def color(self) -> np.ndarray:
        """Sunlight reaching sea level (linear RGB, HDR units): zero once the disc has set."""
        return atmosphere.state_for(self).sun_light.copy()

    def ambient(self) -> np.ndarray:
        """Light from the whole sky on an upward surface (linear RGB), moonlight included."""
        return atmosphere.state_for(self).ambient.copy()

    def moon(self) -> tuple[np.ndarray, float]:
        """(unit vector toward the moon, lit fraction of its disc)."""
        return atmosphere.moon_position(self.hours, self.latitude_deg, self.day_of_year)

    def to_dict(self) -> dict:
        return {
            "time": f"{int(self.hours):02d}:{round((self.hours % 1) * 60):02d}",
            "hours": self.hours,
            "latitude_deg": self.latitude_deg,
            "day_of_year": self.day_of_year,
            "direction": self.direction().tolist(),
            "elevation_deg": self.elevation_deg(),
            "color": self.color().tolist(),
            "ambient": self.ambient().tolist(),
            "moon_direction": self.moon()[0].tolist(),
            "moon_lit_fraction": self.moon()[1],
        }
