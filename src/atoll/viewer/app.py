"""The interactive viewer: the live frame in a rendercanvas window, a fly camera, and the panel.

One draw per window frame: move the camera by the held keys, poll the shader watcher, render the
frame graph at the window's size times the resolution scale (no readback), draw the chosen
resource into the window (display.py), read the probe under the cursor, then the imgui panel on
top (panel.py). Everything the viewer knows about the frame (passes, resources, formats, layers)
it reads from the renderer's graph at run time, so new passes show up by themselves.

Keys: W/A/S/D/E/Q fly (Shift: faster), mouse drag turns, 1..9 camera presets, P or F12 writes a
screenshot, Tab or F1 hides the panel, Escape closes.
"""

from __future__ import annotations

import sys
import time
from collections import deque
from dataclasses import replace
from pathlib import Path

import numpy as np
import wgpu

from ..api import Renderer, Settings
from ..errors import AtollError, DeviceLostError
from ..gpu.device import is_device_lost
from ..gpu.textures import channel_count
from ..images import write_png
from ..scene.sun import parse_time
from .display import Display, View, auto_range, fit_rect
from .fly import FlyCamera
from .hotreload import ShaderWatcher

OUTPUT = "ldr_color"
HISTORY = 240  # frames kept for the frame-time graph


def _hhmm(hours: float) -> str:
    m = int(round(hours * 60)) % (24 * 60)
    return f"{m // 60:02d}:{m % 60:02d}"


class Viewer:
    def __init__(self, canvas, settings: Settings | None = None, renderer: Renderer | None = None,
                 adapter: str | None = None, scale: float = 1.0, screenshot_dir: str | Path = "out",
                 max_frames: int | None = None, panel: bool = True):
        self.canvas = canvas
        self.base = settings or Settings()
        self.renderer = renderer or Renderer(adapter)
        self.device = self.renderer.gpu.device
        self.scale = float(scale)
        self.screenshot_dir = Path(screenshot_dir)
        self.max_frames = max_frames
        self.disabled: set[str] = set(self.base.disable)
        self.params: dict[str, dict] = {}   # pass settings changed in the panel
        self.hour = parse_time(self.base.time)
        # the preset that runs: the given one, else the adapter's default (the combo shows it)
        from ..frame import presets as _presets

        self.quality = getattr(self.base, "quality", None) or _presets.default_preset(self.renderer.gpu.is_software)
        from ..scene.scene import build_scene

        scene = build_scene(self.base.seed, self.base.sun(), self.base.scene)
        self.presets = list(scene.presets)
        cam = scene.camera(self.base.camera, self.base.eye, self.base.look_at)
        self.cam = FlyCamera.looking(cam.eye, cam.target)
        self.view = View(OUTPUT)
        self.keys: set[str] = set()
        # fly keys: when each went down, and the presses released since the last frame, so the
        # camera moves by the real time a key was held (slow software frames included)
        self._down_at: dict[str, float] = {}
        self._released: list[tuple[str, float, float]] = []
        self.render_s = 0.0                      # wall seconds of the last render: the panel's "rendering..."
        self.fast = False
        self.cursor: tuple[float, float] | None = None
        self._drag: tuple[float, float] | None = None
        self.probe: dict | None = None           # {"texel": (x, y), "value": array}
        self.frame = None                        # the last atoll Frame (stats)
        self.frames = 0
        # wall ms per frame, and the main thread's CPU ms (Python + wgpu encoding; lavapipe's
        # rasteriser threads excluded), which machine load disturbs far less than wall time
        self.times = {k: deque(maxlen=HISTORY) for k in
                      ("frame", "render", "display", "panel", "cpu_render", "cpu_display", "cpu_panel")}
        self.message = ""
        self.error = ""                          # the last render error (the frame keeps its last good state)
        self.shots: list[Path] = []
        self._shot = False
        self._last = None
        self.on_frame = None                     # callable(viewer), called at the start of each draw
        self._good_disabled: set | None = None   # the switches of the last frame that rendered
        self.watcher = ShaderWatcher(lambda: self.renderer.graph)
        self.show_panel = True

        self.context = canvas.get_wgpu_context()
        self.device_resets = 0                   # devices lost and recreated (the panel says so)
        self._with_panel = panel
        self._on_device()
        canvas.add_event_handler(self._on_key, "key_down", "key_up")
        canvas.add_event_handler(self._on_pointer, "pointer_down", "pointer_up", "pointer_move")
        canvas.request_draw(self.draw)

    def _on_device(self) -> None:
        """Bind the window, the screen pass and the panel to the renderer's (current) device."""
        self.device = self.renderer.gpu.device
        preferred = self.context.get_preferred_format(self.device.adapter)
        # The output is already sRGB-encoded: a non-sRGB surface shows its bytes as they are.
        self.format = preferred.replace("-srgb", "")
        self.context.configure(device=self.device, format=self.format,
                               usage=wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.COPY_SRC)
        self.display = Display(self.device, self.format)
        if getattr(self, "panel", None) is not None:
            self.panel.rebind()
        elif self._with_panel:
            from .panel import Panel

            self.panel = Panel(self)
        else:
            self.panel = None

    def _device_lost(self, error: Exception) -> None:
        """Report the loss, make a new device and carry on from the same camera and switches."""
        self.device_resets += 1
        print(f"atoll view: the GPU device was lost; recreated it ({self.device_resets})", file=sys.stderr, flush=True)
        self.renderer.reset_device()
        self._on_device()
        self.view = View(OUTPUT)
        self.message = f"GPU device lost and recreated ({self.device_resets}x)"

    # -- state ----------------------------------------------------------------------------------

    def settings(self, width: int, height: int) -> Settings:
        w = max(8, round(width * self.scale))
        h = max(8, round(height * self.scale))
        kw = dict(width=w, height=h, camera=None, eye=tuple(map(float, self.cam.eye)),
                  look_at=self.cam.look_at(), time=_hhmm(self.hour), disable=tuple(sorted(self.disabled)))
        if self.quality is not None and hasattr(self.base, "quality"):
            kw["quality"] = self.quality
        if self.params:   # the panel's pass settings over the command line's --set values
            kw["params"] = {k: {**self.base.params.get(k, {}), **self.params.get(k, {})}
                            for k in {*self.base.params, *self.params}}
        return replace(self.base, **kw)

    def set_param(self, pass_name: str, key: str, value) -> None:
        """A pass setting changed in the panel (checked by the next frame like any --set)."""
        self.params.setdefault(pass_name, {})[key] = value

    def use_preset(self, name: str) -> None:
        from ..scene.scene import build_scene

        scene = build_scene(self.base.seed, replace(self.base, time=_hhmm(self.hour)).sun(), self.base.scene)
        cam = scene.camera(name)
        self.cam = FlyCamera.looking(cam.eye, cam.target, speed=self.cam.speed)
        self.message = f"camera: {name}"

    def set_enabled(self, pass_name: str, on: bool) -> None:
        (self.disabled.discard if on else self.disabled.add)(pass_name)

    def inspect(self, resource: str, channel: int = -1, layer: int = 0) -> None:
        """Show a resource full-screen with a display range chosen from its contents."""
        info = self.renderer.graph.resources[resource]
        fmt = self.renderer.ctx.formats[resource]
        self.view = View(resource, channel if channel < channel_count(fmt) else -1, layer)
        if resource == OUTPUT and channel < 0:
            return
        try:
            data = self.renderer.capture(resource, layer)
        except Exception:  # not readable (e.g. an integer format): a plain 0..255 range
            self.view.lo, self.view.hi = 0.0, 255.0
            return
        self.view.mode, self.view.lo, self.view.hi = auto_range(data, fmt, info.display, self.view.channel)

    def screenshot(self) -> None:
        """Ask for a screenshot of the window (panel included) and of the frame, at the next draw."""
        self._shot = True

    # -- events ---------------------------------------------------------------------------------

    def _on_key(self, e: dict) -> None:
        key = e.get("key", "")
        down = e["event_type"] == "key_down"
        if key == "Shift":
            self.fast = down
            return
        # when the key changed: the event's own time_stamp (perf_counter seconds) where the backend
        # gives one, else now (glfw: when the events are polled, between frames)
        now = e.get("time_stamp") if isinstance(e.get("time_stamp"), float) else time.perf_counter()
        if not down:
            k = key.lower()
            if k in self._down_at:
                self._released.append((k, self._down_at.pop(k), now))
            self.keys.discard(k)
            return
        if key == "Escape":
            self.canvas.close()
        elif key in ("p", "P", "F12"):
            self.screenshot()
        elif key in ("Tab", "F1"):
            self.show_panel = not self.show_panel
        elif key.isdigit() and 1 <= int(key) <= len(self.presets):
            self.use_preset(self.presets[int(key) - 1])
        else:
            k = key.lower()
            if k not in self.keys:
                self._down_at[k] = now
            self.keys.add(k)
        self.fast = "Shift" in e.get("modifiers", ()) or self.fast

    def _on_pointer(self, e: dict) -> None:
        x, y = e["x"], e["y"]
        kind = e["event_type"]
        if kind == "pointer_down":
            self._drag = (x, y)
        elif kind == "pointer_up":
            self._drag = None
        else:
            self.cursor = (x, y)
            if self._drag is not None and e.get("buttons"):
                self.cam.turn(x - self._drag[0], y - self._drag[1])
                self._drag = (x, y)

    # -- a frame --------------------------------------------------------------------------------

    def draw(self) -> None:
        try:
            self._draw()
        except Exception as e:
            if not (isinstance(e, DeviceLostError) or is_device_lost(e)):
                raise
            self._device_lost(e)
            self.canvas.request_draw()

    def _draw(self) -> None:
        t0, c0 = time.perf_counter(), time.thread_time()
        since = t0 if self._last is None else self._last
        if self._last is not None:
            self.times["frame"].append((t0 - self._last) * 1e3)
        self._last = t0
        if self.on_frame:
            self.on_frame(self)
            if self.canvas.get_closed():
                return
        self._fly(since, time.perf_counter())
        self.watcher.poll()
        ratio = self.canvas.get_pixel_ratio()
        win_w, win_h = self.canvas.get_physical_size()
        try:
            r0 = time.perf_counter()
            self.frame = self.renderer.render(self.settings(win_w, win_h), readback=False)
            self.render_s = time.perf_counter() - r0
            self.error = ""
            self._good_disabled = set(self.disabled)
        except DeviceLostError:
            raise
        except AtollError as e:  # e.g. a switch the frame cannot take: say so, go back to what ran
            self.error = str(e)
            if self._good_disabled is None:
                raise
            self.disabled = set(self._good_disabled)
        t1, c1 = time.perf_counter(), time.thread_time()
        ctx = self.renderer.ctx
        if self.view.resource not in ctx.textures:  # its pass left the frame: back to the output
            self.view = View(OUTPUT)
        tex = ctx.textures[self.view.resource]
        rect = fit_rect(tex.size[0], tex.size[1], win_w, win_h)
        texel = None
        if self.cursor is not None:
            qx = (self.cursor[0] * ratio - rect[0]) / rect[2]
            qy = (self.cursor[1] * ratio - rect[1]) / rect[3]
            if 0 <= qx < 1 and 0 <= qy < 1:
                texel = (int(qx * tex.size[0]), int(qy * tex.size[1]))
        target = self.context.get_current_texture()
        encoder = self.device.create_command_encoder(label="viewer")
        self.display.encode(encoder, target.create_view(), tex, ctx.formats[self.view.resource],
                            self.view, rect, texel)
        self.device.queue.submit([encoder.finish()])
        if texel is not None:
            n = channel_count(ctx.formats[self.view.resource])
            self.probe = {"texel": texel, "value": self.display.read_probe()[:n]}
        else:
            self.probe = None
        t2, c2 = time.perf_counter(), time.thread_time()
        if self.panel is not None and self.show_panel:
            self.panel.render()
        t3, c3 = time.perf_counter(), time.thread_time()
        if self._shot:
            self._shot = False
            self._write_screenshot(target)
        self.times["render"].append((t1 - t0) * 1e3)
        self.times["display"].append((t2 - t1) * 1e3)
        self.times["panel"].append((t3 - t2) * 1e3)
        for k, a, b in (("cpu_render", c0, c1), ("cpu_display", c1, c2), ("cpu_panel", c2, c3)):
            self.times[k].append((b - a) * 1e3)
        self.frames += 1
        if self.max_frames is not None and self.frames >= self.max_frames:
            self.canvas.close()
        else:
            self.canvas.request_draw()

    def _fly(self, since: float, now: float) -> None:
        """Move by each fly key for the real time it was held between `since` and `now` (a short
        tap between two slow frames moves too), at most 2 s a frame (after a stall)."""
        spans = [(k, max(t, since), now) for k, t in self._down_at.items()]
        spans += [(k, max(a, since), b) for k, a, b in self._released]
        self._released = []
        for k, a, b in spans:
            if b > a:
                self.cam.move({k}, min(b - a, 2.0), self.fast)
        self._down_at = {k: max(t, now) for k, t in self._down_at.items()}

    def _write_screenshot(self, target) -> None:
        self.screenshot_dir.mkdir(parents=True, exist_ok=True)
        stamp = time.strftime("%Y%m%d-%H%M%S")
        n = len(self.shots) // 2 + 1
        w, h = target.size[0], target.size[1]
        data = self.device.queue.read_texture({"texture": target, "origin": (0, 0, 0)},
                                              {"bytes_per_row": w * 4, "rows_per_image": h}, (w, h, 1))
        px = np.frombuffer(data, np.uint8).reshape(h, w, 4)
        rgb = px[..., [2, 1, 0]] if self.format.startswith("bgra") else px[..., :3]
        window = self.screenshot_dir / f"atoll-view-{stamp}-{n}.png"
        write_png(window, np.ascontiguousarray(rgb))
        frame = self.screenshot_dir / f"atoll-view-{stamp}-{n}-frame.png"
        write_png(frame, self.renderer.capture(OUTPUT)[..., :3])
        self.shots += [window, frame]
        self.message = f"wrote {window.name} and {frame.name}"

    def summary(self) -> dict:
        """Medians of the viewer's own timings (ms) over the kept frames."""
        med = {k: (float(np.median(v)) if v else None) for k, v in self.times.items()}
        med["frames"] = self.frames
        if self.frame is not None:
            med["frame_totals"] = self.frame.totals()
            med["size"] = [self.frame.settings.width, self.frame.settings.height]
        return med
