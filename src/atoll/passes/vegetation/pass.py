"""Vegetation: this frame's instance batches (near meshes, far impostors), wind and presets.

Draws nothing itself: it runs first, splits the island's instances by distance and view into
the batches of draw/vegetation.py and uploads them with the wind, and the geometry passes
(sun_shadows, zprepass, main) then draw them with one call each, so the same wind moves the
plants in every pass. Disabled (`--disable vegetation`), no pass draws any vegetation.

Presets (`quality` 0-3: low, medium, high, highest) set the density, the near/far switch
distance and the grass distance; `density_scale` and `switch_scale` scale them. The technique
does not give Crysis's switch distance (unconfirmed); ours: palms switch to impostors at 70 m by
default, bushes at 55 % and ferns at 45 % of that, grass fades out at 35 m, with a dithered
cross-fade over +-fade_band_m. Wind: direction (wind_x, wind_y), strength (0 = rest pose),
detail frequency and the leaf-edge / branch amplitudes in metres (CE5's defaults 0.2 and -0.5
are in its own units; ours are scaled for metre-sized plants); Settings.seconds drives time.
"""

from __future__ import annotations

from ...draw.vegetation import vegetation_for
from ...graph import Pass


class VegetationPass(Pass):
    name = "vegetation"
    purpose = "vegetation instance batches (near meshes / far impostors) and wind for the geometry passes"
    params = {
        "quality": 1,           # 0 low, 1 medium, 2 high, 3 highest (density, switch distance, grass distance)
        "density_scale": 1.0,   # times the preset's density
        "switch_scale": 1.0,    # times the preset's switch and grass distances
        "fade_band_m": 6.0,     # half-width of the near/far cross-fade
        "wind_x": 1.0,          # wind direction (normalised), world xy
        "wind_y": 0.35,
        "wind_strength": 1.0,
        "detail_freq": 1.0,
        "leaf_amp": 0.08,       # leaf-edge flutter, metres at strength 1
        "branch_amp": -0.15,    # branch up-down, metres at strength 1 (negative: tips droop)
    }
    # instance counts scale with density (x 16 ~ 7M at very_high) and the switch distance
    limits = {"quality": (0, 3), "density_scale": (0, 16), "switch_scale": (0, 16)}

    def encode(self, ctx, encoder) -> None:
        self.veg = vegetation_for(ctx, ctx.inputs.params[self.name])
        self.veg.prepare(ctx, ctx.inputs.params[self.name])

    def report(self, ctx) -> dict:
        veg = getattr(ctx, "vegetation", None)
        return veg.report() if veg is not None else {}
