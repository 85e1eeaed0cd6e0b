"""Texture formats atoll uses, and readback of a texture into a numpy array."""

from __future__ import annotations

import numpy as np

# format -> (numpy dtype, channels); depth-stencil formats are absent: wgpu-py 0.32 cannot copy
# a single aspect out of a combined depth-stencil texture.
READABLE = {
    "r8unorm": (np.uint8, 1),
    "rg8unorm": (np.uint8, 2),
    "rgba8unorm": (np.uint8, 4),
    "rgba8unorm-srgb": (np.uint8, 4),
    "r16float": (np.float16, 1),
    "rg16float": (np.float16, 2),
    "rgba16float": (np.float16, 4),
    "r32float": (np.float32, 1),
    "rg32float": (np.float32, 2),
    "rgba32float": (np.float32, 4),
}

DEPTH_FORMATS = ("depth24plus-stencil8", "depth32float-stencil8", "depth32float", "depth24plus", "depth16unorm")


def is_depth(fmt: str) -> bool:
    return fmt in DEPTH_FORMATS


def readable(fmt: str) -> bool:
    return fmt in READABLE


def read_texture(device, texture, layer: int = 0) -> np.ndarray:
    """Copy a 2D texture (or one array layer) back as an (H, W, C) array of its own dtype."""
    fmt = str(texture.format)
    if fmt not in READABLE:
        raise ValueError(f"cannot read back a {fmt} texture")
    dtype, channels = READABLE[fmt]
    w, h = texture.size[0], texture.size[1]
    texel = np.dtype(dtype).itemsize * channels
    data = device.queue.read_texture(
        {"texture": texture, "mip_level": 0, "origin": (0, 0, layer)},
        {"offset": 0, "bytes_per_row": w * texel, "rows_per_image": h},
        (w, h, 1),
    )
    return np.frombuffer(data, dtype=dtype).reshape(h, w, channels).copy()
