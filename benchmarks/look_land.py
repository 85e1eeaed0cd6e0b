"""Every number of #22 [look-land] (the island up close), for the closing note:

    .venv/bin/python benchmarks/look_land.py            # all of them, at the tests' sizes

- isolated flips of the sun mask on the summit's smooth sunlit slopes (07:00, 12:00, 640x360),
  with the slope-scaled and normal-offset receiver biases and without them;
- caustics: the lit sea floor with caustics over the same floor without (beach, noon);
- shore spray over shaded sand: the image with the particles over it without (beach, 17:30);
- the weapon's light with the sun's shadows over without (in the hill's shadow; in sun);
- the terrain detail normals' effect on the shading by distance (variance, inland from the hut);
- grass seen at a grazing angle over the ground behind it;
- each impostor species against its mesh at the switch (with wind and at rest), the switch band's
  stipple at a still camera, the overview's canopy coverage (meshes against impostors);
- instance counts (vegetation by species, objects) and triangles per frame (overview, beach).
The measurements are tests/land_metrics.py's, shared with tests/test_look_land.py.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from land_metrics import (IMPOSTOR_PLANTS, SHADED_EYE, canopy_coverage, caustics_ratio, cliff_isotropy,  # noqa: E402
                          detail_variance, fade_stipple, grass_to_ground, impostor_compare, metal_highlight, only,
                          particles_in_shadow, sunlit_slope_flips, weapon_shadow_ratio)

from atoll.api import Renderer, Settings, frame_report  # noqa: E402

NO_BIAS = {"shadow_mask": {"normal_offset": 0.0, "slope_bias": 0.0}}


def main() -> None:
    with Renderer() as r:
        for t in ("07:00", "12:00"):
            got = []
            for extra in ({}, {"set": NO_BIAS}):
                r.render(Settings(width=640, height=360, camera="summit", time=t, **extra))
                got.append(sunlit_slope_flips(r))
            print(f"shadow flips, summit {t}, 640x360: {got[0][0]:.3%} of {got[0][1]} sunlit-slope pixels "
                  f"(without slope/normal bias {got[1][0]:.3%}; target < 0.2 %)")
        top, p99, n = caustics_ratio(r)
        print(f"caustics, beach 12:00: max {top:.2f}x the floor without them, 99th percentile {p99:.2f}x, "
              f"{n} pixels (target <= ~3x)")
        ratio, n = particles_in_shadow(r)
        print(f"spray over shaded sand, beach 17:30: {ratio:.2f}x the sand without it ({n} pixels)")
        print(f"weapon light with / without sun shadows: in the hill's shadow {weapon_shadow_ratio(r, *SHADED_EYE):.2f}, "
              f"in sun (beach) {weapon_shadow_ratio(r, camera='beach'):.2f}")
        bands = ", ".join(f"{lo}-{hi} m {v:.4f} ({n} px)" for (lo, hi), (v, n) in detail_variance(r).items())
        print(f"terrain detail normals, inland from the hut 16:00: variance of the luminance ratio with / without: {bands}")
        bands = ", ".join(f"{lo}-{hi} m {v:.4f} ({n} px)"
                          for (lo, hi), (v, n) in detail_variance(r, param="detail_albedo").items())
        print(f"terrain detail albedo, same view: variance of the luminance ratio with / without: {bands}")
        for size in ((320, 180), (640, 360)):
            ratio, n = cliff_isotropy(r, size)
            print(f"cliff colour {size[0]}x{size[1]}: vertical / horizontal gradient energy {ratio:.2f} "
                  f"over {n} face pixels (target ~1)")
        for face in ("container", "roof"):
            ratio, n = metal_highlight(r, face)
            print(f"{face} at 16:00, 320x180: {ratio:.2f}x as bright from the sun's mirror direction as from "
                  f"the opposite azimuth ({n} pixels; ~1 without a visible lobe)")
        for species in IMPOSTOR_PLANTS:
            for label, veg in (("wind", {}), ("rest", {"wind_strength": 0.0})):
                m = impostor_compare(r, species, vegetation=veg)
                print(f"{species} mesh vs impostor at the switch ({label}; 320x180 at 32.2 deg = a 640x360 frame's "
                      f"pixels): per-pixel mean abs difference {m['mad']:.1f}/255 (where both cover: "
                      f"{m['shading']:.1f}; covered by one only: {m['silhouette']:.0%} of the pixels), difference "
                      f"of means {m['mean']:.1f}/255, impostor coverage {m['coverage']:.2f}x the mesh's "
                      f"({m['pixels']} pixels; targets 2/255 and within 15 %)")
        frac, n = fade_stipple(r)
        print(f"switch band, still camera: {frac:.1%} of neighbouring plant pixel pairs show different drawings ({n} px)")
        cov, n = canopy_coverage(r, size=(640, 360))
        mesh, _ = canopy_coverage(r, size=(640, 360), vegetation={"switch_scale": 16.0}, scene=only())
        imp, _ = canopy_coverage(r, size=(640, 360), vegetation={"switch_scale": 0.0}, scene=only())
        print(f"overview 12:00 640x360: plants cover {cov:.1%} of the forest's land pixels ({n}); without grass, "
              f"all meshes {mesh:.1%}, all impostors {imp:.1%} ({imp / max(mesh, 1e-9):.2f}x)")
        for t in ("10:00", "17:30"):
            ratio, n = grass_to_ground(r, t)
            print(f"grass at a grazing angle {t}: {ratio:.2f}x the ground behind it ({n} pixels)")
        for cam in ("overview", "beach"):
            frame = r.render(Settings(width=640, height=360, camera=cam, time="12:00"))
            rep = frame_report(r, frame)
            veg = next((p.get("info", {}) for p in rep["passes"] if p["name"] == "vegetation"), {})
            objects = rep["objects"] or {}
            print(f"{cam} 12:00 640x360: {rep['totals']['triangles']} triangles, {rep['totals']['draw_calls']} draws; "
                  f"vegetation {veg.get('instances')} instances {veg.get('by_species')}, camera batches "
                  f"{veg.get('camera_batches')}; objects {objects.get('objects', objects.get('count'))}")


if __name__ == "__main__":
    main()
