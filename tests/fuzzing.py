"""Fuzzing helpers: run atoll on bad input and check the promise, "renders or one clean error".

Each input kind is one function that turns a case into a command line: `cli_case` here; a scene
file, a camera path, a heightmap or a glTF file is one more `def kind_case(path) -> argv` passed to
`check_corrupted_copies` (truncated and bit-flipped copies of a valid file).

Outcome, for every case: exit 0 with a complete output file, or a non-zero exit with exactly one
stderr line `atoll: error: ...`, no traceback, no output file and no temp file left beside it;
never a hang (timeout) or a crash (a signal).
"""

from __future__ import annotations

import os
import random
import subprocess
import sys
from collections import Counter
from pathlib import Path

import numpy as np

TIMEOUT_S = 120
TALLY: Counter = Counter()   # (kind, outcome) -> cases, printed by tests/test_fuzz.py's summary


def run_atoll(argv: list[str], cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p.endswith("src"))
           or os.environ.get("PYTHONPATH", "")}
    return subprocess.run([sys.executable, "-m", "atoll", *argv], capture_output=True, text=True, cwd=cwd,
                          env=env, timeout=TIMEOUT_S)


def check_outcome(r: subprocess.CompletedProcess, out: Path | None, kind: str = "cli") -> str:
    """Assert the promise for one finished run; returns "rendered" or "refused"."""
    assert r.returncode >= 0, f"killed by signal {-r.returncode}: {r.stderr[-2000:]}"
    assert "Traceback" not in r.stderr, r.stderr[-3000:]
    folder = out.parent if out is not None else None
    if folder is not None and folder.exists():
        leftovers = [p.name for p in folder.iterdir() if p.name.startswith(".") and p != out]
        assert not leftovers, f"temp files left: {leftovers}"
    if r.returncode == 0:
        if out is not None and out.suffix == ".png":
            from PIL import Image

            assert Image.open(out).size[0] > 0
        TALLY[kind, "rendered"] += 1
        return "rendered"
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("atoll: error: "), r.stderr[-3000:]
    if out is not None:
        assert not out.exists(), f"{out} written by a failed run"
    TALLY[kind, "refused"] += 1
    return "refused"


def truncated_and_flipped(data: bytes, count: int = 8, seed: int = 0) -> list[tuple[str, bytes]]:
    """Corrupted copies of a valid file: cut at a few lengths (0, 1, half, all but one byte) and
    with random bits flipped (1, 8 and 64 bits, and again for a count over 8). Deterministic for a seed."""
    rng = random.Random(seed)
    n = len(data)
    out = [(f"truncated to {k}", data[:k]) for k in sorted({0, 1, n // 3, n // 2, max(0, n - 1)})]
    arr = np.frombuffer(data, np.uint8)
    for j in range(max(1, count - len(out))):   # 1, 8, 64, 1, 8, ... bits
        bits = (1, 8, 64)[j % 3]
        flipped = arr.copy()
        for _ in range(bits):
            if n:
                flipped[rng.randrange(n)] ^= 1 << rng.randrange(8)
        out.append((f"{bits} bits flipped", flipped.tobytes()))
    return out[:count] if count < len(out) else out


def check_corrupted_copies(valid: Path, to_argv, tmp: Path, kind: str, count: int = 8,
                           picks: list[int] | None = None, beside: tuple[Path, ...] = (),
                           out_name: str = "x.png") -> Counter:
    """For each corrupted copy of `valid` (the `picks` of the copies, by index, or the first
    `count`): run `to_argv(copy_path, out)` and check the promise. `to_argv` builds the command
    line for this input kind (e.g. ["render", "--scene", p, "--out", o]); the files `beside` are
    copied unharmed next to each copy (a scene's heightmap, a .gltf's .bin); `out_name` is the
    file a successful run writes under the out folder."""
    import shutil

    outcomes: Counter = Counter()
    copies = truncated_and_flipped(valid.read_bytes(), max(count, max(picks or [0]) + 1))
    for i in (picks if picks is not None else range(min(count, len(copies)))):
        what, data = copies[i]
        case = tmp / f"{valid.stem}-case{i}"
        case.mkdir()
        for f in beside:
            shutil.copy(f, case / f.name)
        bad = case / valid.name
        bad.write_bytes(data)
        out = case / "out" / out_name
        r = run_atoll(to_argv(bad, out), cwd=case)
        try:
            outcomes[check_outcome(r, out, kind)] += 1
        except AssertionError as e:
            raise AssertionError(f"{kind}: {what}: {e}") from None
    return outcomes


# -- input files for the fuzzers: TOML text, a richer scene, heightmaps ---------------------------

def _toml_string(s: str) -> str:
    """A TOML basic string: quotes, backslashes and control characters escaped."""
    out = "".join(f"\\u{ord(c):04x}" if ord(c) < 0x20 or ord(c) == 0x7F or c in '"\\' else c for c in s)
    return f'"{out}"'


def _toml_key(k: str) -> str:
    return k if k and all(c.isascii() and (c.isalnum() or c in "_-") for c in k) else _toml_string(k)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if v != v else "inf" if v == float("inf") else "-inf" if v == -float("inf") else repr(v)
    if isinstance(v, str):
        return _toml_string(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def _array_of_tables(v) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def toml_text(doc: dict, _path: tuple = ()) -> str:
    """TOML for a document of dicts, lists and scalars: tables as [a.b] headers, lists of tables
    as [[a]] entries (so the loader's line finder sees every form), anything deeper inline."""
    head = [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in doc.items()
            if not isinstance(v, dict) and not _array_of_tables(v)]
    for k, v in doc.items():
        dotted = ".".join(_toml_key(p) for p in _path + (k,))
        if isinstance(v, dict):
            head += [f"[{dotted}]", toml_text(v, _path + (k,))]
        elif _array_of_tables(v):
            for entry in v:
                head += [f"[[{dotted}]]", toml_text(entry, _path + (k,))]
    return "\n".join(line for line in head if line)


def cone_values(n: int = 33) -> np.ndarray:
    """A cone-shaped island map in 0..1, (n, n)."""
    y, x = np.mgrid[-1:1:n * 1j, -1:1:n * 1j]
    return np.clip(1.0 - np.hypot(x, y), 0.0, 1.0)


def write_heightmaps(folder: Path) -> dict[str, Path]:
    """The same small map as a 16-bit PNG, a uint16 .npy and a uint16 .raw (33 x 33 samples)."""
    from PIL import Image

    v = np.round(cone_values() * 65535).astype(np.uint16)
    out = {"png": folder / "map.png", "npy": folder / "map.npy", "raw": folder / "map.raw"}
    Image.fromarray(v).save(out["png"])
    np.save(out["npy"], v)
    v.astype("<u2").tofile(out["raw"])
    return out


def heightmap_scene(folder: Path, heightmap: Path, name: str = "scene.toml") -> Path:
    """A bare scene file over `heightmap` (no island objects or lights), for heightmap cases."""
    raw = '\nraw_width = 33\nraw_height = 33\nraw_dtype = "uint16"' if heightmap.suffix == ".raw" else ""
    scene = folder / name
    scene.write_text(f'island_objects = false\nisland_lights = false\n[terrain]\nheightmap = "{heightmap.name}"\n'
                     f"size_m = 256\nheight_range = [-5.0, 40.0]{raw}\n")
    return scene


RICH_SCENE = {
    "quality": "low", "camera": "cliff", "exposure": 1.2, "sea_level": 1.0, "island_objects": False,
    "island_lights": True, "clutter": 20,
    "terrain": {"seed": 7, "heightmap": "map.npy", "size_m": 256.0, "height_range": [-5.0, 40.0]},
    "sun": {"time": "16:30", "latitude": 12.5, "day": 200},
    "vegetation": {"palm": 0.5, "grass": 2.0},
    "weather": {"fog": 0.002, "fog_height": 40.0, "clouds": 0.4, "wind": [1.0, 0.5], "wind_strength": 3.0,
                "waves": 0.8, "snow": 0.0, "frozen_sea": False},
    "objects": [{"kind": "barrel", "position": [6.0, -6.0], "rotation": 30.0, "scale": 3.0,
                 "tint": [0.8, 0.3, 0.2]},
                {"gltf": "cube.glb", "position": [-6.0, -4.0, 40.0], "rotation": [0.0, 0.0, 45.0],
                 "scale": [4.0, 4.0, 8.0]}],
    "lights": [{"position": [0.0, -10.0, 45.0], "color": [1.0, 0.5, 0.2], "intensity": 40.0, "radius": 30.0,
                "name": "fire"}],
    "cameras": {"cliff": {"eye": [45.0, -50.0, 50.0], "look_at": [0.0, 0.0, 36.0]}},
    "passes": {"ssao": {"amount": 0.7}},
}


def write_rich_scene(folder: Path, name: str = "rich.toml") -> Path:
    """RICH_SCENE with its heightmap and glTF cube beside it: every kind of table a scene has."""
    from gltf_cube import write_cube

    write_heightmaps(folder)
    write_cube(folder / "cube.glb")
    path = folder / name
    path.write_text(toml_text(RICH_SCENE) + "\n")
    return path
