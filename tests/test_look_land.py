"""#22 [look-land]: the island up close — shadows without acne, particles and the weapon lit by
the shadow mask, bounded caustics, metals. Each on the real adapter at small size; the numbers
also come from benchmarks/look_land.py (tests/land_metrics.py holds the measurements)."""

from __future__ import annotations

import numpy as np

from atoll.api import Settings
from land_metrics import SHADED_EYE, caustics_ratio, cliff_isotropy, detail_variance, metal_highlight, grass_to_ground, particles_in_shadow, sunlit_slope_flips, weapon_shadow_ratio


def test_sunlit_slopes_have_few_isolated_shadow_flips(renderer):
    """The summit at 07:00 (a low sun on the ridges): fewer than 0.2 % of the mask's pixels on
    smooth sunlit ground are isolated flips. (What flips remain are the plants' shadow speckle
    200-300 m away; without the vegetation there are none, with or without the receiver biases,
    whose maths test_shadows checks against numpy.)"""
    renderer.render(Settings(width=640, height=360, camera="summit", time="07:00"))
    frac, pixels = sunlit_slope_flips(renderer)
    assert pixels > 3000, "the view should hold sunlit slopes"
    assert frac < 0.002, f"{frac:.3%} isolated flips on sunlit slopes"


def test_particles_over_shaded_ground_are_shaded_too(renderer):
    """Shore spray on the beach at 17:30, in the hill's shadow: with the sun taken through the
    shadow mask the sprites brighten the shaded sand by under 25 % (lit by the full sun they
    glowed: 1.61x)."""
    ratio, pixels = particles_in_shadow(renderer)
    assert pixels > 200, "spray should cover shaded beach in this view"
    assert ratio < 1.25, f"spray makes the shaded beach {ratio:.2f}x as bright"


def test_caustics_are_bounded_by_the_floor_they_light(renderer):
    """The beach's shallows at noon: the floor with caustics at most 3x the same floor without
    (soft bound, per channel), yet visible (unbounded they reached 5.3x and clipped)."""
    top, p99, pixels = caustics_ratio(renderer)
    assert pixels > 2000
    assert top <= 3.0 + 0.02, f"caustics make the floor {top:.2f}x as bright"
    assert p99 > 1.5, f"the caustics should still show: 99th percentile {p99:.2f}x"


def test_weapon_takes_the_suns_shadow_at_the_eye(renderer):
    """The weapon in the hill's shadow at 17:30 loses its sunlight (ambient and lamps stay: 0.86x
    the unshadowed weapon, 0.79x before the sky's multiple scattering raised the ambient,
    docs/sky.md#multiple-scattering), and keeps it where the eye stands in sun (the beach camera)."""
    shaded = weapon_shadow_ratio(renderer, *SHADED_EYE)
    sunny = weapon_shadow_ratio(renderer, camera="beach")
    assert shaded < 0.9, f"in the hill's shadow the weapon keeps {shaded:.2f} of its light"
    assert sunny > 0.98, f"in sun the weapon reads {sunny:.2f} of its light"


def test_metal_grunge_modulates_the_lobe_instead_of_masking_it():
    """Container, barrel paint and the corrugated roof: the gloss never drops into the rough
    range that flattens the Cook-Torrance lobe (m = gloss_to_m > 0.5), and rust and wear change it
    smoothly (no texel jumps by more than 0.1 from its neighbour: a modulation, not a mask)."""
    from atoll.scene.textures import MATERIALS, material_images

    spec = material_images(n=128)["specular"]
    for name in ("roof_metal", "barrel_paint", "container_paint"):
        gloss = spec[MATERIALS.index(name), ..., 3]
        assert np.percentile(gloss, 1) > 0.45, f"{name}: 1 % of texels below gloss {np.percentile(gloss, 1):.2f}"
        jump = np.maximum(np.abs(np.diff(gloss, axis=0)).max(), np.abs(np.diff(gloss, axis=1)).max())
        assert jump < 0.1, f"{name}: gloss jumps by {jump:.2f} between neighbours"


def test_terrain_detail_normals_show_near_and_fade_with_distance(renderer):
    """Inland from the hut at 16:00: the detail normals vary the grass's shading within 10 m
    (variance of the luminance ratio with / without them > 0.01), less at 10-20 m, and nothing
    beyond detail_distance (40 m)."""
    v = detail_variance(renderer)
    near, mid, far = v[(0, 10)][0], v[(10, 20)][0], v[(45, 200)][0]
    assert near > 0.01, f"detail normals barely show near the eye: variance {near:.4f}"
    assert mid < near, (near, mid)
    assert far < 1e-6, f"detail should have faded beyond 40 m: variance {far:.2e}"


def test_grass_at_grazing_angles_reads_as_grass_not_dark_streaks(renderer):
    """Eye low over the grass at 10:00: the plants' pixels are about as bright as the ground
    behind them (> 0.85x; shaded with the edge-on cards' own normals they were 0.72x)."""
    ratio, pixels = grass_to_ground(renderer)
    assert pixels > 500
    assert ratio > 0.85, f"grass at a grazing angle is {ratio:.2f}x the ground behind it"


def test_terrain_detail_albedo_shows_near_and_fades_with_distance(renderer):
    """Inland from the hut at 16:00: the detail albedo (soil, straw, leaf litter...) varies the
    ground's colour within 10 m (variance of the luminance ratio with / without it > 0.01) and
    leaves the base colour alone beyond detail_distance (40 m)."""
    v = detail_variance(renderer, param="detail_albedo")
    near, far = v[(0, 10)][0], v[(45, 200)][0]
    assert near > 0.01, f"detail albedo barely shows near the eye: variance {near:.4f}"
    assert far < 1e-6, f"detail albedo should have faded beyond 40 m: variance {far:.2e}"


def test_cliff_colour_has_no_vertical_streaks(renderer):
    """The cliff from 70 m at noon: its colour varies about as much down the face as across it
    (ratio of vertical to horizontal gradient energy 0.75-1.33; noise projected from above
    streaked it: 0.55)."""
    ratio, pixels = cliff_isotropy(renderer)
    assert pixels > 5000, "the view should hold the cliff face"
    assert 0.75 < ratio < 1.33, f"vertical / horizontal gradient energy {ratio:.2f} on the cliff"


def test_metal_lids_and_roof_show_the_suns_highlight(renderer):
    """The container's lid and the hut's corrugated roof at 16:00, seen from the sun's mirror
    direction and from the opposite azimuth at the same height: the diffuse light is the same
    both ways, so the face reads brighter toward the mirror only through its Cook-Torrance lobe
    and sky reflection (measured 10x and 19x; a lobe lost under grunge would leave about 1x)."""
    for face in ("container", "roof"):
        ratio, pixels = metal_highlight(renderer, face, size=(240, 135))
        assert pixels > 200, f"the {face} should be in view"
        assert ratio > 2.0, f"the {face} is only {ratio:.2f}x as bright toward the sun's mirror direction"


def test_overview_canopy_impostors_cover_like_their_meshes(renderer):
    """The overview at 17:30 (its camera turns with the sun: the near shore's palms seen 30-50
    degrees from above), the middle at a 640x360 frame's pixels: all the plants as impostors
    cover the forest's land within 15 % of all of them as meshes (0.83x with level side views
    only: a palm's level fronds are a thin arc seen level; 0.90x with its raised views)."""
    from land_metrics import HALF_FOV, canopy_coverage, only

    mesh, pixels = canopy_coverage(renderer, time="17:30", vegetation={"switch_scale": 16.0}, scene=only(), fov=HALF_FOV)
    imp, _ = canopy_coverage(renderer, time="17:30", vegetation={"switch_scale": 0.0}, scene=only(), fov=HALF_FOV)
    assert pixels > 3000, "the view should hold the forest"
    assert mesh > 0.3, f"the meshes cover only {mesh:.1%} of the forest"
    assert imp / mesh > 0.85, f"the impostors cover {imp / mesh:.2f}x the meshes' forest pixels"
