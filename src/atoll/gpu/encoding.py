"""Beginning render and compute passes without rebuilding their descriptors every frame.

wgpu-py builds a pass's C descriptor (attachments, clear values, timestamp writes, label) from
the Python dicts at every begin_*_pass: ~40 us of Python a render pass on a 2-core machine,
~1.5 ms a frame over the frame's passes. The same dicts come back frame after frame (the views
are cached per texture, the timestamp indices follow the pass order), so the descriptor that
wgpu-py built the first time is kept, keyed by the dicts' contents (the views and query sets by
identity, held by the key so their handles stay valid), and handed to wgpu-native directly
afterwards. The first begin with a key goes through wgpu-py's own begin_*_pass (its checks,
its struct building), whose descriptor is taken on its way to the library call.

This leans on wgpu-py's backend internals (wgpu 0.32: `_api.libf`, the encoder classes'
constructor); where they are not there, every pass goes the public way."""

from __future__ import annotations

try:
    from wgpu.backends.wgpu_native import _api
    _FAST = all(hasattr(_api, n) for n in ("libf", "GPURenderPassEncoder", "GPUComputePassEncoder")) and all(
        hasattr(_api.libf, n) for n in ("wgpuCommandEncoderBeginRenderPass", "wgpuCommandEncoderBeginComputePass"))
except ImportError:  # another backend or layout: the public path only
    _api, _FAST = None, False

if _FAST:
    _ffi = getattr(_api, "ffi", None)
    _FAST = _ffi is not None

MAX_KEPT = 1024   # descriptors per context (ring slots x the passes' timestamp offsets); past that all go


def _key(desc: dict) -> tuple:
    """The descriptor's key: one level of items per attachment (the common case: views, ops,
    tuples of clear values); anything unhashable deeper goes through _freeze."""
    try:
        out = []
        for k, v in desc.items():
            if k == "color_attachments":
                v = tuple(tuple(a.items()) for a in v)
            elif isinstance(v, dict):
                v = tuple(v.items())
            out.append((k, v))
        key = tuple(out)
        hash(key)
        return key
    except TypeError:   # a list among the values (a clear value)
        return _freeze(desc)


def _freeze(value):
    """A hashable key of a descriptor's dicts and lists (GPU objects by identity)."""
    if isinstance(value, dict):
        return tuple((k, _freeze(v)) for k, v in value.items())
    if isinstance(value, (list, tuple)):
        return tuple(_freeze(v) for v in value)
    return value


class _Take:
    """Stands in for one library entry point during one call: passes it through, keeps the
    descriptor of the call on our encoder (another thread's pass meanwhile is only passed on)."""

    def __init__(self, real, encoder):
        self.real, self.encoder, self.struct = real, encoder, None

    def __call__(self, encoder, struct):
        if encoder == self.encoder:
            self.struct = struct
        return self.real(encoder, struct)


class PassDescriptors:
    """Kept descriptors of one frame context (graph/context.py render_pass, compute_pass)."""

    def __init__(self):
        self._kept: dict = {}

    def clear(self) -> None:
        """Drop every descriptor (a new allocation: the old views are gone)."""
        self._kept.clear()

    def __len__(self) -> int:
        return len(self._kept)

    def copy_texture(self, encoder, src, dst, size) -> None:
        """encoder.copy_texture_to_texture of whole textures (mip 0, origin 0) with the C structs
        wgpu-py builds (~20 us a call) kept per (source, destination, size)."""
        if not _FAST:
            return encoder.copy_texture_to_texture({"texture": src}, {"texture": dst}, size)
        key = ("copy", src, dst, tuple(size))   # the textures held: their handles stay valid
        entry = self._kept.get(key)
        if entry is None:
            s, d = _ffi.new("WGPUTexelCopyTextureInfo *"), _ffi.new("WGPUTexelCopyTextureInfo *")
            s.texture, d.texture = src._internal, dst._internal
            e = _ffi.new("WGPUExtent3D *")
            e.width, e.height, e.depthOrArrayLayers = (int(x) for x in key[3])
            if len(self._kept) >= MAX_KEPT:
                self._kept.clear()
            entry = self._kept[key] = (s, d, e)
        _api.libf.wgpuCommandEncoderCopyTextureToTexture(encoder._internal, *entry)

    def render(self, encoder, desc: dict):
        return self._begin(encoder, desc, "render")

    def compute(self, encoder, desc: dict):
        return self._begin(encoder, desc, "compute")

    def _begin(self, encoder, desc: dict, kind: str):
        public = encoder.begin_render_pass if kind == "render" else encoder.begin_compute_pass
        if not _FAST:
            return public(**desc)
        key = (kind, _key(desc))
        entry = self._kept.get(key)
        libf = _api.libf
        name = "wgpuCommandEncoderBeginRenderPass" if kind == "render" else "wgpuCommandEncoderBeginComputePass"
        cls = _api.GPURenderPassEncoder if kind == "render" else _api.GPUComputePassEncoder
        if entry is not None:
            raw = getattr(libf, name)(encoder._internal, entry)
            return cls(desc.get("label", ""), raw, encoder._device)
        take = _Take(getattr(libf, name), encoder._internal)
        setattr(libf, name, take)
        try:
            out = public(**desc)
        finally:
            setattr(libf, name, take.real)
        if take.struct is not None:
            if len(self._kept) >= MAX_KEPT:
                self._kept.clear()
            self._kept[key] = take.struct
        return out
