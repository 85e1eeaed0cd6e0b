"""Procedural cloud density textures (numpy), tileable by construction (spectral synthesis): the
high cloud plane's (passes/high_clouds) and its reflection's (passes/reflection)."""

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


def mipped_texture(device, d: np.ndarray, texture=None):
    """Upload a square uint8 density with its mip chain into an r8unorm texture (made here
    unless given: one of DENSITY_SIZE with the full chain)."""
    import wgpu

    levels = density_mips(d)
    if texture is None:
        n = levels[0].shape[0]
        texture = device.create_texture(label="cloud-density-mips", size=(n, n, 1), format="r8unorm",
                                        mip_level_count=len(levels),
                                        usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST)
    for m, lv in enumerate(levels[:texture.mip_level_count]):
        n = lv.shape[0]
        device.queue.write_texture({"texture": texture, "mip_level": m, "origin": (0, 0, 0)},
                                   np.ascontiguousarray(lv).tobytes(),
                                   {"offset": 0, "bytes_per_row": n, "rows_per_image": n}, (n, n, 1))
    return texture
