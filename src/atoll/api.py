"""The public Python API: Settings, Renderer, render(), capture(). The CLI and tests use it.

    from atoll.api import Renderer, Settings
    r = Renderer()
    frame = r.render(Settings(width=640, height=360, camera="beach"))
    frame.save("island.png")
    depth = r.capture("linear_depth")        # numpy (H, W, 1) float32
"""

from __future__ import annotations

import functools
import io
import json
import math
import threading
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from .errors import AtollError, DeviceLostError, UsageError
from .frame import presets
from .frame.frame import build_passes
from .frame.uniforms import SIZE as FRAME_UNIFORM_SIZE, pack_frame
from .gpu.device import Gpu, create_gpu, is_device_lost
from .gpu.mesh import SceneGpu, upload_mesh
from .gpu.objects import ObjectsGpu
from .graph import FrameContext, FrameGraph, PassStats
from .graph.params import resolve as resolve_params
from .images import viewable, write_png
from .io_safety import check_interrupt
from .scene.clutter import MAX_CLUTTER, scatter
from .scene.scene import Scene, build_scene
from .scene.scene_file import load as load_scene_file
from .scene.spec import SceneSpec
from .scene.sun import Sun, parse_time

MAX_SIZE = 8192
MAX_SEED = 2**32 - 1


def _whole(v) -> bool:
    return isinstance(v, (int, np.integer)) and not isinstance(v, bool)


def _finite(v) -> bool:
    if isinstance(v, bool) or not isinstance(v, (int, float, np.number)):
        return False
    try:
        return math.isfinite(float(v))
    except OverflowError:  # an int past float's range
        return False


@dataclass
class Settings:
    width: int = 1280
    height: int = 720
    seed: int = 1
    time: str = "17:00"
    latitude: float = 12.0
    day_of_year: int = 172
    camera: str | None = None            # a preset name; default "overview"
    eye: tuple[float, float, float] | None = None
    look_at: tuple[float, float, float] | None = None
    disable: tuple[str, ...] = ()
    exposure: float = 1.0
    seconds: float = 0.0                 # animation time (waves, wind, clouds)
    # Seconds since the previous frame of a sequence, for eye adaptation (passes/luminance): the
    # adapted luminance moves toward this frame's average by 1 - exp(-speed dt). None: a single
    # render, adapted at once to this frame.
    dt: float | None = None
    params: dict = field(default_factory=dict)  # {pass: {parameter: value}} over the passes' defaults
    quality: str | None = None           # frame/presets.py; None: medium on lavapipe, very_high on a GPU
    # Camera effects (passes/motion_blur): last frame's eye (looking at the same point: a pan), or
    # the camera's velocity in m/s over dt (else the motion-blur frame time; same orientation).
    # Sequences (dt set) use the last camera the pass saw.
    camera_from: tuple[float, float, float] | None = None
    camera_velocity: tuple[float, float, float] | None = None
    snow: float = 0.0                    # snow amount 0..10 (shaders/snow.wgsl), frame-wide
    frozen_sea: bool = False             # the sea as ice (shaders/snow.wgsl)
    weapon: bool = False                 # the first-person weapon (passes/weapon), --weapon on|off
    fov: float | None = None             # vertical field of view in degrees (None: the camera's 60)
    clutter: int = 0                     # distinct boulders scattered over the island (scene/clutter.py)
    # The scene (scene/spec.py, read from a scene file by scene/scene_file.py); None: the built-in
    # island with `seed`. Settings.from_scene applies the file's own settings under explicit ones.
    scene: SceneSpec | None = None

    @classmethod
    def from_scene(cls, scene: "str | Path | SceneSpec", assets: "str | Path | None" = None, **overrides) -> "Settings":
        """Settings for a scene file (or spec): its values over the defaults, `overrides` over
        its values; its pass parameters under overrides["params"]. The file's heightmap and glTF
        files must lie in its folder, or in `assets` (--assets DIR)."""
        spec = scene if isinstance(scene, SceneSpec) else load_scene_file(scene, assets)
        params = presets.merge(spec.params_dict(), overrides.pop("params", {}))
        return cls(**{**spec.settings_dict(), **overrides, "params": params, "scene": spec})

    def validate(self, max_size: int = MAX_SIZE) -> None:
        """Refuse absurd settings with one line, before anything is built or allocated."""
        for name in ("width", "height"):
            v = getattr(self, name)
            if not _whole(v) or not 1 <= v <= max_size:
                raise UsageError(f"--{name} {v}: must be a whole number of pixels from 1 to {max_size}")
        if not _whole(self.seed) or not 0 <= self.seed <= MAX_SEED:
            raise UsageError(f"--seed {self.seed}: must be a whole number from 0 to {MAX_SEED}")
        if not _whole(self.day_of_year):
            raise UsageError(f"--day {self.day_of_year}: must be a whole number")
        for name in ("latitude", "exposure", "seconds", "snow"):
            if not _finite(getattr(self, name)):
                raise UsageError(f"--{name} {getattr(self, name)!r}: must be a finite number")
        if abs(self.seconds) > 1e7:
            raise UsageError(f"--seconds {self.seconds}: must be within +-1e7")
        for name in ("eye", "look_at", "camera_from", "camera_velocity"):
            v = getattr(self, name)
            if v is not None and not (isinstance(v, (tuple, list, np.ndarray)) and len(v) == 3
                                      and all(_finite(x) and abs(x) < 1e7 for x in v)):
                raise UsageError(f"--{name.replace('_', '-')} {v!r}: expected three finite numbers (metres) under 1e7")
        if self.eye is not None and self.look_at is not None and np.allclose(self.eye, self.look_at):
            raise UsageError("--eye and --look-at must differ")
        from .scene.scene import PRESET_ABOUT

        cameras = list(PRESET_ABOUT) + [c[0] for c in (self.scene.cameras if self.scene else ()) if c[0] not in PRESET_ABOUT]
        if self.camera is not None and (not isinstance(self.camera, str) or self.camera not in cameras):
            raise UsageError(f"unknown camera {self.camera!r} (presets: {', '.join(cameras)})")
        if not isinstance(self.params, dict):
            raise UsageError(f"params: expected {{pass: {{parameter: number}}}}, got {type(self.params).__name__}")
        if not isinstance(self.disable, (tuple, list, frozenset, set)) or not all(isinstance(n, str) for n in self.disable):
            raise UsageError(f"--disable {self.disable!r}: expected pass names")
        if not -90 <= self.latitude <= 90:
            raise UsageError(f"--latitude {self.latitude}: must be within -90..90")
        if not 1 <= self.day_of_year <= 366:
            raise UsageError(f"--day {self.day_of_year}: must be within 1..366")
        if not 1e-6 <= self.exposure <= 1e4:  # (finite: checked above) the scene file's bounds
            raise UsageError(f"--exposure {self.exposure}: must be within 1e-06..1e4")
        if self.dt is not None and not (_finite(self.dt) and self.dt >= 0):
            raise UsageError(f"dt {self.dt}: must be a non-negative number of seconds (or None)")
        if not _whole(self.clutter) or not 0 <= self.clutter <= MAX_CLUTTER:
            raise UsageError(f"--clutter {self.clutter}: must be a whole number of objects from 0 to {MAX_CLUTTER}")
        if self.fov is not None and not (_finite(self.fov) and 1 <= self.fov <= 170):
            raise UsageError(f"fov {self.fov}: must be within 1..170 degrees")
        if not (0 <= self.snow <= 10):
            raise UsageError(f"--snow {self.snow}: must be within 0..10")
        parse_time(self.time)
        if self.quality is not None:
            presets.get(self.quality)

    def sun(self) -> Sun:
        return Sun(parse_time(self.time), self.latitude, self.day_of_year)


@dataclass
class Frame:
    """One rendered frame: the 8-bit sRGB image and what it took."""

    image: np.ndarray                    # (H, W, 4) uint8, sRGB
    stats: list[PassStats]
    settings: Settings
    camera: object
    scene: Scene
    wall_ms: float
    adapter: dict = field(default_factory=dict)

    def save(self, path: str | Path) -> None:
        write_png(path, self.image[..., :3])

    def totals(self) -> dict:
        gpu = [s.gpu_ms for s in self.stats if s.gpu_ms is not None]
        return {"cpu_ms": sum(s.cpu_ms for s in self.stats), "gpu_ms": sum(gpu) if gpu else None,
                "draw_calls": sum(s.draws for s in self.stats), "triangles": sum(s.triangles for s in self.stats),
                "wall_ms": self.wall_ms}


def _locked(method):
    """One frame at a time: the method holds the renderer's lock (see Renderer)."""
    @functools.wraps(method)
    def run(self, *a, **kw):
        with self._lock:
            out = method(self, *a, **kw)
        check_interrupt()   # a SIGINT/SIGTERM that came while wgpu ran (io_safety) ends the command here
        return out
    return run


class Renderer:
    """Owns the device, the scene's GPU data and the frame graph; renders frames on demand.

    Thread safety: a Renderer may be shared between threads, but it renders one frame at a time
    (a lock around each frame, and around capture, prepare and the resets): a second thread
    waits. capture() reads the last frame rendered, whichever thread rendered it. To render in
    parallel, make one Renderer per thread (each with its own device)."""

    def __init__(self, adapter: str | None = None, gpu: Gpu | None = None):
        self.adapter_choice = adapter
        self._lock = threading.RLock()
        self._start(gpu or create_gpu(adapter))
        check_interrupt()

    def _start(self, gpu: Gpu) -> None:
        """Everything that lives on a device: the context, its caches, the graph and scene uploads."""
        import wgpu

        self.gpu = gpu
        self.ctx = FrameContext(gpu=self.gpu)
        self.ctx.frame_buffer = self.gpu.device.create_buffer(
            label="frame-uniforms", size=FRAME_UNIFORM_SIZE,
            usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST)
        self.graph: FrameGraph | None = None
        self._world: tuple | None = None   # (seed, scene spec's world_key) the GPU geometry is of
        self._clutter: int | None = None
        self._size: tuple[int, int] | None = None
        self.last: Frame | None = None

    @property
    def max_size(self) -> int:
        return min(MAX_SIZE, int(self.gpu.device.limits.get("max-texture-dimension-2d", MAX_SIZE)))

    def _prepare(self, s: Settings) -> tuple[Scene, object]:
        s.validate(self.max_size)
        disabled = frozenset(s.disable)
        if self.graph is None or self.graph.disabled != disabled:
            self.graph = FrameGraph(build_passes(), disabled)
            self._size = None
        preset = presets.get(s.quality or presets.default_preset(self.gpu.is_software))
        # parameters are checked (unknown names, limits) before the scene is built or uploaded
        params = resolve_params(self.graph.passes, presets.merge(presets.params_for(preset, self.graph.passes), s.params))
        scene = build_scene(s.seed, s.sun(), s.scene)
        camera = scene.camera(s.camera, s.eye, s.look_at, aspect=s.width / s.height)
        if s.fov is not None:
            camera = replace(camera, fov_y_deg=s.fov)
        world = (s.seed, scene.spec.world_key())
        t = scene.terrain
        if self._world != world:   # a new seed or scene: new terrain on the GPU
            # No opaque sea: passes/ocean draws the water after the opaque pass.
            self.ctx.scene_gpu = SceneGpu(upload_mesh(self.gpu.device, t.vertices, t.indices, "terrain"))
        if self._world != world or self._clutter != s.clutter:
            # hut, barrels, rocks, glTF, and the clutter (gpu/objects.py)
            self.ctx.objects_gpu = ObjectsGpu(self.gpu, scene.placement, scatter(t, s.clutter) if s.clutter else None)
            self._world, self._clutter = world, s.clutter
        self.ctx.scene = scene
        self.ctx.preset = preset
        self.ctx.terrain_lod_m = preset.terrain_lod_m
        self.ctx.params = params
        if self._size != (s.width, s.height, preset.name):
            self._check_budget(s, preset)
            self.graph.allocate(self.ctx, s.width, s.height, preset.resources)
            self._size = (s.width, s.height, preset.name)
        return scene, camera

    def _check_budget(self, s: Settings, preset) -> None:
        """Refuse a size whose frame textures cannot fit, before allocating any: a readback of one
        resource must fit one buffer (max-buffer-size), and on the software adapter (textures in
        host memory) all of them must fit in what the host has free."""
        import psutil

        from .gpu.textures import texel_bytes

        need = self.graph.texture_bytes(self.ctx, s.width, s.height, preset.resources)
        widest = max(texel_bytes(f) for f in self.ctx.formats.values()) if self.ctx.formats else 16
        row = -(-s.width * max(widest, 16) // 256) * 256  # rgba32float rows, padded to 256 bytes
        limit = int(self.gpu.device.limits.get("max-buffer-size", 2**31))
        if row * s.height > limit:
            raise AtollError(f"{s.width}x{s.height}: a readback of the frame needs {row * s.height / 2**30:.1f} GiB "
                             f"in one buffer; the adapter allows {limit / 2**30:.1f} GiB (try a smaller size)")
        if self.gpu.is_software:
            free = psutil.virtual_memory().available
            if need > 0.75 * free:
                raise AtollError(f"{s.width}x{s.height}: the frame's textures need {need / 2**30:.1f} GiB; the "
                                 f"software adapter has {free / 2**30:.1f} GiB of host memory free (try a smaller size)")

    @_locked
    def reset_device(self) -> None:
        """After a DeviceLostError: a new device from the same adapter choice, and everything on
        it rebuilt at the next render (the old device's objects are dropped with it)."""
        self._start(create_gpu(self.adapter_choice))

    @_locked
    def render(self, settings: Settings | None = None, *, readback: bool = True, sync: bool = False) -> Frame:
        """Render one frame. readback=False leaves Frame.image None (the viewer shows the output
        on the GPU and skips the copy back). sync=True submits pass by pass and waits for each,
        so every pass gets its own wall time (PassStats.sync_ms; see FrameGraph.run).
        A lost device raises DeviceLostError (one line); reset_device() recovers."""
        try:
            return self._render(settings, readback, sync)
        except Exception as e:
            if isinstance(e, UsageError) or not is_device_lost(e):
                raise
            raise DeviceLostError(f"the GPU device was lost ({self.gpu.info.get('device') or 'adapter'}): "
                                  "render again after Renderer.reset_device()") from e

    def _render(self, settings: Settings | None, readback: bool, sync: bool) -> Frame:
        s = settings or Settings()
        t0 = time.perf_counter()
        scene, camera = self._prepare(s)
        self.ctx.settings = s
        self.ctx.camera = camera
        self.ctx.terrain_draws = scene.terrain.select_draws(camera.eye, camera.frustum_planes(), self.ctx.terrain_lod_m)
        self.ctx.objects_gpu.encode_ms, self.ctx.objects_gpu.drawn = {}, {}
        self.gpu.device.queue.write_buffer(
            self.ctx.frame_buffer, 0, pack_frame(camera, scene.sun, s.width, s.height, s.seconds, s.exposure,
                                                   s.snow, s.frozen_sea))
        stats = self.graph.run(self.ctx, sync=sync)
        image = self.graph.capture("ldr_color") if readback else None
        frame = Frame(image, stats, s, camera, scene, (time.perf_counter() - t0) * 1e3, self.gpu.info)
        self.last = frame
        return frame

    @_locked
    def reset_history(self) -> None:
        """Forget what passes carry from frame to frame (eye adaptation, the motion-blur camera,
        reused cloud impostors, the water-exit tracking): the next frame renders exactly as a fresh
        Renderer's first. Rebuilds the frame graph; sequences start each chunk so (sequence/plan.py)."""
        self.graph = None

    @_locked
    def prepare(self, settings: Settings) -> FrameGraph:
        """Build (or keep) the frame graph for these settings without rendering: a caller can
        set graph.snapshot_after before the frame it wants to take apart (the frame report)."""
        self._prepare(settings)
        return self.graph

    @_locked
    def reload_pass(self, name: str) -> None:
        """Recompile one pass from its WGSL files now (hot reload); on failure the last good
        pipeline stays and the error (a ShaderError naming file and line) is raised."""
        if self.graph is None:
            raise UsageError("render a frame before reloading a pass")
        self.graph.reload_pass(name)

    @_locked
    def capture(self, name: str, layer: int = 0) -> np.ndarray:
        """A resource of the last rendered frame as numpy, (H, W, C) in its own dtype (one array
        layer of a layered resource)."""
        if self.graph is None or self.graph.ctx is None:
            raise UsageError("render a frame before capturing its resources")
        return self.graph.capture(name, layer)

    @_locked
    def resources(self) -> dict[str, dict]:
        ctx = self.graph.ctx
        out = {}
        for name, tex in self.graph.resources.items():
            t = ctx.textures[name]
            out[name] = {"format": ctx.formats[name], "size": [t.size[0], t.size[1]],
                         "writers": self.graph.writers[name], "about": tex.about, "display": tex.display}
            if tex.layers > 1:
                out[name]["layers"] = tex.layers
        return out


def frame_report(renderer: Renderer, frame: Frame) -> dict:
    """Everything frame.json holds about one frame."""
    stats = {s.name: s for s in frame.stats}
    passes = []
    for d, p in zip(renderer.graph.describe(), renderer.graph.passes):
        d.update(stats[d["name"]].to_dict())
        d["params"] = renderer.ctx.params.get(d["name"], {})
        if d["enabled"] and hasattr(p, "report"):  # a pass's own facts (e.g. cascade splits, light matrices)
            d["info"] = p.report(renderer.ctx)
        passes.append(d)
    return {
        "atoll": __import__("atoll").__version__,
        "settings": {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(frame.settings).items()
                     if k != "scene"} | {"scene": frame.settings.scene.path if frame.settings.scene else None},
        "adapter": frame.adapter,
        "passes": passes,
        "totals": frame.totals(),
        "resources": renderer.resources(),
        "camera": frame.camera.to_dict(),
        "sun": frame.scene.sun.to_dict(),
        "seed": frame.settings.seed,
        "preset": renderer.ctx.preset.name if renderer.ctx.preset else None,
        "terrain": frame.scene.terrain.to_dict(),
        # objects and clutter: counts, per pass draws/objects/triangles and Python encode ms
        "objects": renderer.ctx.objects_gpu.report() if renderer.ctx.objects_gpu is not None else None,
    }


def write_capture(renderer: Renderer, frame: Frame, out_dir: str | Path) -> list[Path]:
    """DIR/frame.json plus, per resource, NAME.npy (raw) and NAME.png (viewable); a layered
    resource gives NAME.npy of shape (layers, H, W, C) and one NAME.layerK.png per layer."""
    from .io_safety import atomic_dir

    with atomic_dir(out_dir) as tmp:   # a temporary folder, renamed into place when complete
        written = _write_capture(renderer, frame, tmp)
    return [Path(out_dir) / p.relative_to(tmp) for p in written]


def _write_capture(renderer: Renderer, frame: Frame, out: Path) -> list[Path]:
    report = frame_report(renderer, frame)
    written = []
    for name, info in report["resources"].items():
        layers = info.get("layers", 1)
        try:
            data = [renderer.capture(name, k) for k in range(layers)]
        except UsageError as e:
            info["capture"] = f"not captured: {e}"
            continue
        pngs = [f"{name}.png"] if layers == 1 else [f"{name}.layer{k}.png" for k in range(layers)]
        raw = io.BytesIO()   # np.save to a file hides a full disk's errno ("... requested and ... written")
        np.save(raw, data[0] if layers == 1 else np.stack(data))
        (out / f"{name}.npy").write_bytes(raw.getbuffer())
        for png, layer in zip(pngs, data):
            write_png(out / png, viewable(layer, info["format"], info["display"]))
        info["files"] = [f"{name}.npy"] + pngs
        written += [out / f for f in info["files"]]
    (out / "frame.json").write_text(json.dumps(report, indent=2))
    written.append(out / "frame.json")
    return written


def run_passes(renderer: Renderer, passes: list, inputs: dict, settings: Settings | None = None,
               camera=None, scene: Scene | None = None, scene_gpu=None,
               size: tuple[int, int] | None = None, disable: tuple[str, ...] = ()) -> FrameGraph:
    """Run some passes alone on crafted inputs ({name: (array, format)}), on the renderer's device.

    The frame uniforms come from `settings` (and `camera`, else the settings' camera); returns the
    graph, whose capture(name) reads any resource back. For pass tests: see graph/feed.py.
    A crafted `scene` (with its `scene_gpu`) replaces the island for geometry passes; `size`
    (width, height) stands in when no input gives it; `disable` names passes left at neutral.
    """
    from .graph.feed import Feed

    s = settings or Settings()
    w, h = size if size else next(iter(inputs.values()))[0].shape[1::-1]
    s = replace(s, width=w, height=h)
    scene = scene or build_scene(s.seed, s.sun(), s.scene)
    camera = camera or scene.camera(s.camera, s.eye, s.look_at, aspect=w / h)
    graph = FrameGraph([Feed(inputs)] + list(passes), frozenset(disable))
    ctx = FrameContext(gpu=renderer.gpu, frame_buffer=renderer.ctx.frame_buffer, scene=scene,
                       scene_gpu=scene_gpu or renderer.ctx.scene_gpu, settings=s, camera=camera)
    ctx.terrain_draws = scene.terrain.select_draws(camera.eye, camera.frustum_planes())
    ctx.params = resolve_params(graph.passes, s.params)
    renderer.gpu.device.queue.write_buffer(ctx.frame_buffer, 0,
                                           pack_frame(camera, scene.sun, w, h, s.seconds, s.exposure,
                                                      s.snow, s.frozen_sea))
    graph.allocate(ctx, w, h)
    graph.stats = graph.run(ctx)
    return graph


def render(settings: Settings | None = None, adapter: str | None = None, **kw) -> Frame:
    """Render one frame with a fresh renderer: `render(width=640, height=360, camera="beach")`."""
    s = replace(settings or Settings(), **kw)
    return Renderer(adapter).render(s)
