"""atoll next to Panda3D on the same island, same camera, same machine, in one run.

    .venv/bin/python benchmarks/compare_panda3d.py --sizes 640x360,1280x720 --runs 3 --frames 20

Panda3D 1.10 (its own venv in benchmarks/.panda-venv, made on first use) renders atoll's island
heightmap as a GeoMipTerrain (64-cell blocks, like atoll's patches) with a 2048^2 shadow map and
CommonFilters SSAO (16 samples), bloom and volumetric light (32 samples), on llvmpipe through
OpenGL under Xvfb; atoll renders its whole frame (`atoll bench`) at presets medium and very_high (and,
with `--four`, medium cut down to Panda3D's four effects: FOUR_OFF below).
Each configuration runs in its own process, `--runs` times, interleaved (Panda3D, then atoll's
presets, run after run); the table gives medians over the runs of each run's median per-frame
wall time (each frame read back, so it has finished) and of its median per-frame process CPU
time (time.process_time: summed over every thread of the process, i.e. llvmpipe's / lavapipe's
rasteriser threads too; steadier than wall time on a shared machine), and atoll / Panda3D ratios.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
PANDA_VENV = HERE / ".panda-venv"


# `--four`: atoll's frame cut down to what the Panda3D scene has: the terrain, a sea and a sky under
# the sun's shadows, SSAO, bloom (with the exposure and tone curve it needs) and sun shafts.
# Everything else is switched off, and so are the plants (the Panda3D island has none).
FOUR_OFF = ("reflection,point_shadows,terrain_ao,high_clouds,low_clouds,caustics,weapon,particles,fog,"
            "motion_blur,dof,chroma_shift,radial_blur,wet_screen,vignette,ui")
FOUR_ONLY = ["--disable", FOUR_OFF, "--set", "vegetation.density_scale=0"]


def panda_python() -> str:
    py = PANDA_VENV / "bin" / "python"
    if not py.exists():
        print("compare_panda3d: creating benchmarks/.panda-venv with panda3d 1.10.16", file=sys.stderr)
        subprocess.run([sys.executable, "-m", "venv", str(PANDA_VENV)], check=True)
        subprocess.run([str(py), "-m", "pip", "install", "-q", "panda3d==1.10.16"], check=True)
    return str(py)


def x_display() -> tuple[str, subprocess.Popen | None]:
    if os.environ.get("DISPLAY"):
        return os.environ["DISPLAY"], None
    if not shutil.which("Xvfb"):
        raise SystemExit("compare_panda3d: needs an X server for Panda3D's Cg filters: apt-get install xvfb")
    disp = ":%d" % (90 + os.getpid() % 100)
    proc = subprocess.Popen(["Xvfb", disp, "-screen", "0", "1920x1080x24"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    time.sleep(1.0)
    return disp, proc


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="640x360,1280x720")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--camera", default="beach")
    ap.add_argument("--presets", default="medium,very_high")
    ap.add_argument("--json", default=None)
    ap.add_argument("--four", action="store_true",
                    help="also time atoll medium with only Panda3D's four effects (FOUR_ONLY below)")
    ap.add_argument("--src", default=None,
                    help="comma-separated atoll source folders (each put on PYTHONPATH) to compare in the same "
                         "interleaved run, e.g. a before and an after checkout's src/; default: the installed atoll")
    a = ap.parse_args()

    from PIL import Image
    import numpy as np

    from atoll.scene.scene import build_scene

    scene = build_scene(1)
    h = scene.terrain.heights
    zmin, zmax = float(h.min()), float(h.max())
    eye, target = scene.presets[a.camera]
    sun = scene.sun.direction()
    tmp = Path(tempfile.mkdtemp(prefix="atoll-peer-"))
    hm = tmp / "island16.png"
    Image.fromarray(np.round((h - zmin) / (zmax - zmin) * 65535).astype(np.uint16)[::-1]).save(hm)

    py = panda_python()
    disp, xvfb = x_display()
    rows = []
    try:
        for size in a.sizes.split(","):
            w, hh = map(int, size.split("x"))
            srcs = a.src.split(",") if a.src else [None]
            presets = a.presets.split(",") + (["four"] if a.four else [])
            configs = {(f"{p}@{Path(src).resolve().parent.name}" if src and len(srcs) > 1 else p): (p, src)
                       for src in srcs for p in presets}
            panda, atoll = [], {label: [] for label in configs}
            panda_cpu, atoll_cpu = [], {p: [] for p in atoll}
            for run in range(a.runs):
                step = f"compare_panda3d: {size}, run {run + 1} of {a.runs}"
                t0 = time.perf_counter()
                print(f"{step}: Panda3D, {a.frames} frames ...", file=sys.stderr, flush=True)
                out = subprocess.run(
                    [py, str(HERE / "peer_panda3d.py"), "--heightmap", str(hm), f"--zmin={zmin}", f"--zmax={zmax}",
                     # "=": a value starting with "-" would read as an option
                     "--eye=" + ",".join(map(str, eye)), "--target=" + ",".join(map(str, target)),
                     "--sun=" + ",".join(map(str, sun)), "--width", str(w), "--height", str(hh),
                     "--frames", str(a.frames), "--warmup", "5", "--effects", "shadows,ssao,bloom,shafts"],
                    capture_output=True, text=True, env={**os.environ, "DISPLAY": disp}, check=True)
                got = json.loads(out.stdout.strip().splitlines()[-1])
                panda.append(got["median_ms"])
                panda_cpu.append(got["median_cpu_ms"])
                for label, (preset, src) in configs.items():
                    env = {**os.environ, "PYTHONPATH": src} if src else None
                    print(f"{step}: atoll {label}, {a.frames} frames ({time.perf_counter() - t0:.0f} s so far) ...",
                          file=sys.stderr, flush=True)
                    js = tmp / f"atoll-{size}-{label.replace('@', '-')}.json"
                    extra = FOUR_ONLY if preset == "four" else []
                    subprocess.run([sys.executable, "-m", "atoll", "bench", "--width", str(w), "--height", str(hh),
                                    "--camera", a.camera, "--preset", "medium" if preset == "four" else preset,
                                    "--frames", str(a.frames), "--json", str(js), *extra],
                                   capture_output=True, text=True, check=True, env=env)
                    frame = json.loads(js.read_text())["frame"]
                    atoll[label].append(frame["wall_ms"]["median"])
                    atoll_cpu[label].append(frame["process_cpu_ms"]["median"])
            row = {"size": size, "panda3d_ms": statistics.median(panda), "panda3d_cpu_ms": statistics.median(panda_cpu)}
            for preset, values in atoll.items():
                row[f"atoll_{preset}_ms"] = statistics.median(values)
                row[f"ratio_{preset}"] = row[f"atoll_{preset}_ms"] / row["panda3d_ms"]
                row[f"atoll_{preset}_cpu_ms"] = statistics.median(atoll_cpu[preset])
                row[f"cpu_ratio_{preset}"] = row[f"atoll_{preset}_cpu_ms"] / row["panda3d_cpu_ms"]
            rows.append(row)
    finally:
        if xvfb:
            xvfb.terminate()
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"camera {a.camera}; medians of {a.runs} interleaved runs x {a.frames} frames; ms per frame, "
          f"wall / process CPU (all threads)")
    for r in rows:
        parts = [f"{r['size']:>10}  Panda3D {r['panda3d_ms']:7.1f} / {r['panda3d_cpu_ms']:7.1f}"]
        for preset in atoll:
            parts.append(f"atoll {preset} {r[f'atoll_{preset}_ms']:7.1f} (x{r[f'ratio_{preset}']:.2f}) / "
                         f"{r[f'atoll_{preset}_cpu_ms']:7.1f} (x{r[f'cpu_ratio_{preset}']:.2f})")
        print("  ".join(parts))
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()
