"""The z-prepass's linear depth: d = z_view / far, sky exactly 1.0, and positions reconstructed
from it (P = eye + view_vector * d) lying on the rendered surfaces."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import view_vectors

OFFSHORE = (3000.0, 3000.0)  # open sea, far from the island: the sea plane is all there is
# The ocean (passes/ocean) writes the water surface's linear depth after the opaque pass; with
# its waves off the surface is the plane z = 0, which these tests reconstruct.
FLAT = {"ocean_waves": {"height": 0.0}}


@pytest.mark.parametrize("height", [7.5, 120.0, 900.0])
def test_plane_at_known_distance(render, height):
    x, y = OFFSHORE
    # Flat water (no waves): the ocean writes the plane's linear depth.
    frame, capture = render(eye=(x, y, height), look_at=(x, y, 0.0), params=FLAT)  # straight down at the sea
    d = capture("linear_depth")[..., 0]
    far = frame.camera.far
    assert np.abs(d - height / far).max() < 1e-5


def test_sky_is_exactly_one(render):
    x, y = OFFSHORE
    _, capture = render(eye=(x, y, 10.0), look_at=(x, y + 1.0, 1000.0))  # nearly straight up
    d = capture("linear_depth")[..., 0]
    assert (d == 1.0).all()


def test_sky_pixels_look_above_the_horizon(render):
    frame, capture = render(camera="beach")
    d = capture("linear_depth")[..., 0]
    sky = d == 1.0
    assert 0.05 < sky.mean() < 0.95, "the beach view shows both sky and island"
    v = view_vectors(frame.camera, d.shape[1], d.shape[0])
    # Sea reaches past the far plane only as a sliver at the horizon: sky looks (almost) up.
    assert (v[sky][:, 2] / np.linalg.norm(v[sky], axis=1) > -0.01).all()
    assert (d[~sky] < 1.0).all() and (d[~sky] > 0).all()


@pytest.mark.parametrize("camera", ["overview", "beach", "summit", "sea"])
def test_reconstructed_positions_lie_on_the_terrain(render, camera):
    # the water surface flat (on z = 0), no plants standing on the terrain
    frame, capture = render(camera=camera, params=FLAT, disable=("vegetation",))
    d = capture("linear_depth")[..., 0].astype(np.float64)
    v = view_vectors(frame.camera, d.shape[1], d.shape[0])
    hit = d < 1.0
    p = np.asarray(frame.camera.eye) + v[hit] * d[hit][:, None]
    terrain = frame.scene.terrain.height_at(p[:, 0], p[:, 1])
    surface = np.fmax(np.nan_to_num(terrain, nan=-np.inf), 0.0)  # the sea covers what lies below 0
    err = np.abs(p[:, 2] - surface)
    far = frame.camera.far
    assert err.max() < 0.005 * far
    # Tighter than the issue asks: distant patches use coarser LOD steps, so a few metres there.
    assert np.median(err) < 0.05
    assert np.percentile(err, 99) < 3.0


def test_hardware_depth_agrees_with_linear_depth(render):
    frame, capture = render(camera="beach")
    hw = capture("depth")[..., 0].astype(np.float64)
    lin = capture("linear_depth")[..., 0].astype(np.float64)
    n, f = frame.camera.near, frame.camera.far
    z = lin * f
    geometry = lin < 1.0
    expected = (f / (n - f) * -z[geometry] + n * f / (n - f)) / z[geometry]  # WebGPU 0..1 projection
    assert np.abs(hw[geometry] - expected).max() < 1e-4
    assert (hw[~geometry] == 1.0).all()
