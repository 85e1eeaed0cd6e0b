"""Crafted inputs for pass tests: a pass that creates named resources from numpy arrays.

    graph = FrameGraph([Feed({"linear_depth": (depth, "r32float")}), SsaoPass()])

puts `depth` into `linear_depth` before the SSAO pass runs, so a pass can be tested on a synthetic
depth buffer with the frame's real allocation, bindings and capture (see api.run_passes).
"""

from __future__ import annotations

import numpy as np

from ..gpu.textures import READABLE
from .pass_base import Pass, Tex


class Feed(Pass):
    name = "feed"
    purpose = "crafted input resources (tests)"

    def __init__(self, arrays: dict[str, tuple[np.ndarray, str]], scale: dict[str, float] | None = None):
        self.arrays = {}
        creates = []
        for name, (array, fmt) in arrays.items():
            dtype, channels = READABLE[fmt]
            a = np.asarray(array)
            if a.ndim == 2:
                a = a[..., None]
            if a.shape[-1] != channels:
                raise ValueError(f"{name}: {fmt} needs {channels} channels, got {a.shape[-1]}")
            self.arrays[name] = np.ascontiguousarray(a.astype(dtype))
            creates.append(Tex(name, fmt, scale=(scale or {}).get(name, 1.0), storage=False))
        self.outputs = tuple(creates)

    def encode(self, ctx, encoder) -> None:
        for name, a in self.arrays.items():
            tex = ctx.textures[name]
            if (tex.size[1], tex.size[0]) != a.shape[:2]:
                raise ValueError(f"{name}: array is {a.shape[1]}x{a.shape[0]}, texture {tex.size[0]}x{tex.size[1]}")
            ctx.device.queue.write_texture(
                {"texture": tex, "mip_level": 0, "origin": (0, 0, 0)}, a.tobytes(),
                {"offset": 0, "bytes_per_row": a.shape[1] * a.itemsize * a.shape[2], "rows_per_image": a.shape[0]},
                (a.shape[1], a.shape[0], 1))
