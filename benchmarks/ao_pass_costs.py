"""Cost of the AO passes as process CPU time (lavapipe's threads + encoding), pass by pass.

lavapipe's timestamps attribute a compute pass's work to a neighbouring pass when compute passes
follow each other, and wall time on a shared 2-core machine swings with other processes; CPU time
of this process is steadier. The frame runs the z-prepass, then the AO passes added one at a time;
the differences of the median frame CPU time are the passes' costs.

    .venv/bin/python benchmarks/ao_pass_costs.py 1280 720 [camera] ['{"ssao": {"taps": 8}}']
"""

from __future__ import annotations

import json
import statistics
import sys
import time

from atoll.api import Renderer, Settings, run_passes
from atoll.frame.frame import _pass
from atoll.draw.terrain import TerrainDrawable, sea_mesh, upload_mesh
from atoll.scene.scene import SEA_EXTENT, island

PASSES = [("zprepass", "ZPrepass"), ("ssao", "SsaoPass"), ("ssao_blur", "SsaoBlurPass"),
          ("terrain_ao", "TerrainAoPass")]


def main() -> None:
    w, h = int(sys.argv[1]), int(sys.argv[2])
    cam = sys.argv[3] if len(sys.argv) > 3 else "beach"
    params = json.loads(sys.argv[4]) if len(sys.argv) > 4 else {}
    r = Renderer()
    t = island(1)
    sv, si = sea_mesh(SEA_EXTENT)
    terrain = TerrainDrawable(upload_mesh(r.gpu.device, t.vertices, t.indices, "terrain"),
                         upload_mesh(r.gpu.device, sv, si, "sea"))
    cpu = {}
    for k in range(1, len(PASSES) + 1):
        names = [n for n, _ in PASSES[:k]]
        s = Settings(camera=cam, params={p: v for p, v in params.items() if p in names})
        g = run_passes(r, [_pass(*p) for p in PASSES[:k]], {}, s, size=(w, h), terrain=terrain)
        times = []
        for _ in range(9):
            c0 = time.process_time()
            g.run(g.ctx)
            g.capture("linear_depth")   # waits for the frame
            times.append((time.process_time() - c0) * 1e3)
        cpu[names[-1]] = statistics.median(times)
    prev, out = 0.0, {}
    for name, v in cpu.items():
        out[name] = round(v - prev, 1)
        prev = v
    print(f"{w}x{h} {cam} {params or ''} cpu-ms per pass: {out}")


if __name__ == "__main__":
    main()
