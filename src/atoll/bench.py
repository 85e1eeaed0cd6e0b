"""`atoll bench`: the frame's cost, pass by pass, over N frames after a warm-up.

Reports medians and spreads (min..max) of GPU ms (timestamp queries, where offered) and CPU encode
ms per pass, the frame's total, draw calls, triangles, peak GPU memory (textures + buffers that
wgpu-py accounts for) and peak host memory (RSS), and the adapter. Numbers are for comparison
within one run on one machine: these machines are noisy, so report ratios against a baseline.
"""

from __future__ import annotations

import json
import math
import resource
import statistics
import sys
import time
from dataclasses import replace

from .api import Renderer, Settings
from .memory import gpu_bytes as _gpu_bytes


def _progress(i: int, n: int, stream) -> None:
    """A bar redrawn in place on a terminal; one closing line otherwise (logs, CI)."""
    if not stream.isatty():
        if i == n:
            stream.write(f"atoll bench: {n} frames timed\n")
        return
    width = 30
    done = int(width * i / max(n, 1))
    stream.write(f"\ratoll bench: [{'#' * done}{'.' * (width - done)}] {i}/{n} frames")
    if i == n:
        stream.write("\n")
    stream.flush()


class _nothing:
    def __enter__(self):
        return None

    def __exit__(self, *exc):
        return None


def run(settings: Settings, frames: int = 20, warmup: int = 2, adapter: str | None = None,
        renderer: Renderer | None = None, progress=sys.stderr, sync: bool = False) -> dict:
    """sync: also time every pass alone (submitted and waited for), in alternate frames, as
    `sync_ms`; the plain frames keep the whole-frame wall time honest."""
    if renderer is None:
        from .progress import FirstFrameStatus

        with FirstFrameStatus(progress) if progress else _nothing() as status:   # the slow first frame
            r = Renderer(adapter, progress=status)
            for k in range(warmup):
                if status:
                    status(f"warm-up frame {k + 1} of {warmup}")
                r.render(settings)
            r.progress = None
    else:
        r = renderer
        for _ in range(warmup):
            r.render(settings)
    peak_gpu = _gpu_bytes()
    results, synced, process_cpu = [], [], []
    t0 = time.perf_counter()
    for i in range(frames):
        if progress:
            _progress(i, frames, progress)
        s_i = replace(settings, seconds=settings.seconds + i / 30.0)
        c0 = time.process_time()    # the whole process: lavapipe's threads as well as Python
        results.append(r.render(s_i))
        process_cpu.append((time.process_time() - c0) * 1e3)
        if sync:
            synced.append(r.render(s_i, sync=True))
        peak_gpu = max(peak_gpu, _gpu_bytes())
    if progress:
        _progress(frames, frames, progress)
    elapsed = time.perf_counter() - t0

    def summary(values):
        values = [v for v in values if v is not None]
        if not values:
            return None
        return {"median": statistics.median(values), "min": min(values), "max": max(values)}

    names = [s.name for s in results[0].stats]
    passes = []
    for k, name in enumerate(names):
        st = [f.stats[k] for f in results]
        passes.append({"name": name, "enabled": st[0].enabled, "gpu_ms": summary([s.gpu_ms for s in st]),
                       "cpu_ms": summary([s.cpu_ms for s in st]),
                       "sync_ms": summary([f.stats[k].sync_ms for f in synced]) if synced else None,
                       "sync_cpu_ms": summary([f.stats[k].sync_cpu_ms for f in synced]) if synced else None,
                       "draw_calls": st[-1].draws, "triangles": st[-1].triangles})
    totals = [f.totals() for f in results]
    return {
        "settings": {"width": settings.width, "height": settings.height, "camera": settings.camera or "overview",
                     "seed": settings.seed, "time": settings.time, "disable": list(settings.disable)},
        "adapter": r.gpu.info,
        "frames": frames,
        "passes": passes,
        "frame": {"gpu_ms": summary([t["gpu_ms"] for t in totals]), "cpu_ms": summary([t["cpu_ms"] for t in totals]),
                  "wall_ms": summary([t["wall_ms"] for t in totals]),
                  "process_cpu_ms": summary(process_cpu),
                  "draw_calls": totals[-1]["draw_calls"], "triangles": totals[-1]["triangles"]},
        "fps_wall": frames / elapsed if elapsed > 0 else None,
        "peak_gpu_mib": peak_gpu / 2**20,
        "peak_host_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


def _fmt(s, key="median") -> str:
    return f"{s[key]:8.2f}" if s else f"{'n/a':>8}"


def table(result: dict) -> str:
    a = result["adapter"]
    st = result["settings"]
    lines = [f"atoll bench: {st['width']}x{st['height']} camera {st['camera']}, {result['frames']} frames, "
             f"{a['device']} ({a['backend_type']})",
             f"{'pass':<16}{'GPU ms':>8}{'(min':>8}{'max)':>8}{'CPU ms':>8}{'sync ms':>9}{'sync cpu':>9}{'draws':>7}"
             f"{'triangles':>11}"]
    for p in result["passes"]:
        g = p["gpu_ms"]
        sync = "".join(f"{p[k]['median']:9.2f}" if p.get(k) else f"{'-':>9}" for k in ("sync_ms", "sync_cpu_ms"))
        lines.append(f"{p['name'] + ('' if p['enabled'] else ' (off)'):<16}{_fmt(g)}{_fmt(g, 'min')}{_fmt(g, 'max')}"
                     f"{_fmt(p['cpu_ms'])}{sync}{p['draw_calls']:7d}{p['triangles']:11d}")
    f = result["frame"]
    lines.append(f"{'frame':<16}{_fmt(f['gpu_ms'])}{_fmt(f['gpu_ms'], 'min')}{_fmt(f['gpu_ms'], 'max')}"
                 f"{_fmt(f['cpu_ms'])}{'':>18}{f['draw_calls']:7d}{f['triangles']:11d}")
    if any(p.get("sync_ms") for p in result["passes"]):
        lines.append("sync ms: each pass submitted alone and waited for (wall time; lavapipe's timestamps can "
                     "charge a compute pass to a later pass); sync cpu: the same run's process CPU ms, summed over "
                     "lavapipe's threads (steadier than wall time on a shared machine)")
    lines.append(f"wall per frame {f['wall_ms']['median']:.1f} ms, process CPU {f['process_cpu_ms']['median']:.1f} ms "
                 f"(medians, incl. image readback); "
                 f"peak GPU memory {result['peak_gpu_mib']:.0f} MiB; peak host memory {result['peak_host_mib']:.0f} MiB")
    return "\n".join(lines)


def write_json(result: dict, path) -> None:
    from .io_safety import atomic_output

    with atomic_output(path) as tmp:   # whole or absent (a full disk, a signal)
        tmp.write_text(json.dumps(result, indent=2))


def _orbit(settings: Settings, camera, degrees: float, i: int) -> Settings:
    """The camera's eye turned about its target by `degrees` x i around the vertical: a flight
    that moves the eye every frame (so nothing kept for a still camera applies)."""
    (ex, ey, ez), target = camera.eye, camera.target
    a = math.radians(degrees * i)
    dx, dy = ex - target[0], ey - target[1]
    moved = (target[0] + math.cos(a) * dx - math.sin(a) * dy, target[1] + math.sin(a) * dx + math.cos(a) * dy, ez)
    return replace(settings, eye=tuple(float(v) for v in moved), look_at=tuple(float(v) for v in target))


def throughput(settings: Settings, frames: int = 30, warmup: int = 3, adapter: str | None = None,
               renderer: Renderer | None = None, orbit: float = 0.0) -> dict:
    """Frames per second and the main thread's Python (CPU) ms per frame in a steady loop with
    no readback: nothing in a frame waits for the GPU (timestamps come from the ring), so on a
    real GPU this is the rate Python can feed it. The loop ends with one wait for the GPU, so
    the frame rate counts finished frames. `orbit` > 0 moves the eye every frame (degrees a
    frame about the camera's target), the viewer's case; 0 keeps the camera still (the wind,
    waves and clouds move either way)."""
    r = renderer or Renderer(adapter)
    for _ in range(warmup):
        r.render(settings, readback=False)
    r.graph.wait(r.ctx)   # drain the warm-up frames
    camera = r.ctx.inputs.camera
    cpu = []
    t0 = time.perf_counter()
    for i in range(frames):
        s = _orbit(settings, camera, orbit, i + 1) if orbit else settings
        c0 = time.thread_time()
        r.render(replace(s, seconds=settings.seconds + i / 30.0), readback=False)
        cpu.append((time.thread_time() - c0) * 1e3)
    r.graph.wait(r.ctx)   # every frame finished
    elapsed = time.perf_counter() - t0
    return {"frames": frames, "fps": frames / elapsed, "wall_ms": elapsed * 1e3 / frames,
            "python_ms": {"median": statistics.median(cpu), "min": min(cpu), "max": max(cpu)},
            "settings": {"width": settings.width, "height": settings.height, "camera": settings.camera or "overview",
                         "orbit_deg": orbit},
            "adapter": r.gpu.info}


def throughput_table(result: dict) -> str:
    st, p = result["settings"], result["python_ms"]
    return (f"atoll bench --throughput: {st['width']}x{st['height']} camera {st['camera']}, {result['frames']} frames "
            f"without readback{', eye orbiting %g deg a frame' % st['orbit_deg'] if st.get('orbit_deg') else ''}, "
            f"{result['adapter']['device']}\n"
            f"{result['fps']:.2f} frames per second ({result['wall_ms']:.1f} ms a frame); Python (main thread CPU) "
            f"{p['median']:.2f} ms a frame (median; {p['min']:.2f}..{p['max']:.2f})")
