"""Arrays to viewable 8-bit pictures: single channels in grey, HDR colour tone-mapped for display."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from .io_safety import atomic_output  # noqa: F401  (re-exported: sequences, videos, captures)


def viewable(array: np.ndarray, fmt: str, display: str = "auto") -> np.ndarray:
    """(H, W, C) texture data -> (H, W) grey or (H, W, 3) RGB uint8 for a PNG.

    display: "depth" shows far-plane pixels (1.0) white and stretches the rest from near to its
    farthest value, as depth buffers are shown in the report; "unit" shows 0..1 as is; "hdr" and
    "auto" pick by channel count (grey normalised to its range, or colour tone-mapped)."""
    a = np.asarray(array)
    if display == "depth" and fmt.startswith("depth"):
        # hardware depth (perspective z / w) crowds toward 1: stretch the drawn pixels' own range,
        # nearest black to farthest light grey, by rank (equal steps of the sorted values); far white
        x = a[..., 0].astype(np.float64)
        far = x >= 1.0
        if (~far).sum() > 1:
            v = x[~far]
            levels = np.unique(np.quantile(v, np.linspace(0, 1, 256)))
            g = np.interp(x, levels, np.linspace(0, 1, len(levels))) if len(levels) > 1 else np.zeros_like(x)
            return np.where(far, 255, np.round(g * 235)).astype(np.uint8)
        return np.where(far, 255, 0).astype(np.uint8)
    if display == "depth":
        x = a[..., 0].astype(np.float64)
        far = x >= 1.0
        top = float(x[~far].max()) if (~far).any() else 1.0
        g = np.sqrt(np.clip(x / max(top, 1e-12), 0, 1))  # sqrt: more grey levels for the near field
        return np.where(far, 255, np.round(g * 235)).astype(np.uint8)
    if display == "unit":
        x = np.nan_to_num(a[..., 0].astype(np.float64) / (255.0 if a.dtype == np.uint8 else 1.0))
        return np.round(np.clip(x, 0, 1) * 255).astype(np.uint8)
    if a.dtype == np.uint8:
        return a[..., 0] if a.shape[-1] == 1 else a[..., :3] if a.shape[-1] >= 3 else a[..., 0]
    a = a.astype(np.float32)
    if a.shape[-1] == 1 or a.shape[-1] == 2:
        x = np.nan_to_num(a[..., 0], nan=0.0, posinf=1.0, neginf=0.0)
        lo, hi = (0.0, 1.0) if (x.min() >= 0 and x.max() <= 1) else (float(x.min()), float(x.max()))
        return np.round(np.clip((x - lo) / max(hi - lo, 1e-12), 0, 1) * 255).astype(np.uint8)
    rgb = np.nan_to_num(a[..., :3], nan=0.0, posinf=64.0, neginf=0.0)
    rgb = 1.0 - np.exp(-np.maximum(rgb, 0))      # display only: the same curve as the placeholder resolve
    srgb = np.where(rgb <= 0.0031308, rgb * 12.92, 1.055 * np.power(rgb, 1 / 2.4) - 0.055)
    return np.round(np.clip(srgb, 0, 1) * 255).astype(np.uint8)


def write_png(path: str | Path, pixels: np.ndarray) -> None:
    """Write atomically: a temporary file beside the target, renamed into place."""
    with atomic_output(path) as tmp:
        Image.fromarray(pixels).save(tmp, format="PNG")
