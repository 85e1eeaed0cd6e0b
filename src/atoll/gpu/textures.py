"""Texture formats atoll uses, and readback of a texture into a numpy array."""

from __future__ import annotations

from pathlib import Path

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


def texel_bytes(fmt: str) -> int:
    """Bytes per texel (depth-stencil formats as the driver stores them, padded to 4 or 8)."""
    if fmt in READABLE:
        dtype, channels = READABLE[fmt]
        return np.dtype(dtype).itemsize * channels
    return 8 if fmt == "depth32float-stencil8" else 4


def is_depth(fmt: str) -> bool:
    return fmt in DEPTH_FORMATS


def readable(fmt: str) -> bool:
    return fmt in READABLE


_depth_copy: dict = {}
_DEPTH_ASPECT = {"depth32float-stencil8": "depth32float", "depth24plus-stencil8": "depth24plus"}


def read_depth(device, texture, layer: int = 0) -> np.ndarray:
    """The depth aspect of a depth(-stencil) texture (one array layer) as (H, W, 1) float32,
    through a compute copy."""
    import wgpu

    from .wgsl import compile_wgsl

    key = id(device)
    if key not in _depth_copy or _depth_copy[key][0] is not device:  # an id can outlive its (lost) device
        module = compile_wgsl(device, Path(__file__).with_name("depth_copy.wgsl"), label="depth-readback")
        _depth_copy[key] = (device, device.create_compute_pipeline(layout="auto",
                                                                   compute={"module": module, "entry_point": "main"}))
    pipe = _depth_copy[key][1]
    w, h = texture.size[0], texture.size[1]
    tmp = device.create_texture(size=(w, h, 1), format="r32float",
                                usage=wgpu.TextureUsage.STORAGE_BINDING | wgpu.TextureUsage.COPY_SRC)
    bind = device.create_bind_group(layout=pipe.get_bind_group_layout(0), entries=[
        {"binding": 0, "resource": texture.create_view(format=_DEPTH_ASPECT.get(str(texture.format), str(texture.format)),
                                                       aspect="depth-only", dimension="2d",
                                                       base_array_layer=layer, array_layer_count=1)},
        {"binding": 1, "resource": tmp.create_view()}])
    enc = device.create_command_encoder(label="depth-readback")
    cp = enc.begin_compute_pass()
    cp.set_pipeline(pipe)
    cp.set_bind_group(0, bind)
    cp.dispatch_workgroups((w + 7) // 8, (h + 7) // 8)
    cp.end()
    device.queue.submit([enc.finish()])
    out = read_texture(device, tmp)
    tmp.destroy()
    return out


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


def channel_count(fmt: str) -> int:
    """Channels of a texture format: rgba16float 4, rg32float 2, rgb10a2unorm 4, rg11b10ufloat 3,
    depth and stencil formats 1."""
    if is_depth(fmt) or fmt.startswith("stencil"):
        return 1
    core = fmt.split("-")[0]
    for suffix in ("unorm", "snorm", "uint", "sint", "ufloat", "float"):
        if core.endswith(suffix):
            core = core[: -len(suffix)]
            break
    return max(1, sum(core.count(c) for c in "rgba"))
