"""atoll from Python: one Renderer, several frames (a time-lapse of the beach and a depth map).

    python examples/render_views.py                      # 640x360 into out/examples/
    python examples/render_views.py --width 320 --height 180 --out /tmp/views
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import atoll


def main(argv: list[str] | None = None) -> list[Path]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=360)
    ap.add_argument("--out", default="out/examples")
    ap.add_argument("--preset", default=None, help="quality preset (default: the adapter's)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    with atoll.Renderer() as r:        # the island and the pipelines are built once, then reused
        for time in ("07:30", "12:00", "18:15"):
            frame = r.render(atoll.Settings(width=args.width, height=args.height, camera="beach", time=time,
                                            preset=args.preset))
            path = out / f"beach_{time.replace(':', '')}.png"
            frame.save(path)
            written.append(path)
            print(frame)           # <atoll.Frame 640x360 camera=beach time=07:30 on ...: 30 passes, ...>
        depth = r.capture("linear_depth")[..., 0]           # z_view / far, sky = 1.0
        print(f"linear depth: {np.mean(depth < 1.0):.0%} of the pixels hit geometry")
    return written


if __name__ == "__main__":
    main()
