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
    _lib, _ffi = getattr(_api, "lib", None), getattr(_api, "ffi", None)
    _FAST = _lib is not None and _ffi is not None


def _lean(base, prefix: str):
    """A subclass of wgpu-py's pass encoder whose commands call wgpu-native without wgpu-py's
    per-call error capture (~1 us each, ~250 calls a frame): wgpu-native reports errors in a
    pass's commands only at the encoder's finish() (measured: a bind group index out of range,
    a dispatch without a pipeline, stray dynamic offsets), which still goes through the capture
    and raises as before. end() also keeps it. set_bind_group without offsets skips building
    an empty C array."""
    set_bg = getattr(_lib, f"wgpu{prefix}SetBindGroup")
    null = _ffi.NULL
    attrs = {"_set_bind_group_function": set_bg}
    if prefix == "RenderPassEncoder":
        for name in ("SetPipeline", "SetIndexBuffer", "SetVertexBuffer", "Draw", "DrawIndexed"):
            attr = "_" + "".join("_" + c.lower() if c.isupper() else c for c in name).lstrip("_") + "_function"
            attrs[attr] = getattr(_lib, f"wgpu{prefix}{name}")
        mdi, bundles = _lib.wgpuRenderPassEncoderMultiDrawIndexedIndirect, _lib.wgpuRenderPassEncoderExecuteBundles

        def _multi_draw_indexed_indirect(self, buffer, offset, count):
            mdi(self._internal, buffer._internal, int(offset), int(count))

        def execute_bundles(self, bundles_):
            ids = [b._internal for b in bundles_]
            bundles(self._internal, len(ids), _ffi.new("WGPURenderBundle[]", ids) if ids else null)

        attrs.update(_multi_draw_indexed_indirect=_multi_draw_indexed_indirect, execute_bundles=execute_bundles)
    else:
        set_pipe, dispatch = _lib.wgpuComputePassEncoderSetPipeline, _lib.wgpuComputePassEncoderDispatchWorkgroups

        def set_pipeline(self, pipeline):
            set_pipe(self._internal, pipeline._internal)

        def dispatch_workgroups(self, x, y=1, z=1):
            dispatch(self._internal, x, y, z)

        attrs.update(set_pipeline=set_pipeline, dispatch_workgroups=dispatch_workgroups)

    def set_bind_group(self, index, bind_group, dynamic_offsets_data=(), *rest, **kw):
        if rest or kw:   # the ranged form: wgpu-py's own
            return base.set_bind_group(self, index, bind_group, dynamic_offsets_data, *rest, **kw)
        if dynamic_offsets_data:
            offsets = list(dynamic_offsets_data)
            set_bg(self._internal, index, bind_group._internal, len(offsets), _ffi.new("uint32_t []", offsets))
        else:
            set_bg(self._internal, index, bind_group._internal, 0, null)

    attrs["set_bind_group"] = set_bind_group
    return type(f"Lean{base.__name__}", (base,), attrs)


if _FAST:
    try:
        _LEAN = {"render": _lean(_api.GPURenderPassEncoder, "RenderPassEncoder"),
                 "compute": _lean(_api.GPUComputePassEncoder, "ComputePassEncoder")}
    except AttributeError:   # another wgpu-native layout: wgpu-py's own classes
        _LEAN = {"render": _api.GPURenderPassEncoder, "compute": _api.GPUComputePassEncoder}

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
        cls = _LEAN[kind]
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
