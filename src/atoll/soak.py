"""A long run in one process: every effect on, the camera moving, the time of day advancing, dt
set (eye adaptation, motion blur from the last camera), memory sampled along the way.

benchmarks/soak.py runs it for thousands of frames and prints the curve; tests/test_soak.py runs a
short version. Growth is measured from the first sample after warm-up to the last one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .api import Renderer, Settings
from .memory import MemorySample, sample

EFFECTS = {"dof": {"amount": 0.6}, "chroma_shift": {"amount": 1.5}, "radial_blur": {"amount": 0.2},
           "wet_screen": {"amount": 0.5, "auto": 0.0}, "ui": {"hud": 1, "timings": 1}}


def frame_settings(i: int, width: int, height: int, fps: float = 30.0) -> Settings:
    """Frame i of the soak: a circle around the island at 60..100 m, the sun from 06:00 on by a
    minute every 4 frames (wrapping at 18:00), seconds advancing by dt."""
    a = i * 0.01
    eye = (300.0 * math.cos(a), 300.0 * math.sin(a), 80.0 + 20.0 * math.sin(a * 3))
    minutes = 6 * 60 + (i // 4) % (12 * 60)
    return Settings(width=width, height=height, eye=eye, look_at=(0.0, 0.0, 10.0), time=f"{minutes // 60:02d}:{minutes % 60:02d}",
                    seconds=i / fps, dt=1 / fps, params={k: dict(v) for k, v in EFFECTS.items()},
                    snow=0.5, weapon=True)


@dataclass
class SoakResult:
    samples: list[MemorySample]
    seconds: float

    def growth(self, after: int) -> dict:
        """Growth from the first sample at or after frame `after` to the last one."""
        base = next(s for s in self.samples if s.frame >= after)
        last = self.samples[-1]
        return {"host_mb": (last.host_rss - base.host_rss) / 2**20, "gpu_objects": last.gpu_objects - base.gpu_objects,
                "gpu_mb": (last.gpu_bytes - base.gpu_bytes) / 2**20,
                "cache_entries": last.cache_entries - base.cache_entries, "from": base.frame, "to": last.frame}


def run(frames: int, at: tuple[int, ...], width: int = 64, height: int = 36, renderer: Renderer | None = None,
        progress=None) -> SoakResult:
    """Render `frames` frames; sample memory after each frame count in `at` (and before frame 1)."""
    import time

    r = renderer or Renderer()
    marks = set(at) | {frames}
    samples = [sample(0)]
    t0 = time.perf_counter()
    for i in range(1, frames + 1):
        r.render(frame_settings(i, width, height), readback=i in marks)
        if i in marks:
            samples.append(sample(i, r.ctx))
            if progress:
                progress(samples[-1])
    return SoakResult(samples, time.perf_counter() - t0)
