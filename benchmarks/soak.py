"""Soak: N frames in one process (every pass doing its work: every effect on, the camera moving
toward the sun, the time of day advancing, dt set), host RSS and live GPU objects/bytes sampled along the way; prints the curve and exits 1
if anything grew past its bound after the warm-up.

    PYTHONPATH=src .venv/bin/python benchmarks/soak.py --frames 2000 --width 64 --height 36

Bounds (after warm-up): no more live GPU objects, no more GPU bytes, no more pipeline-cache
entries, and host RSS growth per frame within --host-mb-per-frame (allocator noise: lavapipe's threads and numpy's
temporaries leave freed memory in the process's malloc arenas).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "src"))

from atoll import soak  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--frames", type=int, default=2000)
    ap.add_argument("--width", type=int, default=64)
    ap.add_argument("--height", type=int, default=36)
    ap.add_argument("--at", default="100,650,1000,2000", help="frame counts to sample at")
    ap.add_argument("--warmup", type=int, default=650,
                    help="growth is measured from this frame's sample on (default 650: the camera's first orbit, "
                         "over which the vegetation-instance and HUD buffers grow to fit the largest view)")
    ap.add_argument("--host-mb-per-frame", type=float, default=0.2,
                    help="allowed host RSS growth per frame after warm-up (MB; a shader variant kept per frame is ~0.7)")
    ap.add_argument("--json", default=None, help="also write the samples as JSON")
    a = ap.parse_args(argv)
    at = tuple(sorted({int(x) for x in a.at.split(",") if int(x) <= a.frames} | {a.warmup}))
    print(f"{'frame':>6} {'host MB':>9} {'GPU objects':>12} {'GPU MB':>9} {'cache':>6}", flush=True)

    def show(s):
        d = s.to_dict()
        print(f"{s.frame:>6} {d['host_rss_mb']:>9.1f} {s.gpu_objects:>12} {d['gpu_mb']:>9.2f} {s.cache_entries:>6}",
              flush=True)

    result = soak.run(a.frames, at, a.width, a.height, progress=show)
    if result.idle:
        print(f"soak: passes that did no work in some frame: {result.idle}", file=sys.stderr)
    g = result.growth(a.warmup)
    per_frame = g["host_mb"] / max(g["to"] - g["from"], 1)
    print(f"{a.frames} frames at {a.width}x{a.height} in {result.seconds:.0f} s; growth from frame {g['from']} "
          f"to {g['to']}: host {g['host_mb']:+.1f} MB ({per_frame:+.3f} MB/frame), GPU objects {g['gpu_objects']:+d}, GPU {g['gpu_mb']:+.3f} MB, "
          f"cache entries {g['cache_entries']:+d}")
    if a.json:
        Path(a.json).write_text(json.dumps({"samples": [s.to_dict() for s in result.samples], "growth": g, "host_mb_per_frame": per_frame,
                                            "seconds": result.seconds}, indent=2))
    over = [what for what, bad in (("GPU objects", g["gpu_objects"] > 0), ("GPU bytes", g["gpu_mb"] > 0),
                                   ("pipeline cache", g["cache_entries"] > 0), ("host RSS", per_frame > a.host_mb_per_frame))
            if bad]
    if over:
        print(f"soak: grew past its bound: {', '.join(over)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
