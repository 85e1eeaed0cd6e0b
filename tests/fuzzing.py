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
    with random bits flipped (1, 8 and 64 bits). Deterministic for a seed."""
    rng = random.Random(seed)
    n = len(data)
    out = [(f"truncated to {k}", data[:k]) for k in sorted({0, 1, n // 3, n // 2, max(0, n - 1)})]
    arr = np.frombuffer(data, np.uint8)
    for bits in (1, 8, 64)[: max(1, count - len(out))]:
        flipped = arr.copy()
        for _ in range(bits):
            if n:
                flipped[rng.randrange(n)] ^= 1 << rng.randrange(8)
        out.append((f"{bits} bits flipped", flipped.tobytes()))
    return out[:count] if count < len(out) else out


def check_corrupted_copies(valid: Path, to_argv, tmp: Path, kind: str, count: int = 8) -> Counter:
    """For each corrupted copy of `valid`: run `to_argv(copy_path, out_png)` and check the promise.
    `to_argv` builds the command line for this input kind (e.g. ["render", "--scene", p, "--out", o])."""
    outcomes: Counter = Counter()
    for i, (what, data) in enumerate(truncated_and_flipped(valid.read_bytes(), count)):
        case = tmp / f"case{i}"
        case.mkdir()
        bad = case / valid.name
        bad.write_bytes(data)
        out = case / "out" / "x.png"
        r = run_atoll(to_argv(bad, out), cwd=case)
        try:
            outcomes[check_outcome(r, out, kind)] += 1
        except AssertionError as e:
            raise AssertionError(f"{kind}: {what}: {e}") from None
    return outcomes
