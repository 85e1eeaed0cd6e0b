"""What a pass sees while it sets up and encodes: device, resources, frame uniforms, scene, stats."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..gpu.wgsl import compile_wgsl, wgsl_files

# The pipeline cache holds ~140 objects for one frame; keys that carry a size (font atlas, ocean
# grid, uniform lengths) add entries as a window is resized. Past this many, the least recently
# used entries go (a pass that still holds one keeps it alive; the next setup() rebuilds it).
MAX_CACHED = 512


def unchanged(kept: tuple | None, now: tuple) -> bool:
    """Whether the objects a cached bind group (or upload) was made from are still the same ones.
    By identity, holding them: an id() key can come back for a new object once the old one is
    freed, and a bind group over a destroyed texture aborts the queue submit."""
    return kept is not None and len(kept) == len(now) and all(a is b for a, b in zip(kept, now))


@dataclass
class FrameContext:
    gpu: object                      # gpu.device.Gpu
    width: int = 0
    height: int = 0
    textures: dict = field(default_factory=dict)   # name -> GPUTexture
    formats: dict = field(default_factory=dict)    # name -> format string
    frame_buffer: object = None      # the Frame uniform buffer (shaders/frame.wgsl)
    scene: object = None             # scene.scene.Scene (CPU data)
    scene_gpu: object = None         # gpu buffers of the scene (api.SceneGpu)
    objects_gpu: object = None       # placed objects on the GPU (gpu/objects.py ObjectsGpu), or None
    terrain_draws: list = field(default_factory=list)  # this frame's (first_index, count) ranges
    settings: object = None
    camera: object = None            # scene.camera.Camera of this frame (CPU side: cascades fit to it)
    timer: object = None             # gpu.timing.GpuTimer or None
    current: str = ""                # the pass being encoded
    draws: dict = field(default_factory=dict)      # pass -> draw calls this frame
    triangles: dict = field(default_factory=dict)  # pass -> triangles this frame
    params: dict = field(default_factory=dict)     # pass -> {parameter: value} in force
    preset: object = None            # frame/presets.Preset in force
    terrain_lod_m: float = 96.0      # full-detail terrain distance (the preset's)
    shader_files: dict = field(default_factory=dict)  # pass -> WGSL files its shaders came from (hot reload)
    _pipelines: dict = field(default_factory=dict)
    _owners: dict = field(default_factory=dict)    # pipeline cache key -> the pass that built it
    _sources: dict = field(default_factory=dict)   # shader cache key -> the files it was read from
    _param_buffers: dict = field(default_factory=dict)

    @property
    def device(self):
        return self.gpu.device

    def view(self, name: str, layer: int | None = None):
        """All of the texture (a layered one as 2d-array), or one array layer as a 2D view."""
        t = self.textures[name]
        if layer is not None:
            return t.create_view(dimension="2d", base_array_layer=layer, array_layer_count=1)
        if t.size[2] > 1:
            return t.create_view(dimension="2d-array")
        return t.create_view()

    def size_of(self, name: str) -> tuple[int, int]:
        t = self.textures[name]
        return t.size[0], t.size[1]

    def pipeline(self, key, factory):
        """Cache pipelines (and other immutable objects) across graph re-allocations (LRU, bounded)."""
        if key in self._pipelines:
            value = self._pipelines.pop(key)  # re-insert: dicts keep insertion order, oldest first
            self._pipelines[key] = value
            return value
        value = self._pipelines[key] = factory()
        self._owners[key] = self.current
        while len(self._pipelines) > MAX_CACHED:
            oldest = next(iter(self._pipelines))
            del self._pipelines[oldest]
            self._owners.pop(oldest, None)
            self._sources.pop(oldest, None)
        return value

    def forget(self, pass_name: str) -> dict:
        """Drop the cached objects `pass_name` built, so its next setup() builds them anew (shader
        hot reload); returns them for restore(). Other passes' cache entries are untouched."""
        keys = [k for k, owner in self._owners.items() if owner == pass_name]
        dropped = {k: self._pipelines.pop(k) for k in keys}
        for k in keys:
            del self._owners[k]
            self._sources.pop(k, None)  # includes may have changed too
        return dropped

    def restore(self, dropped: dict, pass_name: str) -> None:
        """Put back what forget() returned (the last good pipelines after a failed rebuild)."""
        for k in [k for k, owner in self._owners.items() if owner == pass_name]:
            self._pipelines.pop(k)
            del self._owners[k]
        self._pipelines.update(dropped)
        self._owners.update(dict.fromkeys(dropped, pass_name))

    def shader(self, pass_file: str, wgsl: str, defines: dict | None = None):
        """Compile `wgsl` from beside the pass module `pass_file`, cached, errors naming the pass."""
        path = Path(pass_file).resolve().parent / wgsl
        key = ("shader", str(path), tuple(sorted((defines or {}).items())))
        module = self.pipeline(key, lambda: compile_wgsl(self.device, path, label=self.current or wgsl, defines=defines))
        if self.current:  # which files feed this pass (includes too), for the viewer's hot reload
            if key not in self._sources:
                self._sources[key] = wgsl_files(path)
            self.shader_files.setdefault(self.current, set()).update(self._sources[key])
        return module

    def param(self, key: str, pass_name: str | None = None):
        return self.params[pass_name or self.current][key]

    def params_buffer(self, pass_name: str | None = None):
        """A uniform buffer holding the pass's parameters (graph/params.py), refreshed each frame."""
        import wgpu

        from .params import pack

        name = pass_name or self.current
        data = pack(self.params.get(name, {}))
        buf = self._param_buffers.get(name)
        if buf is None or buf.size != len(data):
            buf = self.device.create_buffer(label=f"{name}-params", size=len(data),
                                            usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST)
            self._param_buffers[name] = buf
        self.device.queue.write_buffer(buf, 0, data)
        return buf

    def render_pass(self, encoder, **desc):
        tw = self.timer.writes(self.current) if self.timer else None
        if tw:
            desc["timestamp_writes"] = tw
        return encoder.begin_render_pass(label=self.current, **desc)

    def compute_pass(self, encoder):
        tw = self.timer.writes(self.current) if self.timer else None
        return encoder.begin_compute_pass(label=self.current, **({"timestamp_writes": tw} if tw else {}))

    def count(self, draws: int = 1, triangles: int = 0) -> None:
        self.draws[self.current] = self.draws.get(self.current, 0) + draws
        self.triangles[self.current] = self.triangles.get(self.current, 0) + triangles

    @staticmethod
    def groups(width: int, height: int, size: int = 8) -> tuple[int, int, int]:
        return (width + size - 1) // size, (height + size - 1) // size, 1
