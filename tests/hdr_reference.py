"""numpy versions of the HDR chain's maths (shaders/tonemap_curves.wgsl, exposure.wgsl,
soft_light.wgsl, passes/tonemap), for the tests to compare the GPU with."""

from __future__ import annotations

import numpy as np

LUMA = np.array([0.2126, 0.7152, 0.0722])


def srgb(x):
    x = np.asarray(x, np.float64)
    return np.where(x <= 0.0031308, x * 12.92, 1.055 * np.power(np.maximum(x, 0), 1 / 2.4) - 0.055)


def filmic_raw(x):
    a, b, c, d, e, f = 0.15, 0.50, 0.10, 0.20, 0.02, 0.30
    return (x * (a * x + c * b) + d * e) / (x * (a * x + b) + d * f) - e / f


def filmic(x, white):
    return np.clip(filmic_raw(np.maximum(x, 0.0)) / filmic_raw(white), 0.0, 1.0)


def scene_key(lum):
    return 1.03 - 2.0 / (2.0 + np.log2(np.maximum(lum, 0.0) + 1.0))


def auto_exposure(lum, lo, hi):
    return np.clip(scene_key(lum) / np.maximum(lum, 1e-6), lo, hi)


def soft_light(a, b):
    """pegtop's soft light."""
    return 2 * a * b + a * a * (1 - 2 * b)


def saturate(x, s):
    """Chroma scaled by s about the Rec. 709 luminance, kept non-negative (grey input: unchanged)."""
    x = np.asarray(x, np.float64)
    y = (x @ LUMA)[..., None] if x.ndim and x.shape[-1] == 3 else x
    return np.maximum(y + (x - y) * s, 0.0)


def grade(y, contrast):
    """The grade's contrast: y^k / 0.18^(k - 1), clamped to 0..1."""
    return np.clip(np.maximum(y, 0.0) ** contrast / 0.18 ** (contrast - 1.0), 0.0, 1.0)


def smoothstep(e0, e1, x):
    t = np.clip((np.asarray(x, np.float64) - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3 - 2 * t)


def resolve(hdr, bloom, exposure, bloom_amount, bias, white, saturation=1.0, contrast=1.0,
            saturation_bright=None, bright=(0.15, 0.6)):
    """The tonemap pass: sRGB(grade(filmic(bias saturate(hdr exposure + amount bloom)))); with
    `saturation_bright`, the saturation rolls off toward it over the exposed luminance `bright`
    (the eye adapted to daylight: no scotopic step)."""
    x = np.asarray(hdr, np.float64) * exposure + bloom_amount * np.asarray(bloom, np.float64)
    s = saturation
    if saturation_bright is not None:
        s = saturation + (saturation_bright - saturation) * smoothstep(bright[0], bright[1], x @ LUMA)[..., None]
    return srgb(grade(filmic(bias * saturate(x, s), white), contrast))


def bilinear_up(src, h, w):
    """Sample src (h0, w0, C) at the pixel centres of an (h, w) target, bilinear, clamp to edge
    (what textureSampleLevel with a linear clamp sampler does)."""
    h0, w0 = src.shape[:2]
    y = np.clip((np.arange(h) + 0.5) / h * h0 - 0.5, 0, h0 - 1)
    x = np.clip((np.arange(w) + 0.5) / w * w0 - 0.5, 0, w0 - 1)
    y0, x0 = np.floor(y).astype(int), np.floor(x).astype(int)
    y1, x1 = np.minimum(y0 + 1, h0 - 1), np.minimum(x0 + 1, w0 - 1)
    fy, fx = (y - y0)[:, None, None], (x - x0)[None, :, None]
    s = np.asarray(src, np.float64)
    top = s[y0][:, x0] * (1 - fx) + s[y0][:, x1] * fx
    bottom = s[y1][:, x0] * (1 - fx) + s[y1][:, x1] * fx
    return top * (1 - fy) + bottom * fy
