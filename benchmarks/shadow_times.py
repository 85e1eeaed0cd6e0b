"""Wall and process-CPU ms of the shadow passes (and the prepass and main pass for scale): each
pass of a rendered frame re-encoded alone, submitted and waited for, median of 5.

    .venv/bin/python benchmarks/shadow_times.py --cameras beach,overview --sizes 1280x720,640x360

Why not the frame's GPU timestamps: on lavapipe a compute pass's end timestamp is written before
its dispatch has run, so the mask (and other compute passes) read ~0 ms and the time lands on a
later pass. The terrain VSM is forced to re-render here (the frame skips it while the sun stands).
"""

from __future__ import annotations

import argparse
import statistics
import time

import wgpu

from atoll.api import Renderer, Settings

PASSES = ("sun_shadows", "point_shadows", "terrain_vsm", "shadow_mask", "zprepass", "main")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cameras", default="beach,overview")
    ap.add_argument("--sizes", default="1280x720,640x360")
    ap.add_argument("--time", default="16:00")
    args = ap.parse_args()
    r = Renderer()
    dev = r.gpu.device
    probe = dev.create_buffer(size=16, usage=wgpu.BufferUsage.COPY_SRC | wgpu.BufferUsage.COPY_DST)
    print(f"adapter: {r.gpu.info['device']} ({r.gpu.info['backend_type']}); wall/cpu ms, median of 5")
    for cam in args.cameras.split(","):
        for size in args.sizes.split(","):
            w, h = map(int, size.split("x"))
            for _ in range(2):  # warm-up: allocation, pipelines, shader JIT
                r.render(Settings(width=w, height=h, camera=cam, time=args.time))
            ctx = r.ctx
            timer, ctx.timer = ctx.timer, None
            out = {}
            for p in r.graph.passes:
                if p.name not in PASSES:
                    continue
                wall, cpu = [], []
                for _ in range(5):
                    if hasattr(p, "key"):
                        p.key = None  # the terrain VSM's cache: measure the re-render
                    ctx.current = p.name
                    dev.queue.read_buffer(probe, 0, 16)
                    t0, c0 = time.perf_counter(), time.process_time()
                    enc = dev.create_command_encoder()
                    p.encode(ctx, enc)
                    dev.queue.submit([enc.finish()])
                    dev.queue.read_buffer(probe, 0, 16)  # waits for the GPU
                    wall.append((time.perf_counter() - t0) * 1e3)
                    cpu.append((time.process_time() - c0) * 1e3)
                out[p.name] = (statistics.median(wall), statistics.median(cpu))
            ctx.timer, ctx.current = timer, ""
            print(f"{cam:9s} {size:9s} " + "  ".join(f"{k} {a:.1f}/{b:.1f}" for k, (a, b) in out.items()), flush=True)


if __name__ == "__main__":
    main()
