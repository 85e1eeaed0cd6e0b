"""Median per-pass GPU and CPU ms of the frame, in one process, after a warm-up frame.

    .venv/bin/python benchmarks/frame_times.py --sizes 1280x720,640x360 --frames 7 --camera overview

Also prints terrain generation time and the process's peak RSS. (`atoll bench`, from the [perf]
issue, grows out of this.)
"""

from __future__ import annotations

import argparse
import resource
import statistics
import time

from atoll.api import Renderer, Settings
from atoll.scene.terrain import generate_island


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="1280x720,640x360")
    ap.add_argument("--frames", type=int, default=7)
    ap.add_argument("--camera", default="overview")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()

    gen = []
    for _ in range(3):
        t0 = time.perf_counter()
        generate_island(args.seed)
        gen.append(time.perf_counter() - t0)
    print(f"terrain generation: median {statistics.median(gen):.2f} s over {len(gen)}")

    r = Renderer()
    print(f"adapter: {r.gpu.info['device']} ({r.gpu.info['backend_type']})")
    for size in args.sizes.split(","):
        w, h = map(int, size.split("x"))
        s = Settings(width=w, height=h, camera=args.camera, seed=args.seed)
        r.render(s)  # warm-up: allocation, pipelines
        frames = [r.render(s) for _ in range(args.frames)]
        names = [st.name for st in frames[0].stats]
        print(f"\n{w}x{h} {args.camera}, median of {args.frames} frames")
        print(f"  {'pass':<14}{'GPU ms':>9}{'CPU ms':>9}{'draws':>7}{'triangles':>11}")
        for i, n in enumerate(names):
            g = [f.stats[i].gpu_ms for f in frames if f.stats[i].gpu_ms is not None]
            c = statistics.median(f.stats[i].cpu_ms for f in frames)
            gs = f"{statistics.median(g):9.2f}" if g else f"{'n/a':>9}"
            st = frames[0].stats[i]
            print(f"  {n:<14}{gs}{c:9.2f}{st.draws:7d}{st.triangles:11d}")
        wall = statistics.median(f.wall_ms for f in frames)
        gpu = [f.totals()["gpu_ms"] for f in frames if f.totals()["gpu_ms"] is not None]
        print(f"  {'frame':<14}{statistics.median(gpu) if gpu else float('nan'):9.2f}"
              f"   wall {wall:.1f} ms (render() incl. readback of the image)")
    print(f"\npeak RSS: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")


if __name__ == "__main__":
    main()
