"""Camera path files (TOML) and their interpolation.

    # fly-by.toml: one [[keyframe]] table per key, in time order
    [[keyframe]]
    time = 0.0                   # seconds from the start of the path
    position = [120.0, -300.0, 40.0]
    look_at = [0.0, 0.0, 10.0]
    time_of_day = "17:00"        # optional, HH:MM (or HH:MM:SS)
    focus = 80.0                 # optional, depth-of-field focus distance in metres
    fov = 60.0                   # optional, vertical field of view in degrees

Position and look-at follow a centripetal Catmull-Rom spline through the keys (alpha = 1/2: no
cusps or self-intersections within a segment, unlike the uniform spline, when keys are unevenly
spaced); the ends are extended by reflecting the neighbouring key, so a two-key path is a
straight line. Between keys i and i+1 the spline's parameter runs linearly with time. The
optional values are interpolated linearly between the keys that give them and held before the
first and after the last (time of day does not wrap at midnight). Everything is evaluated for all
frame times at once in numpy.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import UsageError
from ..graph.settings import MAX_MAGNITUDE as MAX_FOCUS  # dof.focus has no tighter limit
from ..scene.scene_file import finite_number
from ..scene.sun import parse_time

KEYS = ("time", "position", "look_at", "time_of_day", "focus", "fov")
OPTIONAL = ("time_of_day", "focus", "fov")


@dataclass(frozen=True)
class PathSamples:
    """The path at N times: (N, 3) positions and look-at points, (N,) optional values or None."""

    position: np.ndarray
    look_at: np.ndarray
    hours: np.ndarray | None         # time of day in hours
    focus: np.ndarray | None         # metres
    fov: np.ndarray | None           # degrees


@dataclass(frozen=True)
class CameraPath:
    times: np.ndarray                # (K,) seconds, strictly increasing
    position: np.ndarray             # (K, 3)
    look_at: np.ndarray              # (K, 3)
    optional: dict                   # name -> ((k,) times, (k,) values) of the keys that give it

    @property
    def start(self) -> float:
        return float(self.times[0])

    @property
    def end(self) -> float:
        return float(self.times[-1])

    def sample(self, t) -> PathSamples:
        """The path at times t (seconds; clamped to the path's span)."""
        t = np.clip(np.atleast_1d(np.asarray(t, np.float64)), self.start, self.end)
        opt = {name: (np.interp(t, *self.optional[name]) if name in self.optional else None) for name in OPTIONAL}
        return PathSamples(catmull_rom(self.times, self.position, t), catmull_rom(self.times, self.look_at, t),
                           opt["time_of_day"], opt["focus"], opt["fov"])


def catmull_rom(times: np.ndarray, points: np.ndarray, t: np.ndarray, alpha: float = 0.5) -> np.ndarray:
    """Centripetal Catmull-Rom through `points` (K, D) at keys `times` (K,), evaluated at t (N,).

    Barry and Goldman's pyramid form over knots spaced |P_i+1 - P_i|^alpha; coincident keys get a
    tiny spacing so a held position stays put instead of dividing by zero."""
    points = np.asarray(points, np.float64)
    k = len(points)
    if k == 1:
        return np.repeat(points, len(t), axis=0)
    ext = np.concatenate([2 * points[:1] - points[1:2], points, 2 * points[-1:] - points[-2:-1]])
    seg = np.clip(np.searchsorted(times, t, side="right") - 1, 0, k - 2)
    u = np.clip((t - times[seg]) / (times[seg + 1] - times[seg]), 0.0, 1.0)[:, None]
    p0, p1, p2, p3 = (ext[seg + j] for j in range(4))
    step = lambda a, b: np.maximum(np.linalg.norm(b - a, axis=1, keepdims=True), 1e-9) ** alpha
    t0 = np.zeros_like(u)
    t1 = t0 + step(p0, p1)
    t2 = t1 + step(p1, p2)
    t3 = t2 + step(p2, p3)
    s = t1 + u * (t2 - t1)
    lerp = lambda a, b, ta, tb: ((tb - s) * a + (s - ta) * b) / (tb - ta)
    a1, a2, a3 = lerp(p0, p1, t0, t1), lerp(p1, p2, t1, t2), lerp(p2, p3, t2, t3)
    b1, b2 = lerp(a1, a2, t0, t2), lerp(a2, a3, t1, t3)
    return lerp(b1, b2, t1, t2)


MAX_PATH_BYTES = 16 << 20


def load_path(file: str | Path) -> CameraPath:
    """Read and check a path file; every problem is one UsageError line naming the keyframe and key."""
    return read_path(file)[0]


def read_path(file: str | Path) -> tuple[CameraPath, str]:
    """(the path, the file's text): a regular file, read once (its text is what the sequence's
    manifest hashes), at most MAX_PATH_BYTES."""
    from ..io_safety import read_regular

    file = Path(file)
    raw = read_regular(file, f"--path {file}", MAX_PATH_BYTES)
    try:
        text = raw.decode("utf-8")
        data = tomllib.loads(text)
    except UnicodeDecodeError:
        raise UsageError(f"--path {file}: not a text (UTF-8 TOML) file") from None
    except (tomllib.TOMLDecodeError, ValueError) as e:   # ValueError: an integer over Python's 4300 digits
        raise UsageError(f"--path {file}: not valid TOML: {e}") from None
    return parse_path(data, str(file)), text


def parse_path(data: dict, where: str = "path") -> CameraPath:
    extra = [k for k in data if k != "keyframe"]
    if extra:
        raise UsageError(f"{where}: unknown key {extra[0]!r} (a path file holds [[keyframe]] tables)")
    keys = data.get("keyframe")
    if not isinstance(keys, list) or not keys or not all(isinstance(k, dict) for k in keys):
        raise UsageError(f"{where}: expected one or more [[keyframe]] tables")
    times, pos, look = [], [], []
    optional: dict[str, tuple[list, list]] = {}
    for i, key in enumerate(keys, 1):
        at = f"{where}: keyframe {i}"
        unknown = [k for k in key if k not in KEYS]
        if unknown:
            raise UsageError(f"{at}: unknown key {unknown[0]!r} (keys: {', '.join(KEYS)})")
        for name in ("time", "position", "look_at"):
            if name not in key:
                raise UsageError(f"{at}: missing {name!r}")
        t = _number(key["time"], f"{at}: time", "seconds, at least 0", lo=0.0)
        if times and t <= times[-1]:
            raise UsageError(f"{at}: time {t:g} must be later than the keyframe before ({times[-1]:g} s)")
        p = _vector(key["position"], f"{at}: position")
        q = _vector(key["look_at"], f"{at}: look_at")
        if np.allclose(p, q):
            raise UsageError(f"{at}: position and look_at must differ")
        times.append(t), pos.append(p), look.append(q)
        if "time_of_day" in key:
            v = key["time_of_day"]
            if not isinstance(v, str):
                raise UsageError(f"{at}: time_of_day: expected a string \"HH:MM\", got {v!r}")
            try:
                hours = parse_time(v)
            except UsageError:
                raise UsageError(f"{at}: time_of_day {v!r}: expected \"HH:MM\" within 00:00-24:00") from None
            optional.setdefault("time_of_day", ([], []))
            optional["time_of_day"][0].append(t), optional["time_of_day"][1].append(hours)
        if "focus" in key:
            optional.setdefault("focus", ([], []))
            optional["focus"][0].append(t)
            optional["focus"][1].append(_number(key["focus"], f"{at}: focus", f"metres, above 0 and at most {MAX_FOCUS:g}",
                                                lo=0.0, hi=MAX_FOCUS, open_lo=True))
        if "fov" in key:
            optional.setdefault("fov", ([], []))
            optional["fov"][0].append(t)
            optional["fov"][1].append(_number(key["fov"], f"{at}: fov", "degrees within 1..170", lo=1.0, hi=170.0))
    return CameraPath(np.array(times), np.array(pos), np.array(look),
                      {k: (np.array(ts), np.array(vs)) for k, (ts, vs) in optional.items()})


def _number(v, what: str, expected: str, lo: float = -math.inf, hi: float = math.inf, open_lo: bool = False) -> float:
    if not finite_number(v) or v < lo or v > hi or (open_lo and v == lo):
        raise UsageError(f"{what}: expected {expected}, got {v!r}")
    return float(v)


def _vector(v, what: str) -> np.ndarray:
    ok = (isinstance(v, list) and len(v) == 3
          and all(finite_number(x) and abs(x) < 1e7 for x in v))
    if not ok:
        raise UsageError(f"{what}: expected [X, Y, Z] in metres, got {v!r}")
    return np.array(v, np.float64)
