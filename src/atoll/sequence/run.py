"""`atoll sequence`: a camera path rendered to DIR/frame_NNNNN.png, resumable, on one process or Ray.

Frames already in DIR are kept and skipped; the chunk rule (plan.py) makes the frames rendered
now identical to the ones a single uninterrupted run would have written. DIR/sequence.json
records what the frames were made from (the path file, fps, chunking, frame settings); a resume
with anything different stops with an error instead of mixing two sequences in one folder.
"""

from __future__ import annotations

import hashlib
import json
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..errors import UsageError
from ..images import atomic_output, write_png
from .path import CameraPath
from .plan import CHUNK, WARMUP, Run, frame_settings, plan_runs, render_run


@dataclass
class Job:
    path: CameraPath
    path_text: str               # the path file's text (its hash goes into sequence.json)
    fps: float
    frames: range
    out: Path
    base: object                 # api.Settings: everything but the camera, which the path gives
    chunk: int = CHUNK
    warmup: int = WARMUP

    def file(self, n: int) -> Path:
        return self.out / f"frame_{n:05d}.png"

    def settings(self, run: Run) -> list:
        return frame_settings(self.base, self.path, self.fps, run)

    def manifest(self) -> dict:
        base = {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self.base).items()}
        return {"path_sha256": hashlib.sha256(self.path_text.encode()).hexdigest(), "fps": self.fps,
                "chunk": self.chunk, "warmup": self.warmup, "settings": base}


@dataclass
class Report:
    written: list[int] = field(default_factory=list)
    kept: int = 0
    rendered: int = 0            # frames rendered, warm-up included
    retries: int = 0             # Ray: runs sent again after a worker failed
    workers: int = 0             # Ray: workers used (0: this process)
    startup_s: float = 0.0       # device (or Ray cluster and workers) ready
    busy_s: float = 0.0          # rendering (Ray: summed over the workers, as they timed it)
    wall_s: float = 0.0

    def line(self, job: Job) -> str:
        fpm = len(self.written) / (self.wall_s - self.startup_s) * 60 if self.written and self.wall_s > self.startup_s else 0.0
        where = f" on {self.workers} Ray workers" if self.workers else ""
        extra = f", {self.retries} retried" if self.retries else ""
        return (f"wrote {len(self.written)} frames to {job.out}, kept {self.kept}, rendered {self.rendered} "
                f"(warm-up included){where}{extra}: {fpm:.1f} frames/min after {self.startup_s:.1f} s start-up, "
                f"rendering {self.busy_s:.1f} s, total {self.wall_s:.1f} s")


class Progress:
    """One updating stderr line on a terminal (frames, frames per second, time left); silent otherwise."""

    def __init__(self, total: int, stream=None):
        self.total, self.done, self.t0 = total, 0, None
        self.stream = stream or sys.stderr
        self.live = bool(getattr(self.stream, "isatty", lambda: False)())

    def start(self) -> None:
        self.t0 = time.perf_counter()

    def step(self, n: int) -> None:
        self.done += 1
        if not self.live or self.t0 is None:
            return
        el = time.perf_counter() - self.t0
        rate = self.done / el if el > 0 else 0.0
        left = (self.total - self.done) / rate if rate > 0 else 0.0
        self.stream.write(f"\ratoll: frame {n} ({self.done}/{self.total})  {rate:.2f} frames/s  "
                          f"{int(left // 60)}:{int(left % 60):02d} left ")
        self.stream.flush()

    def close(self) -> None:
        if self.live and self.done:
            self.stream.write("\n")
            self.stream.flush()


def prepare_out(job: Job) -> list[int]:
    """Create DIR, check sequence.json against this job, drop stale temporaries; the frames to render."""
    try:
        job.out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise UsageError(f"--out {job.out}: cannot create ({e.strerror or e})") from None
    manifest = job.out / "sequence.json"
    mine = job.manifest()
    if manifest.exists():
        try:
            theirs = json.loads(manifest.read_text())
        except (OSError, ValueError):
            theirs = None
        if theirs != json.loads(json.dumps(mine)):
            differ = sorted(k for k in mine if not isinstance(theirs, dict) or theirs.get(k) != json.loads(json.dumps(mine[k])))
            raise UsageError(f"--out {job.out}: holds frames of another sequence (sequence.json differs in "
                             f"{', '.join(differ) or 'format'}); choose another folder or empty this one")
    for stale in job.out.glob(".frame_*.png.*.tmp"):   # a killed run's half-written frame
        stale.unlink(missing_ok=True)
    with atomic_output(manifest) as tmp:
        tmp.write_text(json.dumps(mine, indent=2))
    return [n for n in job.frames if not job.file(n).exists()]


def run_sequence(job: Job, adapter: str | None = None, ray_address: str | None = None,
                 workers: int | None = None, stream=None) -> Report:
    t0 = time.perf_counter()
    needed = prepare_out(job)
    report = Report(kept=len(job.frames) - len(needed))
    runs = plan_runs(needed, job.chunk, job.warmup)
    report.rendered = sum(len(r.frames) for r in runs)
    progress = Progress(len(needed), stream)

    def save(n: int, image) -> None:
        write_png(job.file(n), image)
        report.written.append(n)
        progress.step(n)

    try:
        if runs and ray_address is not None:
            from .ray_pool import render_on_ray  # Ray only when asked for: its import alone takes seconds

            render_on_ray(job, runs, save, report, adapter=adapter, address=ray_address, workers=workers,
                          started=progress.start)
        elif runs:
            from ..api import Renderer

            renderer = Renderer(adapter)
            report.startup_s = time.perf_counter() - t0
            progress.start()
            for run in runs:
                frames = render_run(renderer, job.settings(run), run)
                while True:
                    t = time.perf_counter()
                    item = next(frames, None)
                    report.busy_s += time.perf_counter() - t
                    if item is None:
                        break
                    save(*item)
    finally:
        progress.close()
    report.wall_s = time.perf_counter() - t0
    return report
