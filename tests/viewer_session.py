"""Drives `atoll view` in a real glfw window (under the Xvfb that test_viewer.py starts): synthetic
key and mouse events through the canvas's event queue, an effect switched off and on, a buffer
inspected, screenshots; writes what it saw as JSON to argv[1]. Run by test_viewer.py, not pytest."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from atoll import viewer
from atoll.api import Settings
from atoll.graph.pass_base import DEPTH_STENCIL
from atoll.gpu.textures import readable

out_json, shots = Path(sys.argv[1]), Path(sys.argv[2])
W, H = 480, 270
rec: dict = {"steps": []}


def key(v, name, down=True):
    v.canvas.submit_event({"event_type": "key_down" if down else "key_up", "key": name, "modifiers": ()})


def pointer(v, kind, x, y, buttons=()):
    v.canvas.submit_event({"event_type": kind, "x": float(x), "y": float(y), "button": 1,
                           "buttons": buttons, "modifiers": ()})


def switchable(v):
    """A pass to switch off, chosen from the graph at run time: not required, and every texture it
    creates is readable colour data (so its neutral value can be checked)."""
    for p in v.renderer.graph.passes:
        if p.required or not p.creates or p.name in v.disabled:
            continue
        if all(t.format != DEPTH_STENCIL and readable(t.format) and t.layers == 1 for t in p.creates):
            return p
    return None


def neutral_diff(v, neutral: dict) -> dict:
    """Per resource: the largest distance of its contents from its neutral value."""
    out = {}
    for name, value in neutral.items():
        raw = v.renderer.capture(name)
        a = raw.astype(np.float64) / (255.0 if raw.dtype == np.uint8 else 1.0)
        out[name] = float(np.abs(a - np.asarray(value)[: a.shape[-1]]).max())
    return out


def step(v):
    f = v.frames
    rec["steps"].append(f)
    if f == 0:
        key(v, "Tab")                              # hide the panel: the camera gets the mouse
    elif f == 1:
        rec["eye0"] = v.cam.eye.tolist()
        rec["forward0"] = v.cam.forward().tolist()
        key(v, "w")
    elif f == 4:
        key(v, "w", down=False)
    elif f == 5:
        rec["eye1"] = v.cam.eye.tolist()
        rec["yaw0"] = v.cam.yaw
        pointer(v, "pointer_down", 200, 100)
        pointer(v, "pointer_move", 260, 100, (1,))
        pointer(v, "pointer_up", 260, 100)
    elif f == 6:
        rec["yaw1"] = v.cam.yaw
        rec["sensitivity"] = v.cam.sensitivity
        key(v, "2")
        key(v, "2", down=False)
    elif f == 7:
        from atoll.scene.scene import build_scene

        name = v.presets[1]
        rec["preset"] = name
        rec["preset_eye"] = list(build_scene(v.base.seed, v.base.sun()).presets[name][0])
        rec["eye2"] = v.cam.eye.tolist()
        p = switchable(v)
        rec["switched"] = p.name if p else None
        if p:
            v.set_enabled(p.name, False)
            rec["neutral"] = {t.name: list(t.neutral) for t in p.creates}
            rec["on_diff"] = neutral_diff(v, rec["neutral"])
    elif f == 9:
        p = rec["switched"]
        rec["disabled_in_graph"] = bool(p) and p in v.renderer.graph.disabled
        rec["error_while_off"] = v.error
        rec["neutral_diff"] = neutral_diff(v, rec.get("neutral", {}))
        if p:
            v.set_enabled(p, True)
    elif f == 11:
        rec["enabled_again"] = rec["switched"] not in v.renderer.graph.disabled
        v.inspect("linear_depth")
        pointer(v, "pointer_move", 300, 150)
    elif f == 13:
        rec["probe"] = {"texel": list(v.probe["texel"]), "value": v.probe["value"].tolist()} if v.probe else None
        rec["view"] = {"mode": v.view.mode, "lo": v.view.lo, "hi": v.view.hi}
        v.screenshot()
    elif f == 14:
        depth = v.renderer.capture("linear_depth")
        np.save(shots / "depth.npy", depth)
        if rec["probe"]:
            x, y = rec["probe"]["texel"]
            rec["depth_at_probe"] = float(depth[y, x, 0])
        rec["shot_depth"] = str(v.shots[0])
        key(v, "Tab")                              # the panel back
        v.inspect("ldr_color")
    elif f == 15:
        key(v, "p")                                # written at the end of frame 16
    elif f == 17:
        rec["shot_panel"] = str(v.shots[2]) if len(v.shots) > 2 else None
        rec["passes"] = [p.name for p in v.renderer.graph.passes]
        rec["summary"] = v.summary()
        key(v, "Escape")


v = viewer.run(Settings(width=W, height=H, camera="overview"), screenshot_dir=shots, on_frame=step)
rec["frames"] = v.frames
rec["closed"] = v.canvas.get_closed()
out_json.write_text(json.dumps(rec))
