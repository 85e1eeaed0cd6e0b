"""Drives `atoll view` in a 640x360 window with no --preset (under test_viewer.py's Xvfb): records
the quality the combo shows and the renderer runs, the panel windows' rectangles against the
window, the "rendering..." line, and how far a key held for a measured time moved the camera.
Writes JSON to argv[1]. Run by test_viewer.py, not pytest."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from atoll import viewer
from atoll.api import Settings

out_json = Path(sys.argv[1])
rec: dict = {}


def key(v, name, down=True, at=None):
    e = {"event_type": "key_down" if down else "key_up", "key": name, "modifiers": ()}
    if at is not None:
        e["time_stamp"] = at
    v.canvas.submit_event(e)


def step(v):
    f = v.frames
    if f == 2:
        rec["shown_quality"] = getattr(v.panel, "shown_quality", None)
        rec["running"] = v.renderer.ctx.inputs.preset.name
        rec["rects"] = {k: list(r) for k, r in v.panel.rects.items()}
        rec["display"] = list(v.canvas.get_logical_size())
        rec["lines"] = [t for t, _ in v.panel.shown.get("lines", [])]
        rec["render_s"] = v.render_s
        rec["eye0"] = v.cam.eye.tolist()
        rec["speed"] = v.cam.speed
        rec["w_down"] = time.perf_counter()
        key(v, "w", at=rec["w_down"])
        time.sleep(0.6)            # a slow frame: the key is held through it
        rec["w_up"] = time.perf_counter()
        key(v, "w", down=False, at=rec["w_up"])
    elif f == 4:
        rec["eye1"] = v.cam.eye.tolist()
        key(v, "Escape")


v = viewer.run(Settings(width=640, height=360, camera="beach"), scale=0.25, on_frame=step)
rec["frames"] = v.frames
out_json.write_text(json.dumps(rec))
