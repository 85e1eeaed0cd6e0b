"""The viewer: a real glfw window under Xvfb driven by synthetic events (tests/viewer_session.py),
its exit without a display, the fly camera's maths, shader hot reload on a crafted pass, and
atoll.show() for notebooks."""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from atoll.api import Settings, run_passes
from atoll.graph import Compute, Pass, Tex, Use, write
from atoll.images import viewable
from atoll.viewer.fly import FlyCamera
from atoll.viewer.hotreload import ShaderWatcher

HERE = Path(__file__).resolve().parent


def _env(**extra):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env.update(extra)
    return env


@pytest.fixture(scope="module")
def xdisplay():
    """A private Xvfb server; its display number comes back through -displayfd."""
    xvfb = shutil.which("Xvfb")
    if not xvfb:
        pytest.skip("Xvfb is not installed (Debian: apt-get install xvfb; .ci/run installs it)")
    r, w = os.pipe()
    proc = subprocess.Popen([xvfb, "-displayfd", str(w), "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                            pass_fds=(w,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(w)
    with os.fdopen(r) as f:
        number = f.readline().strip()
    if not number:
        proc.kill()
        pytest.fail("Xvfb did not start")
    yield f":{number}"
    proc.terminate()
    proc.wait(10)


def test_viewer_in_a_window(xdisplay, tmp_path):
    """Opens, renders, moves with W and the mouse, jumps to a preset with a number key, switches an
    effect off (its outputs go neutral, the frame still renders) and on, shows linear depth as the
    capture's numpy picture, reads the value under the cursor, takes screenshots, closes on Escape."""
    out = tmp_path / "session.json"
    shots = tmp_path / "shots"
    r = subprocess.run([sys.executable, str(HERE / "viewer_session.py"), str(out), str(shots)],
                       env=_env(DISPLAY=xdisplay), capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, r.stderr[-3000:]
    rec = json.loads(out.read_text())
    assert rec["closed"] and rec["frames"] == 18

    # W moved the camera forward (horizontally, along its heading) and nowhere else
    moved = np.subtract(rec["eye1"], rec["eye0"])
    fwd = np.array(rec["forward0"][:2]) / np.linalg.norm(rec["forward0"][:2])
    assert moved[:2] @ fwd > 1.0 and abs(moved[2]) < 1e-9
    assert abs(moved[0] * fwd[1] - moved[1] * fwd[0]) < 1e-6 * np.linalg.norm(moved)
    # dragging 60 px to the right turned it right by 60 x sensitivity
    assert rec["yaw1"] == pytest.approx(rec["yaw0"] - 60 * rec["sensitivity"])
    # key 2 = the second preset
    assert rec["eye2"] == pytest.approx(rec["preset_eye"])

    assert rec["switched"], "no pass could be switched off"
    assert rec["disabled_in_graph"] and rec["error_while_off"] == "" and rec["enabled_again"]
    assert max(rec["on_diff"].values()) > 1 / 255         # while on, the pass wrote something ...
    assert max(rec["neutral_diff"].values()) <= 1 / 255 + 1e-6, rec["neutral_diff"]  # ... off: neutral

    # the value under the cursor is the texel's stored depth
    assert rec["probe"] and rec["probe"]["value"][0] == pytest.approx(rec["depth_at_probe"], rel=1e-6)
    # the inspector's picture of linear depth is the numpy picture of the captured buffer
    shot = np.asarray(Image.open(rec["shot_depth"]))
    assert shot.shape == (270, 480, 3)
    depth = np.load(shots / "depth.npy")
    expected = viewable(depth, "r32float", "depth").astype(int)
    assert rec["view"]["mode"] == "depth"
    assert np.abs(shot[..., 0].astype(int) - expected).max() <= 1
    assert (expected == 255).any() and (expected < 200).any()  # sky and terrain both in view
    frame_png = Path(rec["shot_depth"].replace(".png", "-frame.png"))
    assert Image.open(frame_png).size == (480, 270)

    # with the panel back, the window screenshot shows it over the frame
    panel = np.asarray(Image.open(rec["shot_panel"])).astype(int)
    frame = np.asarray(Image.open(rec["shot_panel"].replace(".png", "-frame.png"))).astype(int)
    covered = np.abs(panel - frame).max(axis=-1) > 8
    assert 0.05 < covered.mean() < 0.95
    assert set(rec["passes"]) >= {"zprepass", "main", "tonemap"}
    assert rec["summary"]["panel"] is not None and rec["summary"]["render"] > 0


def test_atoll_view_command_runs_and_reports_its_timings(xdisplay, tmp_path):
    stats = tmp_path / "stats.json"
    r = subprocess.run([sys.executable, "-m", "atoll", "view", "--frames", "3", "--width", "160", "--height", "90",
                        "--scale", "0.5", "--camera", "sea", "--stats", str(stats)],
                       env=_env(DISPLAY=xdisplay), capture_output=True, text=True, timeout=180, cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    s = json.loads(stats.read_text())
    assert s["frames"] == 3 and s["size"] == [80, 45]
    assert s["frame_totals"]["draw_calls"] > 0 and s["render"] > 0


def test_no_display_is_one_line_and_non_zero():
    r = subprocess.run([sys.executable, "-m", "atoll", "view"], env=_env(), capture_output=True, text=True,
                       timeout=60)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 3 and len(lines) == 1, r.stderr
    assert lines[0].startswith("atoll: error: ") and "display" in lines[0]


def test_unreachable_display_is_one_line_and_non_zero():
    r = subprocess.run([sys.executable, "-m", "atoll", "view"], env=_env(DISPLAY=":4711"),
                       capture_output=True, text=True, timeout=60)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 3 and len(lines) == 1 and "cannot open the display ':4711'" in lines[0], r.stderr


def test_fly_camera_follows_its_heading():
    cam = FlyCamera.looking((10.0, 20.0, 5.0), (10.0, 120.0, 5.0), speed=10.0)
    assert cam.forward() == pytest.approx([0, 1, 0], abs=1e-12)
    assert cam.move({"w"}, 0.5) and cam.eye == pytest.approx([10, 25, 5])
    cam.move({"d"}, 1.0, fast=True)          # right of +Y is +X, Shift = 5x
    assert cam.eye == pytest.approx([60, 25, 5])
    cam.move({"e"}, 0.1)
    assert cam.eye[2] == pytest.approx(6.0)
    assert not cam.move(set(), 1.0)
    cam.turn(0, -1e6)                          # looking up stops short of the pole
    assert cam.pitch == pytest.approx(math.radians(89))
    look = np.subtract(cam.look_at(), cam.eye)
    assert look / np.linalg.norm(look) == pytest.approx(cam.forward())


# -- hot reload: a crafted pass whose WGSL lives in tmp_path -----------------------------------

SHADER = """#include "frame.wgsl"
#include "value.wgsl"
#bindings
@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    if (any(id.xy >= textureDimensions(dst))) { return; }
    _ = frame.cam;  // the pass binds the frame uniforms: a shader that binds them uses them
    textureStore(dst, id.xy, vec4f(textureLoad(src, id.xy, 0).r * SCALE, 0.0, 0.0, 1.0));
}
"""


def _crafted_pass(folder: Path, pass_name: str):
    class Crafted(Pass):
        name = pass_name
        purpose = "test pass for shader hot reload"
        inputs = ("linear_depth",)
        outputs = (Tex(f"{pass_name}_out", "rgba16float", storage=True),)
        programs = {"main": Compute(f"{pass_name}.wgsl", ("frame", Use("linear_depth", "src"),
                                                          write(f"{pass_name}_out", "dst")), grid=f"{pass_name}_out")}

        def source_file(self) -> str:
            return str(folder / "pass.py")

    return Crafted()


def _write(path: Path, text: str) -> None:
    old = path.stat().st_mtime_ns if path.exists() else 0
    path.write_text(text)
    os.utime(path, ns=(old + 10**9, old + 10**9))  # a new mtime even within the clock's resolution


def test_hot_reload_picks_up_changes_and_survives_a_broken_shader(renderer, tmp_path):
    _write(tmp_path / "hot.wgsl", SHADER)
    _write(tmp_path / "value.wgsl", "const SCALE: f32 = 2.0;\n")
    _write(tmp_path / "cold.wgsl", SHADER.replace('#include "value.wgsl"', "const SCALE: f32 = 4.0;"))
    depth = np.full((16, 24), 0.25, np.float32)
    graph = run_passes(renderer, [_crafted_pass(tmp_path, "hot"), _crafted_pass(tmp_path, "cold")],
                       {"linear_depth": (depth, "r32float")}, Settings())
    assert graph.capture("hot_out")[..., 0] == pytest.approx(0.5)
    assert graph.capture("cold_out")[..., 0] == pytest.approx(1.0)
    cold_cache = {k: v for k, v in graph.ctx.cache._items.items() if graph.ctx.cache._owners[k] == "cold"}
    assert cold_cache

    watcher = ShaderWatcher(lambda: graph, interval=0.0)
    assert watcher.poll() == []                                      # first look: nothing changed
    _write(tmp_path / "value.wgsl", "const SCALE: f32 = 3.0;\n")     # an included file
    assert watcher.poll() == ["hot"] and not watcher.errors
    graph.run(graph.ctx)
    assert graph.capture("hot_out")[..., 0] == pytest.approx(0.75)

    _write(tmp_path / "hot.wgsl", SHADER.replace("* SCALE", "* SCALE +"))  # a syntax error
    assert watcher.poll() == ["hot"]
    line = next(i for i, t in enumerate(SHADER.splitlines(), 1) if "* SCALE" in t)
    assert f"hot.wgsl:{line}" in watcher.errors["hot"]               # file and line of the error
    graph.run(graph.ctx)                                             # the last good pipeline runs on
    assert graph.capture("hot_out")[..., 0] == pytest.approx(0.75)

    _write(tmp_path / "hot.wgsl", SHADER.replace("* SCALE", "* SCALE * 2.0"))
    assert watcher.poll() == ["hot"] and "hot" not in watcher.errors
    graph.run(graph.ctx)
    assert graph.capture("hot_out")[..., 0] == pytest.approx(1.5)
    # the other pass's cached pipeline and shader were neither dropped nor rebuilt
    for k, v in cold_cache.items():
        assert graph.ctx.cache._items[k] is v
    assert graph.capture("cold_out")[..., 0] == pytest.approx(1.0)


def test_show_displays_the_frame_inline(renderer):
    import io

    import atoll
    from atoll.viewer import notebook

    notebook._renderer = renderer  # the session's device: no second island build
    shown = atoll.show(width=96, height=54, camera="beach")
    png = Image.open(io.BytesIO(shown._repr_png_()))
    assert png.size == (96, 54)
    assert np.array_equal(np.asarray(png), shown.frame.image[..., :3])
    assert np.asarray(png).std() > 5


def test_viewer_on_an_offscreen_canvas(renderer):
    """The same viewer on rendercanvas's offscreen canvas (the path Jupyter's canvas takes): with
    the panel hidden the window is exactly the output; one channel shows as grey; the panel
    draws over the frame."""
    from rendercanvas.offscreen import RenderCanvas

    from atoll.viewer.app import Viewer

    canvas = RenderCanvas(size=(160, 90))
    v = Viewer(canvas, Settings(width=160, height=90, camera="beach"), renderer=renderer)
    v.show_panel = False
    shown = np.asarray(canvas.draw())[..., :3].astype(int)
    out = renderer.capture("ldr_color")[..., :3].astype(int)
    assert shown.shape == (90, 160, 3) and np.array_equal(shown, out)
    v.inspect("ldr_color", channel=1)
    shown = np.asarray(canvas.draw())[..., :3].astype(int)
    green = renderer.capture("ldr_color")[..., 1].astype(int)
    assert np.abs(shown - green[..., None]).max() <= 1
    v.inspect("ldr_color")
    v.scale, v.hour = 0.5, 6.5                 # resolution scale and time of day from the panel
    shown = np.asarray(canvas.draw())[..., :3].astype(int)
    assert (v.frame.settings.width, v.frame.settings.height, v.frame.settings.time) == (80, 45, "06:30")
    half = renderer.capture("ldr_color")[..., :3].astype(int)
    assert np.array_equal(shown, half.repeat(2, axis=0).repeat(2, axis=1))  # nearest texel upscale
    v.scale = 1.0
    v.show_panel = True
    for _ in range(2):  # imgui lays its windows out on the first frame, draws them on the next
        shown = np.asarray(canvas.draw())[..., :3].astype(int)
    out = renderer.capture("ldr_color")[..., :3].astype(int)
    # a window this small starts with both panels folded to their title bars (the panel fits it)
    covered = (np.abs(shown - out).max(axis=-1) > 8).mean()
    assert 0.03 < covered < 0.3
    canvas.close()


def test_interactive_show_needs_jupyter_rfb(renderer):
    import importlib.util

    from atoll import AtollError, show
    from atoll.viewer import notebook

    if importlib.util.find_spec("jupyter_rfb") is not None:
        pytest.skip("jupyter_rfb is installed: the interactive canvas needs a notebook front end")
    notebook._renderer = renderer
    with pytest.raises(AtollError, match="jupyter_rfb"):
        show(width=64, height=36, interactive=True)


def test_viewer_fits_a_small_window_and_shows_what_runs(xdisplay, tmp_path):
    """640x360, no --preset: the quality combo shows the preset that renders (medium on lavapipe,
    not the list's first), both panel windows lie inside the window and take at most 40 % of its
    width, and a key held 0.6 s moves the camera speed x 0.6 m whatever the frame rate."""
    out = tmp_path / "fit.json"
    r = subprocess.run([sys.executable, str(HERE / "viewer_fit_session.py"), str(out)],
                       env=_env(DISPLAY=xdisplay), capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, r.stderr[-3000:]
    rec = json.loads(out.read_text())
    assert rec["shown_quality"] == rec["running"] and rec["running"] in ("medium", "very_high")
    dw, dh = rec["display"]
    assert (dw, dh) == (640, 360)
    for name, (x, y, w, h) in rec["rects"].items():
        assert x >= 0 and y >= 0 and x + w <= dw + 0.5 and y + h <= dh + 0.5, (name, rec["rects"])
        assert w <= 0.4 * dw + 0.5, (name, w)
    if rec["render_s"] > 0.25:
        assert any(line.startswith("rendering...") for line in rec["lines"]), rec["lines"]
    moved = np.linalg.norm(np.subtract(rec["eye1"], rec["eye0"]))
    held = rec["w_up"] - rec["w_down"]
    assert moved == pytest.approx(rec["speed"] * held, rel=0.1)


def test_a_click_lands_on_the_widget_as_drawn(renderer):
    """A click queued while the panel's content changes (a message of three lines appears before
    the slow next frame) toggles the switch that was under the pointer when the panel was drawn,
    not the one that moved there."""
    from rendercanvas.offscreen import RenderCanvas

    from atoll.viewer.app import Viewer

    canvas = RenderCanvas(size=(640, 360))
    v = Viewer(canvas, Settings(width=640, height=360, camera="beach"), renderer=renderer, scale=0.25)
    for _ in range(2):   # imgui lays its windows out, then draws them
        canvas.draw()
    name = "ssao"
    x0, y0, x1, y1 = v.panel.items[name]
    x, y = (x0 + x1) / 2, (y0 + y1) / 2
    v.message = "a message\nof three lines\nthat pushes the switches down"
    base = {"button": 1, "modifiers": (), "ntouches": 0, "touches": {}}
    canvas.submit_event({**base, "event_type": "pointer_move", "x": x, "y": y, "button": 0, "buttons": ()})
    canvas.submit_event({**base, "event_type": "pointer_down", "x": x, "y": y, "buttons": (1,)})
    canvas.submit_event({**base, "event_type": "pointer_up", "x": x, "y": y, "buttons": ()})
    for _ in range(3):   # imgui takes the move and the press, then the release
        canvas._process_events()   # the offscreen canvas's force_draw() does not poll
        canvas.draw()
    assert v.disabled == {name}
    canvas.draw()        # the click handled, the panel takes its new lines
    assert v.panel.items[name][1] > y1, "the switches did move down afterwards"
    canvas.close()


def test_panel_pass_settings_reach_the_frame(renderer):
    """The panel's pass settings are the passes' declared settings: a change goes into the next
    frame's values (the vignette darkens the corners), the settings section draws for every pass
    that has settings, and an out-of-range value is refused like any --set."""
    from rendercanvas.offscreen import RenderCanvas

    from atoll.errors import UsageError
    from atoll.viewer.app import Viewer

    canvas = RenderCanvas(size=(160, 90))
    v = Viewer(canvas, Settings(width=160, height=90, camera="beach"), renderer=renderer)
    v.show_panel = False
    plain = np.asarray(canvas.draw())[..., :3].astype(int)
    v.set_param("vignette", "amount", 1.0)
    dark = np.asarray(canvas.draw())[..., :3].astype(int)
    assert renderer.ctx.inputs.params["vignette"]["amount"] == 1.0
    assert dark[:4, :4].mean() < 0.5 * plain[:4, :4].mean() and np.abs(dark[45, 80] - plain[45, 80]).max() <= 2
    v.show_panel = True
    v.panel.settings_open = True
    drawn = []
    real = v.panel._settings
    v.panel._settings = lambda: (drawn.append(v.panel.settings_pass), real())[1]
    canvas.set_logical_size(640, 360)               # room for the panel (a tiny window folds it)
    v.scale = 0.25                                  # but render small
    for name in ("ssao", "sun_shadows", "vignette"):   # a choice, an int range, a float range
        v.panel.settings_pass = name
        canvas.draw()                               # its widgets draw without error
    assert {"ssao", "sun_shadows", "vignette"} <= set(drawn)
    with pytest.raises(UsageError, match="vignette.amount"):
        renderer.render(v.settings(160, 90).__class__(**{**v.settings(160, 90).__dict__,
                                                          "params": {"vignette": {"amount": 3.0}}}))
