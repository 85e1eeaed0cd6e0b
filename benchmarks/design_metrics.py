"""What the declarative passes changed, measured: GPU plumbing lines per pass, the frame's
texture memory at 1280x720, and the frame time at 640x360, for this tree and (optionally) an
older checkout of atoll, in the same run.

    .venv/bin/python benchmarks/design_metrics.py [--baseline /path/to/old/checkout] [--frames 5]

Plumbing lines: lines of a pass's Python files that build or bind GPU objects by hand (bind
group entries, layouts, samplers, buffers, pipelines, their uploads), counted by pattern.
Frame time: median wall ms of `--frames` renders of the beach camera after one warm-up frame,
each tree in its own process, alternating, `--runs` times.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent

PLUMBING = re.compile(
    r'"binding"\s*:|"resource"\s*:|create_bind_group|get_bind_group_layout|create_sampler|params_buffer|'
    r"uniform_buffer|linear_sampler|Dispatch\(|create_buffer|write_buffer|create_compute_pipeline|"
    r"create_render_pipeline|create_pipeline_layout|set_bind_group|dispatch_workgroups|create_shader_module|"
    r"ctx\.shader\(|layout=")


def plumbing(tree: Path) -> dict[str, int]:
    """{pass folder: plumbing lines} over src/atoll/passes/*/*.py."""
    out = {}
    for folder in sorted((tree / "src/atoll/passes").iterdir()):
        if not folder.is_dir() or folder.name.startswith("_"):
            continue
        n = 0
        for f in folder.glob("*.py"):
            n += sum(1 for line in f.read_text().splitlines() if PLUMBING.search(line.split("#")[0]))
        out[folder.name] = n
    return out


PROBE = r"""
import json, statistics, sys, time
from atoll.api import Renderer, Settings
from atoll.frame import presets
r = Renderer()
r.render(Settings(width=1280, height=720, camera="beach"))
g = r.graph
if hasattr(r.ctx, "inputs"):   # this tree: presets are settings; pooled textures counted once
    mem = g.texture_bytes(r.ctx, 1280, 720)
    n = len({id(t) for t in r.ctx.textures.values()})
else:                          # before the declared passes
    mem = g.texture_bytes(r.ctx, 1280, 720, presets.get(r.ctx.preset.name).resources)
    n = len(r.ctx.textures)
s = Settings(width=640, height=360, camera="beach")
r.render(s)
times = []
for _ in range(int(sys.argv[1])):
    t = time.perf_counter(); r.render(s); times.append((time.perf_counter() - t) * 1e3)
print(json.dumps({"texture_mib": mem / 2**20, "textures": n, "frame_ms": statistics.median(times)}))
"""


def probe(tree: Path, frames: int) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree / "src")}
    out = subprocess.run([sys.executable, "-c", PROBE, str(frames)], env=env, capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(f"design_metrics: error: probe of {tree} failed: {out.stderr.strip().splitlines()[-1]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", type=Path, help="an older checkout to compare with")
    ap.add_argument("--frames", type=int, default=5)
    ap.add_argument("--runs", type=int, default=2)
    a = ap.parse_args()
    trees = {"this": HERE} | ({"baseline": a.baseline.resolve()} if a.baseline else {})
    for name, tree in trees.items():
        p = plumbing(tree)
        vals = sorted(p.values())
        print(f"{name}: plumbing lines per pass folder: median {statistics.median(vals):g}, total {sum(vals)} "
              f"over {len(vals)} folders", flush=True)
    results: dict[str, list] = {k: [] for k in trees}
    for run in range(a.runs):
        for name, tree in trees.items():
            print(f"run {run + 1}/{a.runs}: {name} ...", flush=True)
            results[name].append(probe(tree, a.frames))
    for name, rs in results.items():
        ms = statistics.median(r["frame_ms"] for r in rs)
        print(f"{name}: texture memory at 1280x720 {rs[0]['texture_mib']:.1f} MiB in {rs[0]['textures']} textures; "
              f"frame at 640x360 (beach, medium) median {ms:.1f} ms")
    if a.baseline:
        t = statistics.median(r["frame_ms"] for r in results["this"])
        b = statistics.median(r["frame_ms"] for r in results["baseline"])
        print(f"frame time ratio this / baseline: {t / b:.3f}")


if __name__ == "__main__":
    main()
