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
from .draw import Drawables
from .draw.objects import ObjectsDrawable
from .draw.terrain import SkirtTable, TerrainDrawable, terrain_buffers, upload_mesh
from .gpu.device import Gpu, create_gpu, is_device_lost
from .graph import FrameContext, FrameGraph, PassStats
from .graph.context import FrameInputs
from .graph.settings import resolve as resolve_params
from .images import viewable, write_png
from .io_safety import check_interrupt
from .progress import notify
from .scene.clutter import MAX_CLUTTER, scatter
from .scene.scene import Scene, build_scene
from .scene.scene_file import load as load_scene_file
from .scene.spec import SceneSpec
from .scene.sun import Sun, parse_time

MAX_SIZE = 8192
MAX_SEED = 2**32 - 1


def _check_scene(spec: SceneSpec) -> None:
    """What a scene file gives that only the frame can check (scene/ imports neither the frame
    nor the graph): its quality preset's name and each [passes.*] value, one line naming file,
    line and key."""
    places = dict(spec.places)
    quality = spec.settings_dict().get("quality")
    if quality is not None and quality not in presets.NAMES:
        raise UsageError(f"{places.get(('quality',), spec.path)}: expected a quality preset "
                         f"({', '.join(presets.NAMES)}), got {quality!r}")
    passes, params = build_passes(), spec.params_dict()
    for key, where in places.items():
        if key[0] == "passes":
            try:
                resolve_params(passes, {key[1]: {key[2]: params[key[1]][key[2]]}})
            except UsageError as e:
                raise UsageError(f"{where}: {str(e).split(': ', 1)[-1]}") from None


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
    """Everything that decides one frame: size, scene, sun, camera, effects, quality and pass
    parameters. Every field has the same meaning (and, where it has one, the same name) as the
    `atoll render` option: `Settings(width=640, height=360, preset="low", day=30,
    set={"bloom": {"threshold": 1.2}})`. The three options whose older field names differ are
    accepted under both names: `preset` / `quality`, `day` / `day_of_year`, `set` / `params`.
    `validate()` refuses absurd values with one line; `Settings.from_scene(FILE)` reads a scene file.
    """

    width: int = 1280
    """Output width in pixels, 1..8192 (`--width`)."""
    height: int = 720
    """Output height in pixels, 1..8192 (`--height`)."""
    seed: int = 1
    """Seed of the procedural island (`--seed`): the same seed gives the same island."""
    time: str = "17:00"
    """Local solar time "HH:MM" (`--time`): the sun's (or moon's) position."""
    latitude: float = 12.0
    """Degrees north, -90..90 (`--latitude`)."""
    day_of_year: int = 172
    """Day of the year 1..366 (`--day`; also `Settings(day=...)` and `.day`)."""
    camera: str | None = None
    """A camera preset (`--camera`): overview (the default), beach, summit, sea, or a scene file's."""
    eye: tuple[float, float, float] | None = None
    """Camera position (X, Y, Z) in metres, Z up, sea level 0; with `look_at` (`--eye`)."""
    look_at: tuple[float, float, float] | None = None
    """The point the camera looks at (X, Y, Z) in metres (`--look-at`)."""
    disable: tuple[str, ...] = ()
    """Names of passes to switch off (`--disable`; `atoll passes` lists them)."""
    exposure: float = 1.0
    """Exposure multiplier over the automatic exposure (`--exposure`)."""
    seconds: float = 0.0
    """Animation time in seconds: waves, wind, clouds (`--seconds`)."""
    dt: float | None = None
    """Seconds since the previous frame of a sequence, for eye adaptation (passes/luminance): the
    adapted luminance moves toward this frame's average by 1 - exp(-speed dt). None: a single
    render, adapted at once to this frame."""
    params: dict = field(default_factory=dict)
    """Pass parameters over the passes' defaults, {pass: {parameter: value}} (`--set PASS.KEY=VALUE`;
    also `Settings(set=...)` and `.set`)."""
    quality: str | None = None
    """Quality preset low, medium, high or very_high (`--preset`; also `Settings(preset=...)` and
    `.preset`); None: medium on the software adapter, very_high on a GPU (frame/presets.py)."""
    camera_from: tuple[float, float, float] | None = None
    """Last frame's eye (looking at the same point: a pan), for motion blur (`--camera-from`).
    Sequences (dt set) use the last camera the pass saw."""
    camera_velocity: tuple[float, float, float] | None = None
    """The camera's velocity in m/s over dt (else the motion-blur frame time; same orientation),
    for motion blur (`--camera-velocity`)."""
    snow: float = 0.0
    """Snow amount 0..10 (shaders/snow.wgsl), frame-wide (`--snow`)."""
    frozen_sea: bool = False
    """The sea as ice (`--frozen-sea`)."""
    weapon: bool = False
    """The first-person weapon (passes/weapon; `--weapon on|off`)."""
    fov: float | None = None
    """Vertical field of view in degrees, 1..170 (None: the camera's 60)."""
    clutter: int = 0
    """Distinct boulders scattered over the island (scene/clutter.py; `--clutter`)."""
    scene: SceneSpec | None = None
    """The scene (scene/spec.py, read from a scene file by scene/scene_file.py; `--scene`); None: the
    built-in island with `seed`. Settings.from_scene applies the file's own settings under explicit ones."""

    @classmethod
    def from_scene(cls, scene: "str | Path | SceneSpec", assets: "str | Path | None" = None, **overrides) -> "Settings":
        """Settings for a scene file (or spec): its values over the defaults, `overrides` over
        its values; its pass parameters under overrides["params"]. The file's heightmap and glTF
        files must lie in its folder, or in `assets` (--assets DIR)."""
        spec = scene if isinstance(scene, SceneSpec) else load_scene_file(scene, assets)
        _check_scene(spec)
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


# The CLI's names for three fields (the field keeps its older name; both work everywhere).
SETTING_ALIASES = {"preset": "quality", "day": "day_of_year", "set": "params"}
_dataclass_init = Settings.__init__


def _settings_init(self, *args, **kw):
    for alias, name in SETTING_ALIASES.items():
        if alias in kw:   # the CLI's name wins (dataclasses.replace passes the field's old value too)
            kw[name] = kw.pop(alias)
    _dataclass_init(self, *args, **kw)


def _alias_property(name: str) -> property:
    return property(lambda self: getattr(self, name), lambda self, v: setattr(self, name, v),
                    doc=f"The same as `{name}` (the command line's name).")


def _install_aliases() -> None:
    import inspect

    sig = inspect.signature(_dataclass_init)
    extra = [inspect.Parameter(a, inspect.Parameter.KEYWORD_ONLY, default=None) for a in SETTING_ALIASES]
    _settings_init.__signature__ = sig.replace(parameters=list(sig.parameters.values()) + extra)
    _settings_init.__doc__ = _dataclass_init.__doc__
    Settings.__init__ = _settings_init
    for alias, name in SETTING_ALIASES.items():
        setattr(Settings, alias, _alias_property(name))


_install_aliases()


@dataclass(repr=False)
class Frame:
    """One rendered frame: the 8-bit sRGB image and what it took. In a notebook it shows as the
    picture (`_repr_png_`); `save(path)` writes a PNG."""

    image: np.ndarray
    """(H, W, 4) uint8, sRGB (None when rendered with readback=False)."""
    stats: list[PassStats]
    """Per pass: GPU and CPU ms, draw calls, triangles (graph/graph.py PassStats)."""
    settings: Settings
    """The settings it was rendered with."""
    camera: object
    """The camera (scene/camera.Camera): eye, orientation, field of view, near and far."""
    scene: Scene
    """The scene (terrain, sun, objects) it was rendered from."""
    wall_ms: float
    """Wall time of render(), ms."""
    adapter: dict = field(default_factory=dict)
    """The adapter: device name, backend, whether it is the software one."""

    def save(self, path: str | Path) -> None:
        """Write the image (RGB) as a PNG."""
        write_png(path, self.image[..., :3])

    def _repr_png_(self) -> bytes | None:
        """The image as PNG bytes: Jupyter and IPython show a Frame as its picture."""
        if self.image is None:
            return None
        import io

        from PIL import Image

        buf = io.BytesIO()
        Image.fromarray(np.ascontiguousarray(self.image[..., :3])).save(buf, format="PNG")
        return buf.getvalue()

    def __repr__(self) -> str:
        size = f"{self.settings.width}x{self.settings.height}"
        cam = self.settings.camera or ("eye" if self.settings.eye is not None else "overview")
        gpu = self.totals()["gpu_ms"]
        gpu = f", GPU {gpu:.1f} ms" if gpu is not None else ""
        return (f"<atoll.Frame {size} camera={cam} time={self.settings.time} on "
                f"{self.adapter.get('device', '?')}: {len(self.stats)} passes, {self.wall_ms:.0f} ms wall{gpu}>")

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
    parallel, make one Renderer per thread (each with its own device).

        with atoll.Renderer() as r:          # close() on leaving
            frame = r.render(atoll.Settings(width=640, height=360, camera="beach"))

    adapter: "auto" (a GPU, else lavapipe), "gpu" or "cpu"; None reads ATOLL_ADAPTER.
    progress: a callable given the name of each slow stage as it starts (opening the device,
    building the island, compiling pipelines...): the CLI's one-line status (progress.py).
    keep_transients: give every pass's scratch a texture of its own instead of pooling it, so
    that any resource can be captured after the frame (more memory; `atoll capture` does).
    """

    def __init__(self, adapter: str | None = None, gpu: Gpu | None = None, progress=None,
                 keep_transients: bool = False):
        self.adapter_choice = adapter
        self.progress = progress
        self.keep_transients = keep_transients
        self._owns_gpu = gpu is None   # close() destroys only a device this renderer made
        if gpu is None:
            notify(self, "opening the GPU device")
        self._lock = threading.RLock()
        self._start(gpu or create_gpu(adapter))
        check_interrupt()

    def _start(self, gpu: Gpu) -> None:
        """Everything that lives on a device: the context, its caches, the graph and scene uploads."""
        import wgpu

        self.gpu = gpu
        self.ctx = FrameContext(gpu=self.gpu, inputs=FrameInputs(drawables=Drawables()))
        self.ctx.frame_buffer = self.gpu.device.create_buffer(
            label="frame-uniforms", size=FRAME_UNIFORM_SIZE,
            usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST)
        self.graph: FrameGraph | None = None
        self._world: tuple | None = None   # (seed, scene spec's world_key) the GPU geometry is of
        self._clutter: int | None = None
        self.last: Frame | None = None

    def close(self) -> None:
        """Release the frame's textures and the device (when this renderer made it; one passed in
        as `gpu` stays open for its other users). The renderer cannot render after it; closing
        twice is harmless."""
        graph, self.graph, self.last = self.graph, None, None
        ctx = getattr(self, "ctx", None)
        if ctx is not None:
            for tex in list(getattr(ctx, "textures", {}).values()):
                try:
                    tex.destroy()
                except Exception:   # already destroyed, or the device is gone
                    pass
            self.ctx = None
        gpu = getattr(self, "gpu", None)
        if gpu is not None and getattr(self, "_owns_gpu", True):
            try:
                gpu.device.destroy()
            except Exception:
                pass
        self._closed = True
        del graph

    def __enter__(self) -> "Renderer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def max_size(self) -> int:
        return min(MAX_SIZE, int(self.gpu.device.limits.get("max-texture-dimension-2d", MAX_SIZE)))

    def _prepare(self, s: Settings) -> tuple[Scene, object]:
        s.validate(self.max_size)
        disabled = frozenset(s.disable)
        if self.graph is None or self.graph.disabled != disabled:
            self.graph = FrameGraph(build_passes(), disabled)
        self.graph.keep_transients = self.keep_transients
        preset = presets.get(s.quality or presets.default_preset(self.gpu.is_software))
        # parameters are checked (unknown names, limits) before the scene is built or uploaded
        params = self._params(s, preset.name)
        notify(self, "building the island" if s.scene is None or s.scene.terrain.heightmap is None
               else "building the terrain")
        scene = build_scene(s.seed, self._same_as_last("_sun", s.sun()), s.scene)
        camera = scene.camera(s.camera, s.eye, s.look_at, aspect=s.width / s.height)
        if s.fov is not None:
            camera = replace(camera, fov_y_deg=s.fov)
        camera = self._same_as_last("_camera", camera)
        world = (s.seed, scene.spec.world_key())
        t = scene.terrain
        if self._world != world:   # a new seed or scene: new terrain on the GPU
            # No opaque sea: passes/ocean draws the water after the opaque pass.
            self.ctx.inputs.drawables.terrain = TerrainDrawable(upload_mesh(self.gpu.device, *terrain_buffers(t), "terrain"),
                                                                  patches=len(t.patches), skirts=SkirtTable(t))
        if self._world != world or self._clutter != s.clutter:
            # hut, barrels, rocks, glTF, and the clutter (draw/objects.py)
            notify(self, "encoding and uploading the objects' textures")
            self.ctx.inputs.drawables.objects = ObjectsDrawable(self.gpu, scene.placement, scatter(t, s.clutter) if s.clutter else None)
            self._world, self._clutter = world, s.clutter
        self.ctx.inputs.scene = scene
        self.ctx.inputs.preset = preset
        self.ctx.inputs.terrain_lod_m = preset.terrain_lod_m
        self.ctx.inputs.params = params
        if self.graph.needs_allocation(self.ctx, s.width, s.height):
            self._check_budget(s, preset)
            self.graph.allocate(self.ctx, s.width, s.height)
        return scene, camera

    def _same_as_last(self, name: str, made):
        """The last frame's Camera (or Sun) where the new one equals it: its matrices, planes
        and sun direction, kept on the object (scene/camera.py _kept), then carry over, and a
        steady loop computes none of them again."""
        kept = self.__dict__.get(name)
        state = (type(made), made._state())
        if kept is not None and kept[0] == state:
            return kept[1]
        self.__dict__[name] = (state, made)
        return made

    def _params(self, s: Settings, preset: str) -> dict:
        """The pass settings in force; the same dict as the last frame's while the graph, the
        preset and Settings.params are (a steady loop resolves nothing, and the checks of
        unchanged values by the passes and the graph then compare equal objects)."""
        try:
            key = (preset, tuple((k, tuple(v.items()) if isinstance(v, dict) else v) for k, v in s.params.items()))
            hash(key)
        except (TypeError, AttributeError):   # an odd params value: resolve() names what is wrong
            return resolve_params(self.graph.passes, s.params, preset)
        kept = getattr(self, "_params_kept", None)
        if kept is not None and kept[0] is self.graph and kept[1] == key:
            return kept[2]
        params = resolve_params(self.graph.passes, s.params, preset)
        self._params_kept = (self.graph, key, params)
        return params

    def _check_budget(self, s: Settings, preset) -> None:
        """Refuse a size whose frame textures cannot fit, before allocating any: a readback of one
        resource must fit one buffer (max-buffer-size), and on the software adapter (textures in
        host memory) all of them must fit in what the host has free."""
        import psutil

        from .gpu.textures import texel_bytes

        need = self.graph.texture_bytes(self.ctx, s.width, s.height)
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
        self._owns_gpu = True
        self._start(create_gpu(self.adapter_choice))

    @_locked
    def render(self, settings: Settings | None = None, *, readback: bool = True, sync: bool = False,
               timings: bool | None = None) -> Frame:
        """Render one frame. readback=False leaves Frame.image None (the viewer shows the output
        on the GPU and skips the copy back). sync=True submits pass by pass and waits for each,
        so every pass gets its own wall time (PassStats.sync_ms; see FrameGraph.run). timings: wait
        for this frame's GPU timestamps (default: when reading back); without, nothing waits.
        A lost device raises DeviceLostError (one line); reset_device() recovers."""
        try:
            return self._render(settings, readback, sync, readback if timings is None else timings)
        except Exception as e:
            if isinstance(e, UsageError) or not is_device_lost(e):
                raise
            raise DeviceLostError(f"the GPU device was lost ({self.gpu.info.get('device') or 'adapter'}): "
                                  "render again after Renderer.reset_device()") from e

    def _render(self, settings: Settings | None, readback: bool, sync: bool, timings: bool) -> Frame:
        if getattr(self, "_closed", False):
            raise UsageError("this Renderer was closed: make a new one")
        s = settings or Settings()
        t0 = time.perf_counter()
        scene, camera = self._prepare(s)
        self.ctx.inputs.settings = s
        self.ctx.inputs.camera = camera
        self.ctx.inputs.drawables.begin_frame(scene.terrain, camera, self.ctx.inputs.terrain_lod_m)
        self.gpu.device.queue.write_buffer(
            self.ctx.frame_buffer, 0, pack_frame(camera, scene.sun, s.width, s.height, s.seconds, s.exposure,
                                                   s.snow, s.frozen_sea))
        notify(self, "compiling pipelines, baking impostors, rendering" if self.last is None else "rendering")
        # timings=False (the default without a readback): nothing in the frame waits; the
        # timestamps come from an earlier frame (ctx.last_gpu_ms), the stats' gpu_ms are None.
        stats = self.graph.run(self.ctx, sync=sync, wait=timings)
        notify(self, "reading the frame back")
        image = self.graph.capture("ldr_color") if readback else None
        frame = Frame(image, stats, s, camera, scene, (time.perf_counter() - t0) * 1e3, self.gpu.info)
        self.last = frame
        return frame

    def render_many(self, settings, write=lambda k: True, in_flight: int = 2):
        """Render a sequence of Settings in order, yielding each Frame (with its image when
        write(index) says so, else image None) while later frames are already submitted: up to
        `in_flight` frames are on the GPU at once, and no frame waits for its own image before
        the next is encoded. The images are exactly what render() reads back."""
        from collections import deque

        from .gpu.readback import ReadbackRing

        in_flight = max(1, int(in_flight))
        ring = getattr(self, "_readback_ring", None)
        if ring is None or ring.device is not self.gpu.device or ring.slots != in_flight:
            ring = self._readback_ring = ReadbackRing(self.gpu.device, in_flight)
        pending: deque = deque()
        for k, s in enumerate(settings):
            with self._lock:   # re-entrant: the frame and the copy of its image, together
                frame = self.render(s, readback=False)
                image = ring.start(self.ctx.textures["ldr_color"]) if write(k) else None
            pending.append((frame, image))
            if len(pending) >= in_flight:
                yield self._collect(*pending.popleft())
        while pending:
            yield self._collect(*pending.popleft())

    @staticmethod
    def _collect(frame, image):
        if image is not None:
            frame.image = image.result()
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
        """Every resource of the frame graph: format, size, writers, what it holds, display hint."""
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
        d["params"] = renderer.ctx.inputs.params.get(d["name"], {})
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
        "preset": renderer.ctx.inputs.preset.name if renderer.ctx.inputs.preset else None,
        "terrain": frame.scene.terrain.to_dict(),
        # objects and clutter: counts, per pass draws/objects/triangles and Python encode ms
        "objects": renderer.ctx.inputs.drawables.objects.report() if renderer.ctx.inputs.drawables.objects is not None else None,
    }


def write_capture(renderer: Renderer, frame: Frame, out_dir: str | Path, npy: bool = True,
                  keep: dict | None = None) -> list[Path]:
    """DIR/frame.json plus, per resource, NAME.npy (raw; not with npy=False) and NAME.png
    (viewable); a layered resource gives NAME.npy of shape (layers, H, W, C) and one
    NAME.layerK.png per layer. keep: a dict that receives each one-layer resource's array (the
    report reads them from there when there are no .npy files). Written into a temporary folder
    renamed into place when complete."""
    from .io_safety import atomic_dir

    with atomic_dir(out_dir) as tmp:
        written = _write_capture(renderer, frame, tmp, npy, keep)
    return [Path(out_dir) / p.relative_to(tmp) for p in written]


def _write_capture(renderer: Renderer, frame: Frame, out: Path, npy: bool, keep: dict | None) -> list[Path]:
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
        if npy:
            raw = io.BytesIO()   # np.save to a file hides a full disk's errno ("... requested and ... written")
            np.save(raw, data[0] if layers == 1 else np.stack(data))
            (out / f"{name}.npy").write_bytes(raw.getbuffer())
        if keep is not None and layers == 1:
            keep[name] = data[0]
        for png, layer in zip(pngs, data):
            write_png(out / png, viewable(layer, info["format"], info["display"]))
        info["files"] = ([f"{name}.npy"] if npy else []) + pngs
        written += [out / f for f in info["files"]]
    (out / "frame.json").write_text(json.dumps(report, indent=2))
    written.append(out / "frame.json")
    return written


def run_passes(renderer: Renderer, passes: list, inputs: dict, settings: Settings | None = None,
               camera=None, scene: Scene | None = None, terrain=None,
               size: tuple[int, int] | None = None, disable: tuple[str, ...] = (),
               keep_transients: bool = False, scales: dict[str, float] | None = None) -> FrameGraph:
    """Run some passes alone on crafted inputs ({name: (array, format)}), on the renderer's device.

    The frame uniforms come from `settings` (and `camera`, else the settings' camera); returns the
    graph, whose capture(name) reads any resource back. For pass tests: see graph/feed.py.
    A crafted `scene` (with its `terrain`, a draw.terrain.TerrainDrawable) replaces the island for geometry passes; `size`
    (width, height) stands in when no input gives it; `disable` names passes left at neutral;
    `scales` gives an input's size relative to the screen where it is not 1 ({name: 0.5}).
    """
    from .graph.feed import Feed

    s = settings or Settings()
    w, h = size if size else next(iter(inputs.values()))[0].shape[1::-1]
    s = replace(s, width=w, height=h)
    scene = scene or build_scene(s.seed, s.sun(), s.scene)
    camera = camera or scene.camera(s.camera, s.eye, s.look_at, aspect=w / h)
    graph = FrameGraph([Feed(inputs, scales)] + list(passes), frozenset(disable))
    graph.keep_transients = keep_transients
    ctx = FrameContext(gpu=renderer.gpu, cache=renderer.ctx.cache, frame_buffer=renderer.ctx.frame_buffer,
                       inputs=FrameInputs(scene=scene, settings=s, camera=camera,
                                          drawables=Drawables(terrain or renderer.ctx.inputs.drawables.terrain)))
    ctx.inputs.drawables.begin_frame(scene.terrain, camera, ctx.inputs.terrain_lod_m)
    ctx.inputs.params = resolve_params(graph.passes, s.params)
    renderer.gpu.device.queue.write_buffer(ctx.frame_buffer, 0,
                                           pack_frame(camera, scene.sun, w, h, s.seconds, s.exposure,
                                                      s.snow, s.frozen_sea))
    graph.allocate(ctx, w, h)
    graph.stats = graph.run(ctx)
    return graph


def render(settings: Settings | None = None, adapter: str | None = None, **kw) -> Frame:
    """Render one frame with a fresh renderer: `atoll.render(width=640, height=360, camera="beach")`
    (keyword arguments are Settings fields, over `settings`). For several frames keep a Renderer:
    the island and the pipelines are built once."""
    s = replace(settings or Settings(), **kw)
    with Renderer(adapter) as r:
        return r.render(s)
