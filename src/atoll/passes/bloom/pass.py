"""Bright pass and bloom (crysis-techniques.md section 19).

The report: bright regions are extracted from the HDR scene and blurred into a bloom texture,
which the resolve adds. Here, at reduced size as Crysis ran it:
1. bright pass into 1/4 size: a 4x4 box of the scene (no skipped pixels, so highlights do not
   flicker), times the exposure (adapted_luminance.g x --exposure), then the part of each tap's
   luminance above `threshold`, hue kept; luminance capped at `cap` first so a sun disc or a
   stray hot pixel cannot make a blotch;
2. a 2x2 box down to 1/8 size and a wide separable Gaussian there (`sigma_far` 1/8-size texels);
3. a narrow separable Gaussian at 1/4 size (`sigma_near` texels) whose vertical step also mixes in
   the wide one, bilinear up: bloom = (1 - far_weight) near + far_weight far. Two radii stand in
   for CE5's two 15-tap binomials at sigma 0.008 and 0.0576 of the width (a (1 - r)^4-like
   kernel): sigma_far 8 at 1/8 size is 0.05 of the width at any resolution.
`bloom` (1/4 size rgba16float, exposed units, 0 when disabled) is added by the tonemap pass.

Choices where the sources are silent (Crysis's bright-pass constants): threshold 1.0 in exposed
units (about 5x the scene key), cap 32, far weight 0.8 (CE5's mix is 0.92 wide).
"""

from __future__ import annotations

import math

import numpy as np
import wgpu

from ...graph import Pass, Tex
from ...graph.compute import Dispatch, linear_sampler, uniform_buffer

MAX_RADIUS = 32


def gaussian_weights(sigma: float) -> np.ndarray:
    """Discrete Gaussian taps -r..r, r = ceil(3 sigma) (at most MAX_RADIUS), summing to 1."""
    sigma = max(float(sigma), 1e-3)
    r = min(MAX_RADIUS, max(1, math.ceil(3.0 * sigma)))
    x = np.arange(-r, r + 1, dtype=np.float64)
    w = np.exp(-0.5 * (x / sigma) ** 2)
    return (w / w.sum()).astype(np.float32)


def _tex(name: str, scale: float, about: str) -> Tex:
    return Tex(name, "rgba16float", scale=scale, storage=True, about=about, display="hdr")


class BloomPass(Pass):
    name = "bloom"
    purpose = "bright pass at 1/4 size, Gaussian blur at two radii (1/4 and 1/8 size) into bloom"
    reads = ("hdr_color", "adapted_luminance")
    creates = (
        _tex("bloom_bright", 0.25, "bright pass: exposed scene above the threshold (1/4 size)"),
        _tex("bloom_tmp", 0.25, "narrow Gaussian, horizontal step (1/4 size)"),
        _tex("bloom_far", 0.125, "bright pass at 1/8 size, then the wide Gaussian"),
        _tex("bloom_far_tmp", 0.125, "wide Gaussian, horizontal step (1/8 size)"),
        _tex("bloom", 0.25, "the bloom the resolve adds (exposed units, 1/4 size)"),
    )
    params = {"threshold": 1.0, "cap": 32.0, "sigma_near": 2.0, "sigma_far": 8.0, "far_weight": 0.8}

    def _weights(self, ctx, which: str):
        w = gaussian_weights(ctx.param(f"sigma_{which}", self.name))
        buf = ctx.pipeline(("bloom-weights", which), lambda: ctx.device.create_buffer(
            label=f"bloom-weights-{which}", size=4 * (2 * MAX_RADIUS + 1),
            usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_DST))
        ctx.device.queue.write_buffer(buf, 0, w.tobytes())
        return buf, (len(w) - 1) // 2

    def setup(self, ctx) -> None:
        lin = linear_sampler(ctx)
        params = ctx.params_buffer()
        self.near_w, _ = self._weights(ctx, "near")
        self.far_w, _ = self._weights(ctx, "far")
        # (direction, radius) per blur step: written each frame, as --set may change sigma
        b = self.blur_bufs = {k: uniform_buffer(ctx, f"bloom-{k}", np.zeros(4, np.int32).tobytes())
                              for k in ("far-h", "far-v", "near-h", "near-v")}
        self.steps = [
            Dispatch(ctx, __file__, "bloom_bright.wgsl",
                     [params, "hdr_color", "adapted_luminance", lin, "bloom_bright"], "bloom_bright"),
            Dispatch(ctx, __file__, "bloom_down.wgsl", ["bloom_bright", lin, "bloom_far"], "bloom_far"),
            Dispatch(ctx, __file__, "bloom_blur.wgsl", [b["far-h"], self.far_w, "bloom_far", "bloom_far_tmp"],
                     "bloom_far"),
            Dispatch(ctx, __file__, "bloom_blur.wgsl", [b["far-v"], self.far_w, "bloom_far_tmp", "bloom_far"],
                     "bloom_far"),
            Dispatch(ctx, __file__, "bloom_blur.wgsl", [b["near-h"], self.near_w, "bloom_bright", "bloom_tmp"],
                     "bloom_tmp"),
            Dispatch(ctx, __file__, "bloom_combine.wgsl",
                     [params, b["near-v"], self.near_w, "bloom_tmp", "bloom_far", lin, "bloom"], "bloom"),
        ]

    def encode(self, ctx, encoder) -> None:
        ctx.params_buffer()
        _, rn = self._weights(ctx, "near")
        _, rf = self._weights(ctx, "far")
        for key, (d, r) in {"far-h": ((1, 0), rf), "far-v": ((0, 1), rf),
                            "near-h": ((1, 0), rn), "near-v": ((0, 1), rn)}.items():
            ctx.device.queue.write_buffer(self.blur_bufs[key], 0, np.array([*d, r, 0], np.int32).tobytes())
        cp = ctx.compute_pass(encoder)
        for step in self.steps:
            step.run(cp)
        cp.end()
