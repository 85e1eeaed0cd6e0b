"""Which frames a sequence renders, in which runs, and with which Settings.

Determinism rule (why runs look like this): passes carry state from one frame to the next: eye
adaptation (passes/luminance), the previous camera of motion blur (passes/motion_blur), the low
cloud impostors re-rendered only when the view has turned enough (passes/low_clouds/low_clouds.py). So
that a frame's image never depends on how the range was split over processes or resumed, frames
are grouped in fixed chunks on the absolute frame grid (frames [k*chunk, (k+1)*chunk), the same
grid whatever --frames says), and every chunk is rendered the same way: on a renderer whose
history is reset (Renderer.reset_history), from `warmup` frames before the chunk's first frame
(never before frame 0), the first of them a single frame (Settings.dt None: adapted at once), each
later one with dt = 1/fps. The warm-up frames are rendered but not written. A frame's pixels are
then a function of its chunk alone, which the single-process run, a resumed run and every Ray
worker render identically: the outputs are bit-identical (tests/test_sequence.py checks it).

The cost: the adapted luminance forgets everything before the chunk's warm-up, so a fast
brightness change shortly before a chunk boundary can step the exposure there (what is left of
a mismatch at the warm-up's start is exp(-speed * warmup / fps) of it: 0.61 at the defaults and
24 fps, speed 1/s), and warm-up frames add warmup / chunk (25 %) to the render time, plus a graph
rebuild per chunk. Motion blur needs one frame of history and always has it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace

import numpy as np

from ..errors import UsageError
from ..scene.sun import format_time
from .path import CameraPath

CHUNK = 48      # frames per chunk: 2 s at 24 fps
WARMUP = 12     # warm-up frames before each chunk: 0.5 s at 24 fps, warm-up cost 25 %


@dataclass(frozen=True)
class Run:
    """Frames first..last rendered in order on one Renderer; `write` (ascending) are saved."""

    first: int
    write: tuple[int, ...]

    @property
    def last(self) -> int:
        return self.write[-1]

    @property
    def frames(self) -> range:
        return range(self.first, self.last + 1)


def parse_frames(text: str, fps: float, path: CameraPath) -> range:
    """--range A:B: frames A..B-1 (B exclusive, as in Python); `A:` runs to the path's end."""
    m = re.fullmatch(r"\s*(\d+)\s*:\s*(\d*)\s*", text or "")
    if not m:
        raise UsageError(f"--range {text!r}: expected A:B (frames A to B-1, e.g. 0:48) or A: (to the path's end)")
    last_on_path = int(np.floor(path.end * fps + 1e-6))
    a = int(m.group(1))
    b = int(m.group(2)) if m.group(2) else last_on_path + 1
    if b <= a:
        raise UsageError(f"--range {text!r}: B must be greater than A (B is exclusive)")
    if a / fps < path.start - 1e-9:
        raise UsageError(f"--range {text!r}: frame {a} at {a / fps:g} s is before the path starts ({path.start:g} s)")
    if b - 1 > last_on_path:
        raise UsageError(f"--range {text!r}: frame {b - 1} at {(b - 1) / fps:g} s is past the path's end "
                         f"({path.end:g} s; the last frame at {fps:g} fps is {last_on_path})")
    return range(a, b)


def plan_runs(needed, chunk: int = CHUNK, warmup: int = WARMUP) -> list[Run]:
    """The runs that render `needed` frames under the chunk rule (module docstring)."""
    needed = np.unique(np.asarray(list(needed), np.int64))
    runs = []
    for k in np.unique(needed // chunk):
        write = needed[needed // chunk == k]
        runs.append(Run(max(0, int(k) * chunk - warmup), tuple(int(n) for n in write)))
    return runs


def frame_settings(base, path: CameraPath, fps: float, run: Run) -> list:
    """One Settings per frame of the run: the camera, time of day, focus and field of view from
    the path at n / fps, animation time base.seconds + n / fps, dt None for the run's first frame."""
    frames = np.array(run.frames, np.float64)
    s = path.sample(frames / fps)
    out = []
    for i, n in enumerate(run.frames):
        params = {k: dict(v) for k, v in base.params.items()}
        if s.focus is not None:  # a focus in the path turns depth of field on (amount 1 unless given)
            params.setdefault("dof", {}).setdefault("amount", 1.0)
            params["dof"]["focus"] = float(s.focus[i])
        out.append(replace(
            base, camera=None, eye=tuple(float(x) for x in s.position[i]),
            look_at=tuple(float(x) for x in s.look_at[i]),
            time=format_time(float(s.hours[i])) if s.hours is not None else base.time,
            fov=float(s.fov[i]) if s.fov is not None else base.fov,
            seconds=base.seconds + n / fps, dt=None if n == run.first else 1.0 / fps,
            camera_from=None, camera_velocity=None, params=params))
    return out


def render_run(renderer, settings: list, run: Run, check=None):
    """Render a run's frames in order, from a renderer without history; yield (frame number, (H, W, 3) uint8) for those it writes.
    `check(n)` is called before each frame (the Ray worker's failure hook)."""
    write = set(run.write)
    renderer.reset_history()

    def checked():   # the hook runs as each frame is submitted
        for n, s in zip(run.frames, settings):
            if check:
                check(n)
            yield s

    # Two frames in flight: frame n + 1 is encoded and submitted before frame n's image is read.
    for n, frame in zip(run.frames, renderer.render_many(checked(), write=lambda k: run.frames[k] in write)):
        if n in write:
            yield n, np.ascontiguousarray(frame.image[..., :3])
