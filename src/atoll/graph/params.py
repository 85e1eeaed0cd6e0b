"""Per-pass parameters: each pass declares defaults (`params = {"amount": 1.0}`); settings override
them by name (`--set ssao.amount=0.8`); frame.json records what was used.

A value that sets an allocation or a loop count is bounded: a pass lists those in `limits`
(`{"taps": (1, 64)}`), and every value stays within +-MAX_MAGNITUDE, so an absurd --set is refused
before anything is allocated rather than running out of memory or hanging the GPU.

A pass packs its parameters into a small uniform buffer with `ctx.params_buffer()`: float32 in
declared order, padded to 16 bytes, so the WGSL struct lists the same names as f32 fields.
"""

from __future__ import annotations

import numpy as np

from ..errors import UsageError

MAX_MAGNITUDE = 1e6


def parse_assignment(text: str) -> tuple[str, str, float]:
    """'pass.key=value' -> (pass, key, value)."""
    try:
        lhs, value = text.split("=", 1)
        pass_name, key = lhs.strip().split(".", 1)
        number = float(value)
    except ValueError:
        raise UsageError(f"--set {text!r}: expected PASS.KEY=NUMBER, e.g. ssao.amount=0.8") from None
    if not np.isfinite(number):
        raise UsageError(f"--set {text!r}: the value must be a finite number")
    return pass_name.strip(), key.strip(), number


def resolve(passes, overrides: dict[str, dict[str, float]] | None) -> dict[str, dict[str, float]]:
    """Defaults merged with overrides; unknown passes or keys are errors that name them."""
    by_name = {p.name: p for p in passes}
    out = {p.name: dict(getattr(p, "params", {}) or {}) for p in passes}
    for pass_name, values in (overrides or {}).items():
        if pass_name not in by_name:
            raise UsageError(f"--set {pass_name}.*: unknown pass {pass_name!r}")
        if not isinstance(values, dict):
            raise UsageError(f"--set {pass_name}.*: expected {{parameter: number}}, got {type(values).__name__}")
        limits = getattr(by_name[pass_name], "limits", {}) or {}
        for key, value in values.items():
            if key not in out[pass_name]:
                known = ", ".join(out[pass_name]) or "none"
                raise UsageError(f"--set {pass_name}.{key}: unknown parameter (known: {known})")
            lo, hi = limits.get(key, (-MAX_MAGNITUDE, MAX_MAGNITUDE))
            if isinstance(value, str) or not isinstance(value, (int, float, np.number)) or not lo <= value <= hi:
                raise UsageError(f"--set {pass_name}.{key}={value!r}: must be a number within {lo:g}..{hi:g}")
            default = out[pass_name][key]
            if isinstance(default, bool):
                value = bool(value)
            elif isinstance(default, int) and not float(value).is_integer():
                raise UsageError(f"--set {pass_name}.{key}={value}: expected a whole number")
            elif isinstance(default, int):
                value = int(value)
            out[pass_name][key] = value
    return out


def pack(values: dict[str, float]) -> bytes:
    data = np.zeros(max(4, -(-len(values) // 4) * 4), np.float32)
    data[: len(values)] = [float(v) for v in values.values()]
    return data.tobytes()
