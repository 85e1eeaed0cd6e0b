"""The viewer's screen pass: any resource of the frame graph drawn into the window, and the probe
that reads the raw value under the cursor.

Every texture kind the graph holds (float, depth, depth-stencil, uint, 2D or array) gets its own
small pipeline from display.wgsl, chosen by defines; the bind groups are cached per texture object,
so a re-allocated graph (new size, effect switched) rebinds by itself. Values are fetched with
textureLoad (nearest texel, unfilterable formats included): the inspector shows what is stored.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import wgpu

from ..gpu.textures import is_depth
from ..gpu.wgsl import compile_wgsl

WGSL = Path(__file__).with_name("display.wgsl")
_DEPTH_VIEW = {"depth32float-stencil8": "depth32float", "depth24plus-stencil8": "depth24plus"}
MODES = {"linear": 0, "hdr": 1, "depth": 2}


def texture_kind(fmt: str) -> str:
    if is_depth(fmt):
        return "depth"
    if "uint" in fmt or fmt.startswith("stencil"):
        return "uint"
    if "sint" in fmt:
        return "sint"
    return "float"


_DEFINES = {
    ("float", False): ("texture_2d<f32>", "textureLoad(src, p, 0)"),
    ("float", True): ("texture_2d_array<f32>", "textureLoad(src, p, v.layer, 0)"),
    ("depth", False): ("texture_depth_2d", "vec4f(textureLoad(src, p, 0))"),
    ("depth", True): ("texture_depth_2d_array", "vec4f(textureLoad(src, p, v.layer, 0))"),
    ("uint", False): ("texture_2d<u32>", "vec4f(textureLoad(src, p, 0))"),
    ("uint", True): ("texture_2d_array<u32>", "vec4f(textureLoad(src, p, v.layer, 0))"),
    ("sint", False): ("texture_2d<i32>", "vec4f(textureLoad(src, p, 0))"),
    ("sint", True): ("texture_2d_array<i32>", "vec4f(textureLoad(src, p, v.layer, 0))"),
}
_SAMPLE = {"float": "unfilterable-float", "depth": "depth", "uint": "uint", "sint": "sint"}


@dataclass
class View:
    """What the screen shows: a resource, one channel or RGB, a value range, a display mode."""

    resource: str = "ldr_color"
    channel: int = -1          # -1 = RGB
    layer: int = 0
    mode: str = "linear"
    lo: float = 0.0
    hi: float = 1.0


def fit_rect(tex_w: int, tex_h: int, win_w: int, win_h: int) -> tuple[float, float, float, float]:
    """The largest rectangle of the texture's aspect centred in the window (letterbox)."""
    s = min(win_w / tex_w, win_h / tex_h)
    w, h = tex_w * s, tex_h * s
    return (win_w - w) / 2, (win_h - h) / 2, w, h


class Display:
    def __init__(self, device, target_format: str):
        self.device = device
        self.target_format = target_format
        self.uniform = device.create_buffer(label="viewer-view", size=48,
                                            usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST)
        self.probe_buf = device.create_buffer(label="viewer-probe", size=16,
                                              usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC)
        self._pipes: dict = {}
        self._binds: dict = {}

    def _pipelines(self, kind: str, array: bool):
        key = (kind, array)
        if key not in self._pipes:
            tex, load = _DEFINES[key]
            module = compile_wgsl(self.device, WGSL, label="viewer-display", defines={"TEX": tex, "LOAD": load})
            tex_entry = {"binding": 1, "visibility": wgpu.ShaderStage.FRAGMENT | wgpu.ShaderStage.COMPUTE,
                         "texture": {"sample_type": _SAMPLE[kind], "view_dimension": "2d-array" if array else "2d"}}
            uni = {"binding": 0, "visibility": wgpu.ShaderStage.FRAGMENT | wgpu.ShaderStage.COMPUTE,
                   "buffer": {"type": "uniform"}}
            out = {"binding": 2, "visibility": wgpu.ShaderStage.COMPUTE, "buffer": {"type": "storage"}}
            fs_layout = self.device.create_bind_group_layout(entries=[uni, tex_entry])
            cs_layout = self.device.create_bind_group_layout(entries=[uni, tex_entry, out])
            draw = self.device.create_render_pipeline(
                label="viewer-display", layout=self.device.create_pipeline_layout(bind_group_layouts=[fs_layout]),
                vertex={"module": module, "entry_point": "vs_main"},
                primitive={"topology": "triangle-list"},
                fragment={"module": module, "entry_point": "fs_main", "targets": [{"format": self.target_format}]})
            probe = self.device.create_compute_pipeline(
                label="viewer-probe", layout=self.device.create_pipeline_layout(bind_group_layouts=[cs_layout]),
                compute={"module": module, "entry_point": "probe_main"})
            self._pipes[key] = (draw, probe, fs_layout, cs_layout)
        return self._pipes[key]

    def _bind(self, texture, fmt: str):
        hit = self._binds.get(id(texture))
        if hit and hit[0] is texture:
            return hit[1:]
        kind = texture_kind(fmt)
        array = texture.size[2] > 1
        draw, probe, fs_layout, cs_layout = self._pipelines(kind, array)
        desc = {"dimension": "2d-array" if array else "2d"}
        if kind == "depth":
            desc.update(aspect="depth-only", format=_DEPTH_VIEW.get(fmt, fmt))
        view = texture.create_view(**desc)
        fs = self.device.create_bind_group(layout=fs_layout, entries=[
            {"binding": 0, "resource": {"buffer": self.uniform}}, {"binding": 1, "resource": view}])
        cs = self.device.create_bind_group(layout=cs_layout, entries=[
            {"binding": 0, "resource": {"buffer": self.uniform}}, {"binding": 1, "resource": view},
            {"binding": 2, "resource": {"buffer": self.probe_buf}}])
        if len(self._binds) > 64:  # textures of old allocations: let them go
            self._binds.clear()
        self._binds[id(texture)] = (texture, draw, probe, fs, cs)
        return draw, probe, fs, cs

    def encode(self, encoder, target_view, texture, fmt: str, view: View, rect, probe_at=None) -> None:
        """Draw `texture` into `target_view` within rect; with probe_at=(x, y) texel, also copy the
        raw value there into the probe buffer (read it with read_probe() after submit)."""
        draw, probe, fs, cs = self._bind(texture, fmt)
        px, py = probe_at or (0, 0)
        layer = min(max(view.layer, 0), texture.size[2] - 1)
        self.device.queue.write_buffer(self.uniform, 0, struct.pack(
            "<4f2fIiiiii", *rect, view.lo, view.hi, MODES[view.mode], view.channel, layer, px, py, 0))
        rp = encoder.begin_render_pass(label="viewer-display", color_attachments=[
            {"view": target_view, "clear_value": (0, 0, 0, 1), "load_op": "clear", "store_op": "store"}])
        rp.set_pipeline(draw)
        rp.set_bind_group(0, fs)
        rp.draw(3)
        rp.end()
        if probe_at is not None:
            cp = encoder.begin_compute_pass(label="viewer-probe")
            cp.set_pipeline(probe)
            cp.set_bind_group(0, cs)
            cp.dispatch_workgroups(1)
            cp.end()

    def read_probe(self) -> np.ndarray:
        return np.frombuffer(self.device.queue.read_buffer(self.probe_buf), np.float32).copy()


def auto_range(data: np.ndarray, fmt: str, display: str, channel: int) -> tuple[str, float, float]:
    """A display mode and value range for a resource, from its contents (like images.viewable):
    depth buffers stretch to their farthest non-sky value, colour HDR is tone-mapped, the rest
    maps min..max (or 0..1 when it lies within)."""
    raw = np.asarray(data)
    a = raw.astype(np.float64) / (255.0 if raw.dtype == np.uint8 and texture_kind(fmt) == "float" else 1.0)
    if display == "depth":
        x = a[..., 0]
        near = x[x < 1.0]
        return "depth", 0.0, float(near.max()) if near.size else 1.0
    if display == "unit":
        return "linear", 0.0, 1.0
    chans = a.shape[-1]
    if channel < 0 and chans >= 3 and ("16float" in fmt or "32float" in fmt):
        return "hdr", 0.0, 1.0
    x = a[..., channel] if 0 <= channel < chans else a[..., : min(chans, 3)]
    x = x[np.isfinite(x)]
    if not x.size:
        return "linear", 0.0, 1.0
    lo, hi = float(x.min()), float(x.max())
    if lo >= 0.0 and hi <= 1.0:
        return "linear", 0.0, 1.0
    return "linear", lo, hi if hi > lo else lo + 1.0
