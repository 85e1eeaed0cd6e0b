"""Bright pass and bloom (docs/post.md#bloom).

The report: bright regions are extracted from the HDR scene and blurred into a bloom texture,
which the resolve adds. Here, at reduced size as Crysis ran it:
1. bright pass into 1/4 size (`scale`; 1/8 on the low preset): a 4x4 box of the scene (no
   skipped pixels, so highlights do not flicker), times the exposure (adapted_luminance.g x
   --exposure), then the part of each tap's luminance above `threshold`, hue kept; luminance
   capped at `cap` first so a sun disc or a stray hot pixel cannot make a blotch;
2. a 2x2 box down to half that, 1/8 size, and a wide separable Gaussian there (`sigma_far` 1/8-size
   texels);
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

from ...graph import Buffer, Fullscreen, Pass, Sampler, Setting, Tex, Use

MAX_RADIUS = 32


def gaussian_weights(sigma: float) -> np.ndarray:
    """Discrete Gaussian taps -r..r, r = ceil(3 sigma) (at most MAX_RADIUS), summing to 1."""
    sigma = max(float(sigma), 1e-3)
    r = min(MAX_RADIUS, max(1, math.ceil(3.0 * sigma)))
    x = np.arange(-r, r + 1, dtype=np.float64)
    w = np.exp(-0.5 * (x / sigma) ** 2)
    return (w / w.sum()).astype(np.float32)


def _tex(name: str, scale, about: str) -> Tex:
    return Tex(name, "rgba16float", scale=scale, about=about, display="hdr")


NEAR, FAR = "scale", ("scale", 0.5)   # the near chain at `scale` of the screen, the far one at half that
# the four separable steps: (program and its Blur uniform, kernel, source, destination, direction)
BLURS = (("far_h", "far", "bloom_far", "bloom_far_tmp", (1, 0)), ("far_v", "far", "bloom_far_tmp", "bloom_far", (0, 1)),
         ("near_h", "near", "bloom_bright", "bloom_tmp", (1, 0)), ("near_v", "near", "bloom_tmp", "bloom", (0, 1)))


def _blur(step: str, which: str, src: str, dst: str) -> Fullscreen:
    # a fragment pass (see bloom_blur.wgsl); dst has src's size
    return Fullscreen("bloom_blur.wgsl", (Use(f"blur_{step}", "blur"), Use(f"weights_{which}", "weights"),
                                          Use(src, "src")), targets=(dst,))


class BloomPass(Pass):
    name = "bloom"
    purpose = "bright pass at 1/4 size, Gaussian blur at two radii (1/4 and 1/8 size) into bloom"
    inputs = ("hdr_color", "adapted_luminance")
    outputs = (_tex("bloom", NEAR, "the bloom the resolve adds (exposed units, 1/4 size)"),)
    transients = (
        _tex("bloom_bright", NEAR, "bright pass: exposed scene above the threshold (1/4 size)"),
        _tex("bloom_tmp", NEAR, "narrow Gaussian, horizontal step (1/4 size)"),
        _tex("bloom_far", FAR, "bright pass at 1/8 size, then the wide Gaussian"),
        _tex("bloom_far_tmp", FAR, "wide Gaussian, horizontal step (1/8 size)"),
    )
    settings = {
        "threshold": Setting(1.0, "exposed luminance above which light blooms", range=(0, 1e4)),
        "cap": Setting(32.0, "luminance cap before the threshold (fireflies, the sun disc)", range=(0, 1e6)),
        "sigma_near": Setting(2.0, "narrow Gaussian, texels of the near chain (radius 3 sigma, at most 32)",
                              range=(0, 64)),
        "sigma_far": Setting(8.0, "wide Gaussian, texels of the far chain (radius 3 sigma, at most 32)",
                             range=(0, 64)),
        "far_weight": Setting(0.8, "bloom = (1 - w) near + w far", range=(0, 1)),
        "scale": Setting(0.25, "size of the bright pass and the narrow blur relative to the screen; the wide "
                               "blur runs at half that", range=(0.0625, 0.5), presets={"low": 0.125}),
    }
    buffers = (
        Buffer("weights_near", "array<f32>", kind="storage", size=4 * (2 * MAX_RADIUS + 1)),
        Buffer("weights_far", "array<f32>", kind="storage", size=4 * (2 * MAX_RADIUS + 1)),
        *(Buffer(f"blur_{step}", "Blur", size=16) for step, *_ in BLURS),   # (direction, radius)
    )
    samplers = (Sampler("lin"),)
    programs = {
        # fragment passes: on lavapipe cheaper than compute with a storage write (docs/post.md#bloom)
        "bright": Fullscreen("bloom_bright.wgsl", ("frame", "settings", Use("hdr_color", "hdr"),
                                                   Use("adapted_luminance", "adapted"), "lin"), targets=("bloom_bright",)),
        "down": Fullscreen("bloom_down.wgsl", ("frame", "settings", Use("bloom_bright", "src"), "lin"),
                           targets=("bloom_far",)),
        **{step: _blur(step, which, src, dst) for step, which, src, dst, _ in BLURS[:3]},
        "combine": Fullscreen("bloom_combine.wgsl", ("settings", Use("blur_near_v", "blur"), Use("weights_near", "weights"),
                                                     Use("bloom_tmp", "src"), Use("bloom_far", "far"), "lin"),
                              targets=("bloom",)),
    }

    def update(self, ctx) -> None:
        """The kernels follow sigma_near / sigma_far (--set may change them between frames)."""
        radius = {}
        for which in ("near", "far"):
            w = gaussian_weights(self.value(ctx, f"sigma_{which}"))
            ctx.write_buffer(self, f"weights_{which}", w.tobytes())
            radius[which] = (len(w) - 1) // 2
        for step, which, _, _, d in BLURS:
            ctx.write_buffer(self, f"blur_{step}", np.array([*d, radius[which], 0], np.int32).tobytes())
