"""#22 [look-land]: the island up close — shadows without acne, particles and the weapon lit by
the shadow mask, bounded caustics, metals. Each on the real adapter at small size; the numbers
also come from benchmarks/look_land.py (tests/land_metrics.py holds the measurements)."""

from __future__ import annotations

import numpy as np

from atoll.api import Settings
from land_metrics import sunlit_slope_flips


def test_sunlit_slopes_have_few_isolated_shadow_flips(renderer):
    """The summit at 07:00 (a low sun on the ridges): fewer than 0.2 % of the mask's pixels on
    smooth sunlit ground are isolated flips; without the slope and normal-offset receiver biases
    there are about twice as many."""
    renderer.render(Settings(width=640, height=360, camera="summit", time="07:00"))
    frac, pixels = sunlit_slope_flips(renderer)
    assert pixels > 3000, "the view should hold sunlit slopes"
    assert frac < 0.002, f"{frac:.3%} isolated flips on sunlit slopes"
    renderer.render(Settings(width=640, height=360, camera="summit", time="07:00",
                             set={"shadow_mask": {"normal_offset": 0.0, "slope_bias": 0.0}}))
    unbiased, _ = sunlit_slope_flips(renderer)
    assert frac < 0.75 * unbiased, f"the biases should remove flips: {frac:.3%} vs {unbiased:.3%} without"
