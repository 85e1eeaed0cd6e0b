"""Vegetation: this frame's instance batches (near meshes, far impostors), wind and presets.

Draws nothing itself: it runs first, culls the island's instances per view (a compute pass,
draw/vegetation_cull.py; `gpu_cull` 0: the numpy reference) into the batches of
draw/vegetation.py, uploads the wind, and puts them as its output `vegetation_batches`; the
geometry passes (reflection, sun_shadows, zprepass, main) declare it as an input
and draw them with one call each, so the same wind moves the plants in every pass (the graph
refuses a geometry pass placed before this one). Disabled (`--disable vegetation`), the output
is None and no pass draws any vegetation.

Presets (`quality` 0-3: low, medium, high, highest, the quality presets' low .. very_high) set
the density, the near/far switch distance and the grass distance; `density_scale` and
`switch_scale` scale them. The technique does not give Crysis's switch distance (unconfirmed);
ours: palms switch to impostors at 70 m by default, bushes at 55 % and ferns at 45 % of that,
grass fades out at 35 m; within +-fade_band_m each plant switches whole at its own distance.
Wind: direction (wind_x, wind_y), strength (0 = rest pose), detail frequency and the leaf-edge / branch amplitudes in
metres (CE5's defaults 0.2 and -0.5 are in its own units; ours are scaled for metre-sized
plants); Settings.seconds drives time. See docs/vegetation.md.
"""

from __future__ import annotations

from ...draw.vegetation import vegetation_for
from ...graph import Obj, Pass, Setting


class VegetationPass(Pass):
    name = "vegetation"
    purpose = "vegetation instance batches (near meshes / far impostors) and wind for the geometry passes"
    outputs = (Obj("vegetation_batches", neutral=lambda: None,
                   about="this frame's plant batches (draw/vegetation.py VegetationDrawable), drawn by the geometry passes"),)
    # instance counts scale with density (x 16 ~ 7M at very_high) and the switch distance
    settings = {
        "quality": Setting(1, "0 low, 1 medium, 2 high, 3 highest: density, switch and grass distances",
                           choices=(0, 1, 2, 3), presets={"low": 0, "medium": 1, "high": 2, "very_high": 3}),
        "density_scale": Setting(1.0, "times the quality's density", range=(0, 16)),
        "switch_scale": Setting(1.0, "times the quality's switch and grass distances", range=(0, 16)),
        "gpu_cull": Setting(1, "1: cull per view in a compute pass with indirect draws; 0: the numpy reference "
                               "(the same image)", choices=(0, 1)),
        "impostor_depth": Setting(0, "1: impostors write the depth of the mesh's surface from the atlas (shadow mask, "
                                     "screen AO and casters see the plant's volume); 0: flat cards (cheaper: a written "
                                     "depth turns the early depth test off; the sun cascades take ~2x on lavapipe)",
                                  choices=(0, 1), presets={"high": 1, "very_high": 1}),
        "fade_band_m": Setting(6.0, "half-width of the near/far switch band (each plant switches at its own distance in it), metres", range=(0, 100)),
        "wind_x": Setting(1.0, "wind direction (normalised), world x", range=(-100, 100)),
        "wind_y": Setting(0.35, "wind direction (normalised), world y", range=(-100, 100)),
        "wind_strength": Setting(1.0, "wind strength (0: rest pose)", range=(0, 100)),
        "detail_freq": Setting(1.0, "frequency of the detail bending", range=(0, 100)),
        "leaf_amp": Setting(0.08, "leaf-edge flutter, metres at strength 1", range=(-10, 10)),
        "branch_amp": Setting(-0.15, "branch up-down, metres at strength 1 (negative: tips droop)", range=(-10, 10)),
    }

    def update(self, ctx) -> None:
        # The plants' GPU data lives as long as the device (the impostor bake is not cheap): one
        # slot in the device cache, rebuilt when the seed, the density or the terrain change.
        kept = ctx.pipeline(("vegetation", "drawable"), dict)
        kept["v"] = vegetation_for(ctx, self.values(ctx), kept.get("v"))
        kept["v"].prepare(ctx, self.values(ctx))
        ctx.put("vegetation_batches", kept["v"])

    def encode(self, ctx, encoder) -> None:
        # GPU culling of the camera, casters and reflection views (the numpy path uploaded its
        # lists in update()); the sun's cascades are culled by sun_shadows (cull_lights)
        ctx.objects["vegetation_batches"].encode(ctx, encoder)

    def report(self, ctx) -> dict:
        veg = ctx.objects.get("vegetation_batches")
        return veg.report() if veg is not None else {}
