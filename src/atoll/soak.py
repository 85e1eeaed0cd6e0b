"""A long run in one process: every effect on, the camera moving, the time of day advancing, dt
set (eye adaptation, motion blur from the last camera), memory sampled along the way.

benchmarks/soak.py runs it for thousands of frames and prints the curve; tests/test_soak.py runs a
short version. Growth is measured from the first sample after warm-up to the last one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .api import Renderer, Settings
from .memory import MemorySample, sample

EFFECTS = {"dof": {"amount": 0.6}, "chroma_shift": {"amount": 1.5}, "radial_blur": {"amount": 0.2},
           "wet_screen": {"amount": 0.5, "auto": 0.0, "since": 0.0, "duration": 1e6}, "ui": {"hud": 1, "timings": 1},
           "vignette": {"amount": 0.3}}


def frame_settings(i: int, width: int, height: int, fps: float = 30.0) -> Settings:
    """Frame i of the soak: a circle around the island at 60..100 m looking toward
    the sun (so the sun shafts run), the sun from 15:00 on by a minute every 4 frames (wrapping at
    17:30), seconds advancing by dt, the camera's velocity given (motion blur), every
    off-by-default effect on (depth of field, chroma shift, radial blur, wet screen, vignette, snow, HUD,
    weapon): every pass does its work in every frame (idle_passes() says which did not)."""
    a = i * 0.01
    eye = np.array([300.0 * math.cos(a), 300.0 * math.sin(a), 80.0 + 20.0 * math.sin(a * 3)])
    minutes = 15 * 60 + (i // 4) % (150)
    time = f"{minutes // 60:02d}:{minutes % 60:02d}"
    sun = Settings(time=time).sun().direction()
    flat = np.array([sun[0], sun[1], 0.0]) / max(float(np.hypot(sun[0], sun[1])), 1e-6)
    pitch = min(math.asin(float(sun[2])), math.radians(20.0))  # the sun within the view's upper half
    look_at = eye + 200.0 * (math.cos(pitch) * flat + np.array([0.0, 0.0, math.sin(pitch)]))
    velocity = 300.0 * 0.01 * fps * np.array([-math.sin(a), math.cos(a), 0.0])   # d eye / d frame, per second
    return Settings(width=width, height=height, eye=tuple(float(x) for x in eye),
                    look_at=tuple(float(x) for x in look_at), time=time, seconds=i / fps, dt=1 / fps,
                    params={k: dict(v) for k, v in EFFECTS.items()}, snow=0.5, weapon=True,
                    camera_velocity=tuple(float(x) for x in velocity))


def idle_passes(r: Renderer) -> list[str]:
    """The passes that did no work in the renderer's last frame (disabled, or skipped by their
    own condition: the sun shafts with the sun off screen, motion blur with a still camera, an
    effect at amount 0)."""
    # a declared pass says itself whether it works this frame (graph/pass_base.py Pass.active)
    out = [s.name for s in r.last.stats if not s.enabled]
    out += [p.name for p in r.graph.passes if p.name not in out and not p.active(r.ctx)]
    return out


@dataclass
class SoakResult:
    samples: list[MemorySample]
    seconds: float
    idle: dict = field(default_factory=dict)   # pass -> frames in which it did no work (idle_passes)

    def growth(self, after: int) -> dict:
        """Growth from the first sample at or after frame `after` to the last one."""
        base = next(s for s in self.samples if s.frame >= after)
        last = self.samples[-1]
        return {"host_mb": (last.host_rss - base.host_rss) / 2**20, "gpu_objects": last.gpu_objects - base.gpu_objects,
                "gpu_mb": (last.gpu_bytes - base.gpu_bytes) / 2**20,
                "cache_entries": last.cache_entries - base.cache_entries, "jit_maps": last.jit_maps - base.jit_maps,
                "from": base.frame, "to": last.frame}


def run(frames: int, at: tuple[int, ...], width: int = 64, height: int = 36, renderer: Renderer | None = None,
        progress=None) -> SoakResult:
    """Render `frames` frames; sample memory after each frame count in `at` (and before frame 1)."""
    import time

    r = renderer or Renderer()
    marks = set(at) | {frames}
    samples = [sample(0)]
    t0 = time.perf_counter()
    idle: dict[str, int] = {}
    for i in range(1, frames + 1):
        r.render(frame_settings(i, width, height), readback=i in marks)
        for name in idle_passes(r):
            idle[name] = idle.get(name, 0) + 1
        if i in marks:
            samples.append(sample(i, r.ctx))
            if progress:
                progress(samples[-1])
    return SoakResult(samples, time.perf_counter() - t0, idle)
