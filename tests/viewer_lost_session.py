"""Drives `atoll view` under Xvfb and destroys its GPU device mid-run (device.destroy()): the
viewer must say so, make a new device and go on rendering. Writes what it saw as JSON to argv[1].
Run by tests/test_robust.py, not pytest."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from atoll import viewer
from atoll.api import Settings

out_json = Path(sys.argv[1])
rec: dict = {}


def step(v):
    f = v.frames
    if f == 2 and "device0" not in rec:         # (the failed draw does not count: frame 2 comes again)
        rec["before"] = float(v.renderer.capture("ldr_color").std())
        rec["device0"] = id(v.device)
        v.device.destroy()                        # the device is gone from here on
    elif f == 6 and "resets" not in rec:
        rec["resets"] = v.device_resets
        rec["message"] = v.message
        rec["error"] = v.error
        rec["new_device"] = id(v.device) != rec["device0"] and v.device is v.renderer.gpu.device
        img = v.renderer.capture("ldr_color")
        rec["after"] = float(img.std())
        rec["after_mean"] = float(np.asarray(img, np.float64).mean())
        v.canvas.submit_event({"event_type": "key_down", "key": "Escape", "modifiers": ()})


v = viewer.run(Settings(width=160, height=90, camera="beach"), on_frame=step)
rec["frames"] = v.frames
rec["closed"] = v.canvas.get_closed()
out_json.write_text(json.dumps(rec))
