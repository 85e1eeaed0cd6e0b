"""GPU ms of the objects, the weapon and the particles; texture encode time and BC memory saved.

    .venv/bin/python benchmarks/materials_costs.py --sizes 1280x720,640x360 --frames 5

Objects are drawn inside the geometry passes (zprepass, main, sun_shadows, point_shadows), so
their cost is the difference of those passes' median GPU ms with and without the objects
(renderer.ctx.inputs.drawables.objects set to None), in the same process and view. The weapon and the
particles are passes of their own.
"""

from __future__ import annotations

import argparse
import statistics
import time

from atoll.api import Renderer, Settings
from atoll.scene.textures import build_textures

HUT_VIEW = dict(eye=(351.1, -120.7, 3.8), look_at=(338.6, -122.3, 2.8))
GEOMETRY = ("sun_shadows", "point_shadows", "zprepass", "main")


def medians(r: Renderer, s: Settings, frames: int) -> dict:
    r.render(s)
    runs = [{st.name: st.gpu_ms for st in r.render(s).stats} for _ in range(frames)]
    return {k: statistics.median(run[k] or 0.0 for run in runs) for k in runs[0]}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="1280x720,640x360")
    ap.add_argument("--frames", type=int, default=5)
    ap.add_argument("--time", default="17:00")
    args = ap.parse_args()
    build_textures.cache_clear()
    t0 = time.perf_counter()
    ts = build_textures()
    print(f"textures: generate {ts.generate_ms:.0f} ms, BC encode {ts.encode_ms:.1f} ms "
          f"(total {1e3 * (time.perf_counter() - t0):.0f} ms); memory {ts.memory()}")
    r = Renderer()
    print(f"adapter: {r.gpu.info['device']} ({r.gpu.info['backend_type']})")
    r.render(Settings(width=64, height=36))
    print(f"objects: {r.ctx.inputs.drawables.objects.report()}")
    for size in args.sizes.split(","):
        w, h = map(int, size.split("x"))
        s = Settings(width=w, height=h, time=args.time, weapon=True, **HUT_VIEW)
        with_objects = medians(r, s, args.frames)
        keep, r.ctx.inputs.drawables.objects = r.ctx.inputs.drawables.objects, None
        without = medians(r, s, args.frames)
        r.ctx.inputs.drawables.objects = keep
        objects = {k: with_objects[k] - without[k] for k in GEOMETRY}
        print(f"{size}: objects {sum(objects.values()):.2f} ms ("
              + ", ".join(f"{k} {v:+.2f}" for k, v in objects.items()) + f"); weapon {with_objects['weapon']:.2f} ms;"
              f" particles {with_objects['particles']:.2f} ms; frame {sum(with_objects.values()):.1f} ms")


if __name__ == "__main__":
    main()
