"""The report's scale ([perf] item 3): Python encode cost of 2000 distinct objects per frame.

    .venv/bin/python benchmarks/scale_scene.py --frames 10 --clutter 2000

One renderer; for the default scene and the scene with `--clutter N`, the median over `--frames`
frames (after a warm-up) of
- objects ms: Python time inside ObjectsDrawable.draw summed over every geometry pass of the frame
  (numpy cull of every object per view, the indirect upload, the draw call),
- encode ms: the whole frame's Python encode time (every pass's CPU ms),
- draws / objects drawn / triangles of the objects, and the frame's triangles and wall time.
The baseline in the same run is the same objects drawn one `draw_indexed` per record from Python
(the path for adapters without indirect-first-instance): the ratio is what multi-draw-indirect
saves. Sizes are small on purpose: encode cost does not depend on the output size.
"""

from __future__ import annotations

import argparse
import statistics

from atoll.api import Renderer, Settings


def measure(r: Renderer, s: Settings, frames: int, indirect: bool) -> dict:
    r.render(s)
    r.ctx.inputs.drawables.objects.indirect_first_instance = indirect and r.gpu.has("indirect-first-instance")
    rows = []
    for _ in range(frames):
        f = r.render(s, readback=False)
        o = r.ctx.inputs.drawables.objects
        d = [sum(v[i] for v in o.drawn.values()) for i in range(3)]
        rows.append({"objects_ms": sum(o.encode_ms.values()), "encode_ms": sum(st.cpu_ms for st in f.stats),
                     "wall_ms": f.wall_ms, "draws": d[0], "drawn": d[1], "object_tris": d[2],
                     "frame_tris": f.totals()["triangles"]})
    r.ctx.inputs.drawables.objects.indirect_first_instance = r.gpu.has("indirect-first-instance")
    return {k: statistics.median(x[k] for x in rows) for k in rows[0]}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--clutter", type=int, default=2000)
    ap.add_argument("--camera", default="overview")
    ap.add_argument("--width", type=int, default=320)
    ap.add_argument("--height", type=int, default=180)
    ap.add_argument("--preset", default="medium")
    a = ap.parse_args()
    r = Renderer()
    print(f"adapter: {r.gpu.info.get('device', r.gpu.info)}; {a.width}x{a.height}, camera {a.camera}, "
          f"preset {a.preset}, median of {a.frames} frames")
    print(f"  {'scene':<16}{'path':<10}{'objects ms':>11}{'x':>6}{'encode ms':>11}{'draws':>8}{'objects':>9}"
          f"{'obj tris':>11}{'frame tris':>12}{'wall ms':>9}")
    for clutter in (0, a.clutter):
        s = Settings(width=a.width, height=a.height, camera=a.camera, quality=a.preset, clutter=clutter)
        base = None
        for path, indirect in (("direct", False), ("indirect", True)):
            m = measure(r, s, a.frames, indirect)
            base = base or m["objects_ms"]
            print(f"  {f'clutter {clutter}':<16}{path:<10}{m['objects_ms']:11.2f}{m['objects_ms'] / base:6.2f}"
                  f"{m['encode_ms']:11.1f}{m['draws']:8.0f}{m['drawn']:9.0f}{m['object_tris']:11.0f}"
                  f"{m['frame_tris']:12.0f}{m['wall_ms']:9.0f}")


if __name__ == "__main__":
    main()
