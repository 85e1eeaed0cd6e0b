"""Sequence throughput: frames per minute of `atoll sequence` in one process and on a local Ray
cluster, and the time Ray adds per frame.

    PYTHONPATH=src .venv/bin/python benchmarks/sequence_throughput.py --width 640 --height 360 --frames 48

Each mode runs the real command in a fresh process on the same path and chunk rule, into an empty
folder. `start-up` is until the device (Ray: the cluster and every worker's device) is ready, as
the command reports it; frames/min counts the written frames over the wall time after it (the
first frame's scene set-up, textures and impostors, is inside, in every mode and every worker).
Ray's overhead per frame: with 1 worker, the time after start-up not spent rendering (the
workers time their renders) minus the same in one process (where it is the PNG writing), per
frame: the scheduling, the Settings sent and the image sent back; the wall-time difference is
printed too (noisy on a shared machine). On a machine with few cores, workers
compete for them (and lavapipe itself renders on several threads): 2 workers on 2 cores cannot
double the throughput.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PATH = Path(__file__).parents[1] / "examples" / "beach_path.toml"  # 2 s: stretched to the frames asked for


def run(args, extra: list[str], tmp: Path, name: str) -> dict:
    out = tmp / name
    cmd = [sys.executable, "-m", "atoll", "sequence", "--path", str(tmp / "path.toml"), "--out", str(out),
           "--frames", f"0:{args.frames}", "--fps", str(args.fps), "--width", str(args.width),
           "--height", str(args.height), "--chunk", str(args.chunk), "--warmup", str(args.warmup), *extra]
    if args.preset:
        cmd += ["--preset", args.preset]
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if r.returncode:
        sys.exit(f"{name}: {r.stderr.strip()}")
    line = r.stderr.strip().splitlines()[-1]
    startup = float(re.search(r"after ([\d.]+) s start-up", line).group(1))
    rendered = int(re.search(r"rendered (\d+)", line).group(1))
    busy = float(re.search(r"rendering ([\d.]+) s", line).group(1))
    work = wall - startup
    return {"mode": name, "wall_s": wall, "startup_s": startup, "after_s": work, "rendered": rendered,
            "busy_s": busy, "fpm": args.frames / work * 60, "line": line}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=360)
    ap.add_argument("--frames", type=int, default=48)
    ap.add_argument("--fps", type=float, default=24.0)
    ap.add_argument("--chunk", type=int, default=12, help="small enough that the frames split over workers")
    ap.add_argument("--warmup", type=int, default=3)
    ap.add_argument("--preset", default=None, help="default: the adapter's (medium on lavapipe)")
    ap.add_argument("--workers", default="1,2", help="Ray worker counts to run (comma-separated)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="atoll-seq-bench-") as tmp:
        tmp = Path(tmp)
        # the example's key times scaled so that the path lasts exactly the frames asked for
        scale = args.frames / args.fps / 2.0
        text = re.sub(r"(?m)^time = ([\d.]+)", lambda m: f"time = {float(m.group(1)) * scale}", PATH.read_text())
        (tmp / "path.toml").write_text(text)
        rows = [run(args, [], tmp, "single")]
        for w in (int(x) for x in args.workers.split(",") if x):
            rows.append(run(args, ["--ray", "--workers", str(w)], tmp, f"ray x{w}"))
    print(f"{args.frames} frames at {args.width}x{args.height}, chunk {args.chunk} + {args.warmup} warm-up, "
          f"preset {args.preset or 'default'}, {os.cpu_count()} CPUs")
    print(f"{'mode':<9} {'wall s':>7} {'start-up s':>10} {'after s':>8} {'rendering s':>11} {'rendered':>8} {'frames/min':>10}")
    for r in rows:
        print(f"{r['mode']:<9} {r['wall_s']:7.1f} {r['startup_s']:10.1f} {r['after_s']:8.1f} {r['busy_s']:11.1f} "
              f"{r['rendered']:8d} {r['fpm']:10.1f}")
    single = rows[0]
    outside = lambda r: (r["after_s"] - r["busy_s"]) / args.frames * 1e3  # ms per frame not spent rendering
    print(f"one process: {outside(single):.0f} ms per frame outside rendering (PNG writing, the loop)")
    for r in rows[1:]:
        if r["mode"] == "ray x1":
            print(f"Ray, 1 worker: {outside(r):.0f} ms per frame outside rendering, i.e. Ray adds "
                  f"{outside(r) - outside(single):.0f} ms per frame (Settings out, the image back, scheduling); "
                  f"{(r['after_s'] - single['after_s']) / args.frames * 1e3:.0f} ms per frame by wall time; "
                  f"start-up {r['startup_s'] - single['startup_s']:.1f} s more")

if __name__ == "__main__":
    main()
