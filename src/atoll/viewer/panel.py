"""The viewer's panel (imgui-bundle through wgpu-py's ImguiRenderer): effects, time of day,
quality and resolution scale, the buffer inspector, timings and shader errors.

It lists whatever the renderer's frame graph holds at run time (its passes, resources, formats and
array layers): a pass that lands in frame.py appears here without a change to the viewer.

Fitting the window: the text scales with the window (0.7x to 1x of a 720p window's), the main
panel takes at most 40 % of the window's width and its height (it scrolls inside), the timing window
the same on the right, both are clamped inside the window every frame and fold by their title bar
(Tab hides both). Clicks at software frame rates: a frame can take a second, and imgui handles a
click in the frame after it; the lines whose length varies (messages, errors, the frame line) are
kept as drawn while a click is being handled, so every widget is where it was when clicked.
"""

from __future__ import annotations

import numpy as np
from imgui_bundle import imgui
from wgpu.utils.imgui import ImguiRenderer

from ..gpu.textures import channel_count
from .display import MODES

CHANNELS = ["RGB", "R", "G", "B", "A"]
RED = imgui.ImVec4(1.0, 0.45, 0.4, 1.0)
YELLOW = imgui.ImVec4(1.0, 0.85, 0.35, 1.0)
MARGIN = 8.0


def quality_presets() -> list[str] | None:
    """Names of the quality presets, where frame/presets.py exists and Settings takes one (a
    `quality` field); None otherwise, and the panel says so."""
    from ..api import Settings

    if "quality" not in getattr(Settings, "__dataclass_fields__", {}):
        return None
    try:
        from ..frame import presets
    except ImportError:
        return None
    names = getattr(presets, "PRESETS", None) or getattr(presets, "NAMES", None)
    return list(names) if names else None


def _wrapped(text: str, color=None) -> None:
    if color is not None:
        imgui.push_style_color(imgui.Col_.text, color)
    imgui.text_wrapped(text)
    if color is not None:
        imgui.pop_style_color()


class Panel:
    settings_open = False   # the "Pass settings" section starts folded (tests open it)

    def __init__(self, viewer):
        self.v = viewer
        self.imgui = ImguiRenderer(viewer.device, viewer.canvas, render_target_format=viewer.format)
        self.imgui.set_gui(self.gui)
        self.qualities = quality_presets()
        imgui.get_io().set_ini_filename("")  # no imgui.ini next to wherever the viewer was started
        self.shown: dict = {}      # the variable lines as last drawn (see the module's docstring)
        self._freeze = 0           # frames left that keep them, after a click
        self.rects: dict[str, tuple] = {}   # window name -> (x, y, w, h) as last drawn, logical px
        self.items: dict[str, tuple] = {}   # pass switch -> (x0, y0, x1, y1) as last drawn
        viewer.canvas.add_event_handler(self._on_click, "pointer_down", "pointer_up", order=-100)

    def _on_click(self, e: dict) -> None:
        self._freeze = 3   # imgui takes one button change a frame: the down, the up, and one more

    def _content(self) -> dict:
        v = self.v
        lines = []
        if v.frame is not None:
            st = v.frame.settings
            lines.append((f"{st.width}x{st.height}  eye {v.cam.eye[0]:.0f}, {v.cam.eye[1]:.0f}, "
                          f"{v.cam.eye[2]:.1f} m", None))
        if v.render_s > 0.25:   # slow frames: the next one is on its way while this one shows
            lines.append((f"rendering... ({v.render_s:.1f} s a frame)", YELLOW))
        if v.error:
            lines.append((v.error[:300], RED))
        if v.message:
            lines.append((v.message[:200], None))
        for name, err in v.watcher.errors.items():
            lines.append((f"shader {name} (last good pipeline running): {err}"[:400], RED))
        return {"lines": lines}

    def render(self) -> None:
        self.imgui.render()

    def rebind(self) -> None:
        """Draw with the viewer's new device (after a device loss): a new wgpu backend (pipelines,
        font texture) under the same imgui context, so window state and event handlers stay."""
        from wgpu.utils.imgui.imgui_backend import ImguiWgpuBackend

        imgui.set_current_context(self.imgui._imgui_context)
        self.imgui._backend = ImguiWgpuBackend(self.v.device, self.v.format)
        for tex in imgui.get_platform_io().textures:  # the font atlas lived on the old device
            tex.set_tex_id(0)
            tex.set_status(imgui.ImTextureStatus.want_create)

    def _fit(self, name: str) -> None:
        """Keep the current window inside the display (after its begin()), and note its rect."""
        io = imgui.get_io()
        dw, dh = io.display_size.x, io.display_size.y
        (x, y), (w, h) = imgui.get_window_pos(), imgui.get_window_size()
        nx = min(max(x, 0.0), max(0.0, dw - w))
        ny = min(max(y, 0.0), max(0.0, dh - h))
        if (nx, ny) != (x, y):
            imgui.set_window_pos((nx, ny))
        self.rects[name] = (nx, ny, w, h)

    def gui(self) -> None:
        v = self.v
        io = imgui.get_io()
        dw, dh = io.display_size.x, io.display_size.y
        # text scales with the window: 1 at 1280x720 and up, down to 0.7 (imgui >= 1.92: style)
        scale = max(0.7, min(1.0, dw / 1280.0, dh / 720.0))
        imgui.get_style().font_scale_main = scale
        if self._freeze > 0:
            self._freeze -= 1
        else:
            self.shown = self._content()
        width = max(160.0, min(380.0 * scale, 0.4 * dw))
        tall = max(60.0, dh - 2 * MARGIN)
        imgui.set_next_window_pos((MARGIN, MARGIN), imgui.Cond_.first_use_ever)
        imgui.set_next_window_size((width, 0), imgui.Cond_.first_use_ever)
        imgui.set_next_window_collapsed(dw < 400 or dh < 240, imgui.Cond_.first_use_ever)
        imgui.set_next_window_size_constraints((min(160.0, 0.4 * dw), 0.0), (0.4 * dw, tall))
        imgui.set_next_window_bg_alpha(0.82)
        imgui.begin("atoll")
        self._fit("atoll")
        for text, color in self.shown.get("lines", []):
            _wrapped(text, color)
        # items leave room for their label ("resolution scale" is the longest): nothing is cut
        imgui.push_item_width(-imgui.calc_text_size("resolution scale").x - imgui.get_style().item_inner_spacing.x)
        if imgui.collapsing_header("Frame", imgui.TreeNodeFlags_.default_open):
            self._frame()
        if imgui.collapsing_header("Effects", imgui.TreeNodeFlags_.default_open):
            self._effects()
        if imgui.collapsing_header("Pass settings", imgui.TreeNodeFlags_.default_open if self.settings_open else 0):
            self._settings()
        if imgui.collapsing_header("Inspector", imgui.TreeNodeFlags_.default_open):
            self._inspector()
        imgui.pop_item_width()
        imgui.end()
        # timings in a second window at the top right, folded on small windows
        tw = max(160.0, min(412.0 * scale, 0.4 * dw))
        imgui.set_next_window_pos((max(MARGIN, dw - tw - MARGIN), MARGIN), imgui.Cond_.first_use_ever)
        imgui.set_next_window_size((tw, 0), imgui.Cond_.first_use_ever)
        imgui.set_next_window_collapsed(dw < 1000, imgui.Cond_.first_use_ever)
        imgui.set_next_window_size_constraints((min(160.0, 0.4 * dw), 0.0), (0.4 * dw, tall))
        imgui.set_next_window_bg_alpha(0.82)
        imgui.begin("timing")
        self._fit("timing")
        self._timing()
        imgui.end()

    def _frame(self) -> None:
        v = self.v
        changed, hour = imgui.slider_float("time of day", v.hour, 0.0, 24.0, "%.2f h")
        if changed:
            v.hour = hour
        changed, scale = imgui.slider_float("resolution scale", v.scale, 0.25, 1.0, "%.2f")
        if changed:
            v.scale = scale
        changed, speed = imgui.slider_float("fly speed", v.cam.speed, 1.0, 200.0, "%.0f m/s")
        if changed:
            v.cam.speed = speed
        if self.qualities:
            # what runs: the preset the last frame was rendered with (the renderer's), else the choice
            running = getattr(v.renderer.ctx.inputs.preset, "name", None) or v.quality
            cur = self.qualities.index(running) if running in self.qualities else 0
            self.shown_quality = self.qualities[cur]
            changed, i = imgui.combo("quality", cur, self.qualities)
            if changed:
                v.quality = self.qualities[i]
        else:
            imgui.text_disabled("quality presets: none in this build")
        for i, name in enumerate(v.presets):
            if i:
                imgui.same_line()
            if imgui.small_button(f"{i + 1} {name}"):
                v.use_preset(name)
        if imgui.button("screenshot (P)"):
            v.screenshot()

    def _effects(self) -> None:
        v = self.v
        graph = v.renderer.graph
        if graph is None:
            return
        if not imgui.begin_table("effects", 2):  # two columns: a frame of twenty passes fits 720p
            return
        for p in graph.passes:
            imgui.table_next_column()
            on = p.name not in v.disabled
            if p.required:
                imgui.text_disabled(f"[x] {p.name}")
            else:
                changed, on = imgui.checkbox(p.name, on)
                lo, hi = imgui.get_item_rect_min(), imgui.get_item_rect_max()
                self.items[p.name] = (lo.x, lo.y, hi.x, hi.y)   # where it was drawn (tests, probes)
                if changed:
                    v.set_enabled(p.name, on)
            if imgui.is_item_hovered() and p.purpose:
                imgui.set_tooltip(p.purpose + (" (required)" if p.required else ""))
        imgui.end_table()

    def _settings(self) -> None:
        """The chosen pass's typed settings (graph/declare.py Setting), as widgets within their
        declared range or choices; a change goes into the next frame's --set values."""
        v = self.v
        graph = v.renderer.graph
        if graph is None:
            return
        names = [p.name for p in graph.passes if p.settings]
        cur = names.index(self.settings_pass) if getattr(self, "settings_pass", None) in names else 0
        changed, cur = imgui.combo("pass", cur, names)
        self.settings_pass = names[cur]
        p = next(q for q in graph.passes if q.name == self.settings_pass)
        values = v.renderer.ctx.inputs.params.get(p.name, {})
        for key, st in p.settings.items():
            value = values.get(key, st.default)
            if st.choices is not None:
                labels = [f"{c:g}" for c in st.choices]
                i = next((k for k, c in enumerate(st.choices) if float(c) == float(value)), 0)
                changed, i = imgui.combo(key, i, labels)
                new = st.choices[i]
            elif st.type is bool:
                changed, new = imgui.checkbox(key, bool(value))
            elif st.type is int and st.range:
                changed, new = imgui.slider_int(key, int(value), int(st.range[0]), int(st.range[1]))
            elif st.range:
                changed, new = imgui.slider_float(key, float(value), float(st.range[0]), float(st.range[1]))
            else:
                changed, new = imgui.input_float(key, float(value))
            if imgui.is_item_hovered() and st.doc:
                imgui.set_tooltip(st.doc)
            if changed:
                v.set_param(p.name, key, new)

    def _inspector(self) -> None:
        v = self.v
        graph, ctx = v.renderer.graph, v.renderer.ctx
        if graph is None or not ctx.textures:
            return
        names = list(ctx.textures)
        cur = names.index(v.view.resource) if v.view.resource in names else 0
        fmt = ctx.formats[names[cur]]
        changed, i = imgui.combo("buffer", cur, names)
        if changed:
            v.inspect(names[i])
        res = names[cur]
        fmt = ctx.formats[res]
        t = ctx.textures[res]
        imgui.text_disabled(f"{fmt}  {t.size[0]}x{t.size[1]}" + (f"x{t.size[2]}" if t.size[2] > 1 else "")
                            + f"  by {', '.join(graph.writers.get(res, []))}")
        about = graph.resources[res].about if res in graph.resources else ""
        if about:
            imgui.text_wrapped(about)
        chans = CHANNELS[: channel_count(fmt) + 1] if channel_count(fmt) > 1 else CHANNELS[1:2]
        ci = v.view.channel + 1 if channel_count(fmt) > 1 else 0
        changed, ci = imgui.combo("channel", min(ci, len(chans) - 1), chans)
        if changed:
            v.inspect(res, ci - 1 if channel_count(fmt) > 1 else 0, v.view.layer)
        if t.size[2] > 1:
            changed, layer = imgui.slider_int("layer", v.view.layer, 0, t.size[2] - 1)
            if changed:
                v.inspect(res, v.view.channel, layer)
        modes = list(MODES)
        changed, m = imgui.combo("display", modes.index(v.view.mode), modes)
        if changed:
            v.view.mode = modes[m]
        _, v.view.lo = imgui.input_float("low", v.view.lo, 0.0, 0.0, "%.5g")
        _, v.view.hi = imgui.input_float("high", v.view.hi, 0.0, 0.0, "%.5g")
        if imgui.button("auto range"):
            v.inspect(res, v.view.channel, v.view.layer)
        if v.probe is not None:
            x, y = v.probe["texel"]
            vals = ", ".join(f"{a:.5g}" for a in v.probe["value"])
            imgui.text(f"texel {x}, {y}: {vals}")
        else:
            imgui.text_disabled("value under the cursor: move over the image")

    def _timing(self) -> None:
        v = self.v
        if v.frame is None:
            return
        flags = imgui.TableFlags_.row_bg | imgui.TableFlags_.borders_inner_v | imgui.TableFlags_.sizing_stretch_prop
        if imgui.begin_table("passes", 5, flags):
            for h in ("pass", "GPU ms", "CPU ms", "draws", "triangles"):
                imgui.table_setup_column(h)
            imgui.table_headers_row()
            # frames without readback do not wait for their own timestamps: show the latest
            # frame's that the timestamp ring has read (gpu/timing.py)
            ring = v.renderer.ctx.last_gpu_ms
            for st in v.frame.stats:
                gpu_ms = st.gpu_ms if st.gpu_ms is not None else ring.get(st.name) if st.enabled else None
                imgui.table_next_row()
                imgui.table_next_column()
                (imgui.text if st.enabled else imgui.text_disabled)(st.name)
                imgui.table_next_column()
                imgui.text("-" if gpu_ms is None else f"{gpu_ms:.2f}")
                imgui.table_next_column()
                imgui.text(f"{st.cpu_ms:.2f}")
                imgui.table_next_column()
                imgui.text(str(st.draws))
                imgui.table_next_column()
                imgui.text(f"{st.triangles:,}")
            imgui.end_table()
        tot = v.frame.totals()
        ring_total = sum(v.renderer.ctx.last_gpu_ms.values()) if v.renderer.ctx.last_gpu_ms else None
        total_gpu = tot["gpu_ms"] if tot["gpu_ms"] is not None else ring_total
        gpu = "-" if total_gpu is None else f"{total_gpu:.1f}"
        imgui.text(f"frame: GPU {gpu} ms, CPU {tot['cpu_ms']:.1f} ms, "
                   f"{tot['draw_calls']} draws, {tot['triangles']:,} triangles")
        ft = np.asarray(v.times["frame"], np.float32)
        if ft.size:
            imgui.plot_lines("##frametime", ft, overlay_text=f"frame {np.median(ft):.1f} ms (median)",
                             scale_min=0.0, scale_max=float(max(ft.max(), 1.0)), graph_size=(0, 60))
        for k in ("render", "display", "panel"):
            d = v.times[k]
            if d:
                imgui.same_line() if k != "render" else None
                imgui.text(f"{k} {np.median(np.asarray(d)):.1f}")
        imgui.text_disabled("ms per frame (median): render = frame graph + Python")
