"""Issue #21 [look-sky] targets on the real adapter at 320x180 (measures: tests/look_metrics.py;
all of them for the four presets and four hours: benchmarks/look_sky.py)."""

from __future__ import annotations

import pytest

from atoll.api import Settings
from conftest import SMALL
from look_metrics import frame_metrics, moon_glint, reflection_error, turn_shimmer, zenith_blue_red


@pytest.mark.parametrize("time", ["12:00", "08:00", "16:30"])
def test_reflection_sky_is_the_sky_model(renderer, time):
    # the mirrored direction's radiance is the sky pass's model (sky_dome was off by 2-4x)
    assert reflection_error(renderer, time=time) < 0.10


@pytest.mark.parametrize("camera,time", [("sea", "12:00"), ("overview", "12:00"), ("summit", "12:00"),
                                         ("sea", "06:30"), ("overview", "17:30")])
def test_horizon_is_seamless(renderer, camera, time):
    m = frame_metrics(renderer, Settings(**SMALL, camera=camera, time=time))
    assert abs(m["horizon_step"] - 1.0) <= 0.15, m


@pytest.mark.parametrize("camera", ["sea", "overview", "summit", "beach"])
def test_open_sea_at_noon_reads_blue_and_sunlit_clouds_near_white(renderer, camera):
    m = frame_metrics(renderer, Settings(**SMALL, camera=camera, time="12:00"))
    if camera != "beach":   # the beach view holds no open sea
        assert m["sea_blue_red"] >= 1.4, m
    if camera != "overview":   # the overview's sky is a strip at the horizon: clouds there are haze
        assert m["cloud_max"] >= 220, m
    if camera == "beach":   # item 4's contrast: the beach's luma spans at least 40..220 (p5..p95)
        assert m["luma_p5"] <= 40 and m["luma_p95"] >= 220, m


@pytest.mark.parametrize("time", ["12:00", "10:30", "14:00"])
def test_noon_zenith_is_saturated_blue(renderer, time):
    assert zenith_blue_red(renderer, time=time) >= 2.2


@pytest.mark.parametrize("camera", ["sea", "summit", "overview", "beach"])
def test_a_subpixel_turn_barely_changes_the_sky(renderer, camera):
    # the high clouds are prefiltered (mip chain, footprint 5 px overhead, 8 px low in the sky
    # where the detail is sub-pixel), the low clouds' impostors are drawn at about their screen
    # size with soft rims: a 0.3 px turn changes sky pixels by at most 1/255 on average
    # (point-sampled mip 0: 1.2-2.2/255; one 5 px footprint left the beach view at 1.07/255)
    assert turn_shimmer(renderer, camera) <= 1.0 / 255


@pytest.mark.parametrize("time", ["19:30", "20:15", "21:00"])
def test_full_moon_lays_a_glint_path_and_the_night_sea_meets_the_sky(renderer, time):
    # looking out to sea toward the rising full moon (before: no moon glint, the sea under the
    # horizon 32-45 % of the sky over it)
    glint, step = moon_glint(renderer, time)
    assert glint >= 2.0
    assert step >= 0.35


def test_gallery_writes_the_sheet_tiles_index_and_a_progress_bar(renderer, tmp_path):
    import io

    from atoll import gallery
    from PIL import Image

    cols = gallery.COLUMNS[1:3]
    log = io.StringIO()
    sheet = gallery.run(tmp_path / "g", 64, 36, tmp_path / "s.jpg", renderer=renderer, stream=log,
                        cameras=("sea", "beach"), columns=cols)
    assert Image.open(sheet).size == (64 * 2, 36 * 2)
    index = (tmp_path / "g" / "index.html").read_text()
    assert index.count("<img") == 4 and '"time": "17:30"' in index.replace("&quot;", '"')
    lines = log.getvalue().splitlines()
    assert len(lines) == 4 and lines[-1].startswith("atoll: gallery [" + "#" * 30 + "] 4/4")
    assert 0 < (tmp_path / "s.jpg").stat().st_size <= 400_000


def test_high_clouds_appear_in_the_reflection(renderer):
    from look_metrics import OPEN_SEA

    out = []
    for disable in ((), ("high_clouds",)):
        renderer.render(Settings(**SMALL, time="12:00", eye=OPEN_SEA[0], look_at=OPEN_SEA[1], disable=disable))
        out.append(renderer.capture("reflection")[..., :3].astype(float))
    with_clouds, bare = out
    # white cirrus over the blue sky: brighter and less blue where the mirror holds clouds
    assert with_clouds.mean() > bare.mean() * 1.05
    assert (with_clouds[..., 2] / with_clouds[..., 0]).mean() < (bare[..., 2] / bare[..., 0]).mean()


def test_clouds_occlude_stars(renderer):
    # the sky pass's stars under a uniform cloud of opacity 0.6 (alpha 0.36): a star shows
    # e^(-6 x 0.6) = 3 % of itself through it, not the 64 % that alpha alone lets through
    import numpy as np

    from atoll.api import run_passes
    from atoll.passes.high_clouds.high_clouds import HighCloudsPass
    from atoll.passes.sky.sky import SkyPass

    sky_only = np.ones((180, 320, 1), np.float32)
    s = Settings(**SMALL, time="23:00", eye=(0.0, 0.0, 2.0), look_at=(0.0, 1000.0, 900.0))
    spikes = []
    for rho in (0, 153):
        hc = HighCloudsPass(np.full((256, 256), rho, np.uint8))
        g = run_passes(renderer, [hc, SkyPass()], {"linear_depth": (sky_only, "r32float")}, s)
        lum = g.capture("hdr_color")[..., :3].astype(float) @ np.array([0.2126, 0.7152, 0.0722])
        spikes.append(np.percentile(lum - np.median(lum), 99.9))
    assert spikes[1] < 0.1 * spikes[0], spikes
