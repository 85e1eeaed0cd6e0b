"""The sun's direction from time of day, latitude and date, and its light through the air.

Direction: the standard solar-position formulas (declination from the day of the year, hour
angle from local solar time). World axes: X east, Y north, Z up.

Colour (placeholder until the sky issue's atmosphere model): sunlight attenuated by Rayleigh and
aerosol extinction along the air mass of Kasten & Young (1989). Ambient: a sky tint scaled by the
sun's elevation, with a faint night floor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import UsageError

# Sea-level extinction per km for R, G, B (680, 550, 440 nm) and scale heights (km).
_RAYLEIGH = np.array([5.8e-3, 13.5e-3, 33.1e-3])
_RAYLEIGH_H = 8.0
_AEROSOL = 21e-3
_AEROSOL_H = 1.2
SUN_ILLUMINANCE = 6.0  # HDR units of the unattenuated sun, in atoll's exposure scale


def parse_time(text: str) -> float:
    """'HH:MM' -> hours as a float."""
    try:
        hh, mm = text.strip().split(":")
        h, m = int(hh), int(mm)
    except ValueError:
        raise UsageError(f"--time {text!r}: expected HH:MM, e.g. 16:30") from None
    if not (0 <= h <= 24 and 0 <= m < 60) or (h == 24 and m):
        raise UsageError(f"--time {text!r}: hours 0-24 and minutes 0-59")
    return h + m / 60


@dataclass
class Sun:
    hours: float = 17.0
    latitude_deg: float = 12.0
    day_of_year: int = 172

    def direction(self) -> np.ndarray:
        """Unit vector toward the sun."""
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
        """Sunlight reaching sea level (linear RGB, HDR units)."""
        el = self.elevation_deg()
        if el <= -1.0:
            return np.zeros(3)
        e = max(el, 0.0)
        airmass = 1.0 / (math.sin(math.radians(e)) + 0.50572 * (e + 6.07995) ** -1.6364)
        tau = (_RAYLEIGH * _RAYLEIGH_H + _AEROSOL * _AEROSOL_H) * airmass
        fade = min(1.0, (el + 1.0) / 2.0)  # the disc sinks below the horizon
        return SUN_ILLUMINANCE * np.exp(-tau) * fade

    def ambient(self) -> np.ndarray:
        """Light from the whole sky on an upward surface (linear RGB)."""
        s = max(math.sin(math.radians(self.elevation_deg())), 0.0)
        day = np.array([0.30, 0.45, 0.75]) * (0.15 + 0.85 * s**0.5) * 1.2
        night = np.array([0.010, 0.014, 0.030])
        t = min(1.0, max(0.0, (self.elevation_deg() + 6.0) / 8.0))  # civil twilight
        return night + t * day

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
        }
