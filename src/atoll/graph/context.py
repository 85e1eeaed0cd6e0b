"""What a pass sees, in three parts:

- FrameInputs: this frame's inputs (scene, camera, settings, pass settings, preset, drawables);
- GpuCache: what lives as long as the device (pipelines, shader modules, samplers, buffers),
  shared by every graph built on it;
- FrameContext: the graph's own state for the frame being encoded (textures, object resources,
  the pass being encoded, counters, timer), with the helpers passes call.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import wgpu

from ..gpu.encoding import PassDescriptors
from ..gpu.wgsl import compile_wgsl, wgsl_files

# The cache holds ~150 objects for one frame; keys that carry a size (font atlas, ocean grid,
# uniform lengths) add entries as a window is resized. Past this many, the least recently used
# entries go (a pass that still holds one keeps it alive; the next setup() rebuilds it).
MAX_CACHED = 512


def unchanged(kept: tuple | None, now: tuple) -> bool:
    """Whether the objects a cached bind group (or upload) was made from are still the same ones.
    By identity, holding them: an id() key can come back for a new object once the old one is
    freed, and a bind group over a destroyed texture aborts the queue submit."""
    return kept is not None and len(kept) == len(now) and all(a is b for a, b in zip(kept, now))


@dataclass
class FrameInputs:
    """What the frame is of: set by the renderer (api.py) before each frame."""

    scene: object = None             # scene.scene.Scene (CPU data)
    camera: object = None            # scene.camera.Camera of this frame
    settings: object = None          # api.Settings
    params: dict = field(default_factory=dict)   # pass -> {setting: value} in force
    preset: object = None            # frame/presets.Preset in force
    terrain_lod_m: float = 96.0      # full-detail terrain distance (the preset's)
    drawables: object = None         # draw.Drawables: the terrain, the objects and this frame's camera view


class GpuCache:
    """Device-lifetime objects, built once and looked up by key (LRU, bounded), each remembered
    with the pass that built it so a shader hot reload can drop exactly that pass's objects."""

    def __init__(self, gpu):
        self.gpu = gpu
        self.device = gpu.device
        self._items: dict = {}
        self._owners: dict = {}
        self.shader_files: dict[str, set] = {}   # pass -> WGSL files its shaders came from (hot reload)

    def __len__(self) -> int:
        return len(self._items)

    def get(self, key, factory, owner: str = ""):
        if key in self._items:
            value = self._items.pop(key)   # re-insert: dicts keep insertion order, oldest first
            self._items[key] = value
            return value
        value = self._items[key] = factory()
        self._owners[key] = owner
        while len(self._items) > MAX_CACHED:
            oldest = next(iter(self._items))
            del self._items[oldest]
            self._owners.pop(oldest, None)
        return value

    def forget(self, owner: str) -> dict:
        """Drop the objects `owner` built (its next setup() builds them anew); returns them for
        restore(). Other passes' entries are untouched."""
        keys = [k for k, o in self._owners.items() if o == owner]
        dropped = {k: self._items.pop(k) for k in keys}
        for k in keys:
            del self._owners[k]
        return dropped

    def restore(self, dropped: dict, owner: str) -> None:
        """Put back what forget() returned (the last good pipelines after a failed rebuild)."""
        self.forget(owner)
        self._items.update(dropped)
        self._owners.update(dict.fromkeys(dropped, owner))

    def sampler(self, decl):
        """One sampler per declaration's values (graph/declare.py Sampler)."""
        u, v = decl.address
        key = ("sampler", decl.filter, u, v, decl.compare, decl.mipmap)
        extra = {"compare": decl.compare} if decl.compare else {}
        return self.get(key, lambda: self.device.create_sampler(
            mag_filter=decl.filter, min_filter=decl.filter, mipmap_filter=decl.mipmap, address_mode_u=u,
            address_mode_v=v, **extra))


@dataclass
class FrameContext:
    gpu: object                      # gpu.device.Gpu
    cache: GpuCache = None
    inputs: FrameInputs = field(default_factory=FrameInputs)
    frame_buffer: object = None      # the Frame uniform buffer (shaders/frame.wgsl)
    width: int = 0
    height: int = 0
    textures: dict = field(default_factory=dict)   # name -> GPUTexture
    formats: dict = field(default_factory=dict)    # name -> format string
    objects: dict = field(default_factory=dict)    # name -> object resource (graph/declare.py Obj)
    timer: object = None             # gpu.timing.GpuTimer or None
    current: str = ""                # the pass being encoded
    frame: int = 0                   # frames encoded (graph.run counts them)
    draws: dict = field(default_factory=dict)      # pass -> draw calls this frame
    triangles: dict = field(default_factory=dict)  # pass -> triangles this frame
    last_gpu_ms: dict = field(default_factory=dict)
    graph: object = None             # the FrameGraph running this context
    _uploaded: dict = field(default_factory=dict)  # pass -> settings bytes last written
    _settings_values: dict = field(default_factory=dict)   # pass -> (its settings buffer, the values in it)
    _written: dict = field(default_factory=dict)   # (pass, buffer, offset) -> (buffer, bytes last written)
    _views: dict = field(default_factory=dict)     # (texture name, layer) -> (texture, its view)
    _buffers: dict = field(default_factory=dict)   # (pass, buffer) -> GPUBuffer
    _neutral_inputs: dict = field(default_factory=dict)
    pass_descriptors: PassDescriptors = field(default_factory=PassDescriptors)   # kept pass descriptors (gpu/encoding.py)

    def __post_init__(self):
        if self.cache is None:
            self.cache = GpuCache(self.gpu)

    @property
    def device(self):
        return self.gpu.device

    # -- resources -------------------------------------------------------------------------------

    def view(self, name: str, layer: int | None = None):
        """All of the texture (a layered one as 2d-array), or one array layer as a 2D view; made
        once per texture (kept while the texture is the same object)."""
        t = self.textures[name]
        kept = self._views.get((name, layer))
        if kept is not None and kept[0] is t:
            return kept[1]
        if layer is not None:
            v = t.create_view(dimension="2d", base_array_layer=layer, array_layer_count=1)
        elif t.size[2] > 1:
            v = t.create_view(dimension="2d-array")
        else:
            v = t.create_view()
        self._views[(name, layer)] = (t, v)
        return v

    def size_of(self, name: str) -> tuple[int, int]:
        t = self.textures[name]
        return t.size[0], t.size[1]

    def put(self, name: str, obj) -> None:
        """An object resource of this frame (the writer's declared Obj output)."""
        self.objects[name] = obj

    def get(self, name: str):
        """An object resource the current pass reads; None for an optional read (Input(name,
        optional=True)) that no pass of this frame writes."""
        if name not in self.objects and self.graph is not None:
            p = next((q for q in self.graph.passes if q.name == self.current), None)
            if p is not None and name in p.optional_reads:
                return None
        return self.objects[name]

    def texture_of(self, p, name: str):
        """The texture a pass's use of `name` binds (a copy source, a neutral stand-in)."""
        t = self.textures.get(name)
        if t is not None and not name.endswith("_before"):   # the common case, first
            return t
        if name.endswith("_before") and name[: -len("_before")] in p.copied:
            return self.graph.copy_texture(self, name[: -len("_before")])
        if name in self.textures:
            return self.textures[name]
        image = next((i for i in p.images if i.name == name), None)
        if image is not None:
            if image.texture:
                return self.cache.get(("image", p.name, name), lambda: image.texture(p, self), p.name)
            if image.key is None:
                return self.cache.get(("image", p.name, name), lambda: self._upload(p, image, image.make(p)), p.name)
            k = image.key(p, self)
            return self.cache.get(("image", p.name, name, k), lambda: self._upload(p, image, image.make(p, k)), p.name)
        return self._neutral_input(p.optional_reads[name])

    def _upload(self, p, image, data):
        data = np.ascontiguousarray(data)
        if data.ndim == 3:
            data = data[None]
        layers, h, w, c = data.shape
        tex = self.device.create_texture(label=f"{p.name}:{image.name}", size=(w, h, layers), format=image.format,
                                         usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST)
        self.device.queue.write_texture({"texture": tex, "mip_level": 0, "origin": (0, 0, 0)}, data.tobytes(),
                                        {"offset": 0, "bytes_per_row": w * c * data.itemsize, "rows_per_image": h},
                                        (w, h, layers))
        return tex

    def texture_format(self, p, name: str) -> str:
        image = next((i for i in p.images if i.name == name), None)
        if image is not None:
            return image.format or self.texture_of(p, name).format
        if name.endswith("_before") and name[: -len("_before")] in p.copied:
            name = name[: -len("_before")]
        if name in self.formats:
            return self.formats[name]
        return p.optional_reads[name].format

    def texture_layers(self, p, name: str) -> int:
        image = next((i for i in p.images if i.name == name), None)
        if image is not None:
            return self.texture_of(p, name).size[2]
        if name.endswith("_before"):
            name = name[: -len("_before")]
        return self.textures[name].size[2] if name in self.textures else 1

    def _neutral_input(self, inp):
        key = (inp.format, tuple(inp.neutral))
        if key not in self._neutral_inputs:
            from ..gpu.textures import READABLE

            dtype, channels = READABLE[inp.format]
            value = np.asarray(inp.neutral[:channels], np.float64)
            if np.dtype(dtype) == np.uint8:
                value = np.round(value * 255)
            data = value.astype(dtype).tobytes()
            tex = self.device.create_texture(label=f"neutral-{inp.name}", size=(1, 1, 1), format=inp.format,
                                             usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST)
            self.device.queue.write_texture({"texture": tex}, data, {"bytes_per_row": len(data)}, (1, 1, 1))
            self._neutral_inputs[key] = tex
        return self._neutral_inputs[key]

    # -- the pass's declared programs, buffers, samplers, settings -------------------------------

    def program(self, p, name: str):
        """The pass's program `name`, built at setup (graph/bindings.py BoundProgram)."""
        return self.graph.programs[(p.name, name)]

    def sampler(self, decl):
        return self.cache.sampler(decl)

    def pass_buffer(self, p, name: str, size: int | None = None):
        key = (p.name, name)
        buf = self._buffers.get(key)
        if buf is None or (size is not None and size > buf.size):
            decl = p.buffer_decl(name)
            usage = {"uniform": wgpu.BufferUsage.UNIFORM, "vertex": wgpu.BufferUsage.VERTEX}.get(
                decl.kind, wgpu.BufferUsage.STORAGE)
            usage |= wgpu.BufferUsage.COPY_DST | decl.usage
            if decl.data is not None and size is None:
                data = decl.data(p, self)
                buf = self.device.create_buffer_with_data(label=f"{p.name}:{name}", data=data, usage=usage)
            else:
                buf = self.device.create_buffer(label=f"{p.name}:{name}", size=max(decl.size, size or 0), usage=usage)
            self._buffers[key] = buf
        return buf

    def write_buffer(self, p, name: str, data: bytes, offset: int = 0) -> None:
        """Write into a declared buffer; one written past its size grows (a storage table whose
        length follows the scene), and the bind groups over it are rebuilt. Bytes the buffer
        already holds from an earlier write are not uploaded again (not for storage_rw buffers,
        which the GPU itself changes)."""
        buf = self.pass_buffer(p, name, offset + len(data))
        if p.buffer_decl(name).kind == "storage_rw":
            self.device.queue.write_buffer(buf, offset, data)
            return
        key = (p.name, name, offset)
        kept = self._written.get(key)
        if kept is not None and kept[0] is buf and kept[1] == data:
            return
        self.device.queue.write_buffer(buf, offset, data)
        self._written[key] = (buf, bytes(data))

    def settings_buffer(self, p):
        """The pass's Settings uniform; rewritten only when the values change."""
        from .settings import pack

        name = p.name
        key = (name, "settings")
        values = self.inputs.params.get(name, {})
        buf = self._buffers.get(key)
        kept = self._settings_values.get(name)
        if buf is not None and kept is not None and kept[0] is buf and kept[1] == values:
            return buf   # the values last written (equal values pack to equal bytes): no packing
        data = pack(values)
        if buf is None or buf.size != len(data):
            buf = self.device.create_buffer(label=f"{name}-settings", size=len(data),
                                            usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST)
            self._buffers[key] = buf
            self._uploaded.pop(name, None)
        if self._uploaded.get(name) != data:
            self.device.queue.write_buffer(buf, 0, data)
            self._uploaded[name] = data
        self._settings_values[name] = (buf, dict(values))
        return buf

    # -- caching and shaders ---------------------------------------------------------------------

    def pipeline(self, key, factory):
        """Cache pipelines (and other immutable objects) across graph re-allocations."""
        return self.cache.get(key, factory, self.current)

    def watch(self, files) -> None:
        if self.current:  # which files feed this pass (includes too), for the viewer's hot reload
            self.cache.shader_files.setdefault(self.current, set()).update(files)

    def shader(self, pass_file: str, wgsl: str, defines: dict | None = None):
        """Compile `wgsl` from beside the module `pass_file`, cached, errors naming the pass."""
        path = Path(pass_file).resolve().parent / wgsl
        key = ("shader", str(path), tuple(sorted((defines or {}).items())))
        module = self.pipeline(key, lambda: compile_wgsl(self.device, path, label=self.current or wgsl,
                                                         defines=defines))
        self.watch(wgsl_files(path))
        return module

    def param(self, key: str, pass_name: str | None = None):
        return self.inputs.params[pass_name or self.current][key]

    # -- encoding --------------------------------------------------------------------------------

    def render_pass(self, encoder, **desc):
        tw = self.timer.writes(self.current) if self.timer else None
        if tw:
            desc["timestamp_writes"] = tw
        desc["label"] = self.current
        return self.pass_descriptors.render(encoder, desc)

    def compute_pass(self, encoder):
        tw = self.timer.writes(self.current) if self.timer else None
        return self.pass_descriptors.compute(encoder, {"label": self.current, **({"timestamp_writes": tw} if tw else {})})

    def count(self, draws: int = 1, triangles: int = 0) -> None:
        self.draws[self.current] = self.draws.get(self.current, 0) + draws
        self.triangles[self.current] = self.triangles.get(self.current, 0) + triangles

    @staticmethod
    def groups(width: int, height: int, size: int = 8) -> tuple[int, int, int]:
        return (width + size - 1) // size, (height + size - 1) // size, 1
