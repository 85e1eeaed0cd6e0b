"""Viewer frame times: `atoll view` in a real window at 1280x720 and 640x360, every effect on and
every effect off (all passes of the frame graph but the skeleton's depth prepass, sky, main pass
and resolve), with the panel shown and hidden. Prints medians (ms) of the frames after a warm-up.

    DISPLAY=:1 .venv/bin/python benchmarks/viewer_times.py [--frames 30] [--json out/viewer_times.json]

frame: draw to draw (what a user sees), render: the frame graph and the viewer's Python before it,
display: the screen pass + value probe, with the wait for the window's next image, panel: building
and drawing the imgui panel (with its submit). Wall times follow the machine's load; the
main-thread CPU times (Python and wgpu encoding, lavapipe's rasteriser threads excluded) barely do.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from atoll import viewer
from atoll.api import Renderer, Settings
from atoll.frame.frame import build_passes

SKELETON = ("zprepass", "sky", "main")


def run(renderer, size, disable, panel: bool, frames: int, warmup: int = 5) -> dict:
    def step(v):
        if v.frames == 0 and not panel:
            v.show_panel = False
        if v.frames == warmup:  # drop the first frames (allocation, pipeline builds)
            for d in v.times.values():
                d.clear()

    v = viewer.run(Settings(width=size[0], height=size[1], camera="beach", disable=disable),
                   frames=frames + warmup, on_frame=step, renderer=renderer)
    out = v.summary()
    out["gpu_ms"] = out.get("frame_totals", {}).get("gpu_ms")
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    renderer = Renderer()
    # effects off: the skeleton frame (depth prepass, sky, main pass, resolve) and nothing else
    off = tuple(p.name for p in build_passes() if not p.required and p.name not in SKELETON)
    rows = []
    for size in ((1280, 720), (640, 360)):
        for label, disable in (("all on", ()), ("effects off", off)):
            for panel in (True, False):
                r = run(renderer, size, disable, panel, args.frames)
                r.update(size=list(size), effects=label, panel_shown=panel)
                rows.append(r)
                print(f"{size[0]}x{size[1]} {label:<11} panel {'on ' if panel else 'off'}: frame {r['frame']:.1f}"
                      f"  render {r['render']:.1f}  display {r['display']:.2f}  panel {r['panel']:.2f}"
                      f"  (last frame GPU {r['gpu_ms'] or float('nan'):.1f}) ms; main-thread CPU: render "
                      f"{r['cpu_render']:.1f} display {r['cpu_display']:.2f} panel {r['cpu_panel']:.2f} ms", flush=True)
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()
