"""Pass tests run a pass alone on crafted inputs: here the tone-map resolve against numpy."""

from __future__ import annotations

import numpy as np

from atoll.api import Settings, run_passes
from atoll.frame.frame import build_passes
from hdr_reference import resolve


def test_tonemap_on_crafted_hdr_matches_numpy(renderer):
    """Crafted HDR, bloom and adapted luminance (exposure 0.7 in its G channel) through the
    resolve: the same exposure x --exposure, bloom, filmic curve and sRGB in numpy."""
    rng = np.random.default_rng(3)
    h, w = 90, 160
    hdr = np.concatenate([rng.exponential(1.0, (h, w, 3)), np.ones((h, w, 1))], -1).astype(np.float16)
    bloom = np.concatenate([rng.exponential(0.3, (h, w, 3)), np.ones((h, w, 1))], -1).astype(np.float16)
    adapted = np.broadcast_to(np.array([0.3, 0.7, 0.2, 0.3], np.float32), (h, w, 4))
    tonemap = next(p for p in build_passes() if p.name == "tonemap")
    graph = run_passes(renderer, [tonemap], {"hdr_color": (hdr, "rgba16float"), "bloom": (bloom, "rgba16float"),
                                             "adapted_luminance": (adapted, "rgba32float")}, Settings(exposure=1.5))
    out = graph.capture("ldr_color")[..., :3].astype(np.float64) / 255
    p = graph.ctx.inputs.params["tonemap"]
    # bloom is fed at full size, so its bilinear lookup at pixel centres is the texel itself
    # adapted luminance 0.3: far above night_luminance, so no scotopic step
    ref = resolve(hdr[..., :3], bloom[..., :3], 0.7 * 1.5, p["bloom"], p["bias"], p["white"],
                  p["saturation"], p["contrast"], p["saturation_bright"], (p["bright_from"], p["bright_to"]))
    assert np.abs(out - ref).max() <= 1.0 / 255 + 1e-6
    assert out.std() > 0.1  # the crafted input spans the curve, not one end of it
