"""How the frame's cost grows with resolution and with vegetation density ([perf] item 4).

    .venv/bin/python benchmarks/scaling.py --frames 5 --camera beach

One renderer, preset medium; for each output size (vegetation at 1x) and each vegetation density
(1x, 4x, 16x at 640x360) the median frame wall time and GPU ms over `--frames` frames after a
warm-up, plus triangles and draw calls, and each row's ratio to the first row of its table.
"""

from __future__ import annotations

import argparse
import statistics

from atoll.api import Renderer, Settings


def measure(r: Renderer, s: Settings, frames: int) -> dict:
    r.render(s)
    fs = [r.render(s) for _ in range(frames)]
    t = [f.totals() for f in fs]
    return {"wall_ms": statistics.median(x["wall_ms"] for x in t),
            "gpu_ms": statistics.median(x["gpu_ms"] for x in t) if t[0]["gpu_ms"] is not None else None,
            "triangles": t[-1]["triangles"], "draw_calls": t[-1]["draw_calls"]}


def table(title: str, rows: list[tuple[str, dict]]) -> None:
    print(f"\n{title}")
    print(f"  {'':<12}{'wall ms':>10}{'x':>7}{'GPU ms':>10}{'triangles':>12}{'draws':>7}")
    base = rows[0][1]["wall_ms"]
    for label, m in rows:
        gpu = f"{m['gpu_ms']:10.1f}" if m["gpu_ms"] is not None else f"{'n/a':>10}"
        print(f"  {label:<12}{m['wall_ms']:10.1f}{m['wall_ms'] / base:7.2f}{gpu}{m['triangles']:12d}{m['draw_calls']:7d}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=5)
    ap.add_argument("--camera", default="beach")
    ap.add_argument("--sizes", default="320x180,640x360,1280x720,1920x1080")
    ap.add_argument("--densities", default="1,4,16")
    a = ap.parse_args()
    r = Renderer()
    print(f"adapter: {r.gpu.info['device']}; camera {a.camera}; preset medium; medians of {a.frames} frames")
    rows = []
    for size in a.sizes.split(","):
        w, h = map(int, size.split("x"))
        rows.append((size, measure(r, Settings(width=w, height=h, camera=a.camera, quality="medium"), a.frames)))
    table("by output size (vegetation 1x)", rows)
    rows = []
    for d in a.densities.split(","):
        s = Settings(width=640, height=360, camera=a.camera, quality="medium",
                     params={"vegetation": {"density_scale": float(d)}})
        rows.append((f"{d}x", measure(r, s, a.frames)))
    table("by vegetation density (640x360)", rows)


if __name__ == "__main__":
    main()
