"""The HDR main pass: depth EQUAL covers exactly the prepass's pixels; HDR values survive."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.mark.parametrize("camera", ["overview", "beach", "sea"])
def test_main_pass_covers_exactly_the_prepass(render, camera):
    # With the sky off, hdr_color starts at its neutral 0 (alpha 0); the main pass writes alpha 1.
    _, capture = render(camera=camera, disable=("sky",))
    geometry = capture("linear_depth")[..., 0] < 1.0
    shaded = capture("hdr_color")[..., 3] == 1.0
    assert geometry.any()
    assert (geometry == shaded).all(), f"{(geometry != shaded).sum()} pixels differ"


def test_hdr_target_keeps_values_above_one(render):
    _, capture = render(camera="beach")  # the sun's disc is in view
    hdr = capture("hdr_color").astype(np.float32)
    assert np.isfinite(hdr).all()
    assert hdr[..., :3].max() > 1.0
    assert hdr[..., :3].min() >= 0.0


def test_disabling_passes_still_renders(render):
    # bloom and sun shafts spread light onto neighbouring pixels: off, to see main's own pixels
    # Fog (after the main pass) would haze the unshaded geometry: off too for this check, and the
    # particles (smoke, spray) drawn over it, and the water (ocean, caustics on the sea floor).
    frame, capture = render(disable=("main", "bloom", "sun_shafts", "fog", "particles", "ocean", "caustics"))
    img = frame.image[..., :3].astype(int)
    geometry = capture("linear_depth")[..., 0] < 1.0
    assert img[~geometry].mean() > 40, "the sky is still drawn"
    assert (img[geometry] == 0).all(), "unshaded geometry stays at the neutral black"

    frame, capture = render(disable=("zprepass", "ocean"))  # the ocean would add the water's depth
    assert (capture("linear_depth") == 1.0).all(), "neutral linear depth is the far plane"
    assert frame.image[..., :3].mean() > 40, "an all-sky frame"


def test_sun_lights_the_terrain(render):
    lit, _ = render(camera="overview", time="12:00")
    night, _ = render(camera="overview", time="23:00")
    assert lit.image[..., :3].mean() > 3 * night.image[..., :3].mean()
