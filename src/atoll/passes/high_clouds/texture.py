"""Procedural cloud density textures (numpy), tileable by construction (spectral synthesis)."""

from __future__ import annotations

from functools import lru_cache

import numpy as np


@lru_cache(maxsize=4)
def cirrus_density(size: int = 256, seed: int = 3, coverage: float = 0.6, stretch: float = 3.0) -> np.ndarray:
    """(size, size) uint8 density of high clouds: power-law noise filtered in frequency space
    (so it tiles), stretched along x into cirrus streaks, thresholded softly at `coverage`."""
    rng = np.random.default_rng(seed)
    f = np.fft.fftfreq(size)[None, :] * size
    g = np.fft.fftfreq(size)[:, None] * size
    k = np.sqrt((f / stretch) ** 2 + g ** 2)
    amp = np.where(k > 0, (k + 1.0) ** -1.6, 0.0)
    spec = amp * np.exp(2j * np.pi * rng.uniform(size=(size, size)))
    n = np.real(np.fft.ifft2(spec))
    n = (n - n.mean()) / n.std()
    d = np.clip((n * 0.35 + 0.5 - coverage) * 2.2, 0.0, 1.0)
    return np.round(d * 255).astype(np.uint8)


def density_mips(d: np.ndarray) -> list[np.ndarray]:
    """The box-filtered mip chain of a square, power-of-two uint8 density (it tiles, so 2x2
    averages need no edge rule), down to 1x1: the plane's prefilter (docs/sky.md#high_clouds)."""
    out, cur = [np.asarray(d, np.uint8)], np.asarray(d, np.float64)
    while cur.shape[0] > 1:
        n = cur.shape[0] // 2
        cur = cur.reshape(n, 2, n, 2).mean(axis=(1, 3))
        out.append(np.round(cur).astype(np.uint8))
    return out
