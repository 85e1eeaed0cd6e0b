"""Pass tests run a pass alone on crafted inputs: here the tone-map resolve against numpy."""

from __future__ import annotations

import numpy as np

from atoll.api import Settings, run_passes
from atoll.frame.frame import build_passes


def _srgb(x):
    return np.where(x <= 0.0031308, x * 12.92, 1.055 * np.power(x, 1 / 2.4) - 0.055)


def test_tonemap_on_crafted_hdr_matches_numpy(renderer):
    rng = np.random.default_rng(3)
    hdr = np.concatenate([rng.exponential(1.0, (90, 160, 3)), np.ones((90, 160, 1))], -1).astype(np.float16)
    tonemap = next(p for p in build_passes() if p.name == "tonemap")
    graph = run_passes(renderer, [tonemap], {"hdr_color": (hdr, "rgba16float")}, Settings(exposure=1.5))
    out = graph.capture("ldr_color")[..., :3].astype(np.float64) / 255
    ref = _srgb(1 - np.exp(-1.5 * hdr[..., :3].astype(np.float64)))
    assert np.abs(out - ref).max() <= 1.0 / 255 + 1e-6
