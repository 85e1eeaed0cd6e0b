"""The numbers of issue #21 [look-sky] for the four camera presets at several hours.

    PYTHONPATH=src .venv/bin/python benchmarks/look_sky.py [--width 640 --height 360] [--times 06:30,12:00,17:30,19:30]

Per view: the open sea's median blue / red (LDR), the horizon's step (mean luminance of the 3 sea
rows just below the horizon over the 3 sky rows just above it), the beach's luma p5..p95, the
brightest cloud (LDR luma p99.9 of the sky, the sun excluded), and at noon the zenith's blue / red
50 degrees from the sun and the reflection's worst per-channel error against the sky model.
The metrics themselves live in tests/look_metrics.py (the tests assert them at 320x180).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from look_metrics import frame_metrics, reflection_error, zenith_blue_red  # noqa: E402

from atoll.api import Renderer, Settings  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=360)
    ap.add_argument("--times", default="06:30,12:00,17:30,19:30")
    ap.add_argument("--cameras", default="overview,beach,summit,sea")
    a = ap.parse_args()
    with Renderer() as r:
        for t in a.times.split(","):
            for cam in a.cameras.split(","):
                m = frame_metrics(r, Settings(width=a.width, height=a.height, camera=cam, time=t))
                print(f"{t} {cam:8s} " + "  ".join(f"{k}={v:.3f}" if isinstance(v, float) else f"{k}={v}"
                                                    for k, v in m.items()), flush=True)
        print(f"12:00 zenith blue/red 50 deg from the sun: {zenith_blue_red(r, a.width, a.height):.3f}")
        print(f"12:00 sea: reflection vs sky model, worst channel error: {reflection_error(r, a.width, a.height):.3f}")


if __name__ == "__main__":
    main()
