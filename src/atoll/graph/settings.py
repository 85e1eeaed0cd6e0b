"""Typed pass settings (graph/declare.py Setting): resolution of defaults, quality-preset values
and overrides (`--set ssao.amount=0.8`, scene files' [passes.*]), with their checks, and the
packing into a pass's `Settings` uniform (float32 in declared order, padded to 16 bytes, as the
generated WGSL struct lists them).

Every value stays within its setting's range (or within +-MAX_MAGNITUDE where it has none), so
an absurd --set is refused before anything is allocated rather than running out of memory or
hanging the GPU.
"""

from __future__ import annotations

import difflib

import numpy as np

from ..errors import UsageError
from .declare import Setting

MAX_MAGNITUDE = 1e6


def settings_of(p) -> dict[str, Setting]:
    return dict(getattr(p, "settings", {}) or {})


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


def _hint(word: str, known) -> str:
    close = difflib.get_close_matches(word, list(known), n=1)
    return f"; did you mean {close[0]!r}?" if close else ""


def check(pass_name: str, key: str, s: Setting, value):
    """The value as the setting's type, or a UsageError naming pass, key and the allowed values."""
    where = f"--set {pass_name}.{key}={value!r}"
    if isinstance(value, (str, bytes)) or not isinstance(value, (bool, int, float, np.number)):
        raise UsageError(f"{where}: must be a number ({s.describe()})")
    if not np.isfinite(float(value)):
        raise UsageError(f"{where}: must be a finite number")
    if s.choices is not None:
        if not any(float(value) == float(c) for c in s.choices):
            raise UsageError(f"{where}: must be {s.describe()}")
    else:
        lo, hi = s.range or (-MAX_MAGNITUDE, MAX_MAGNITUDE)
        if not lo <= float(value) <= hi:
            raise UsageError(f"{where}: must be a number within {lo:g}..{hi:g}")
    if s.type is bool:
        return bool(value)
    if s.type is int:
        if not float(value).is_integer():
            raise UsageError(f"{where}: expected a whole number")
        return int(value)
    return float(value)


def preset_values(passes, preset: str | None) -> dict[str, dict]:
    """{pass: {key: value}} that a quality preset sets, from the settings' own `presets`."""
    out: dict[str, dict] = {}
    for p in passes:
        for key, s in settings_of(p).items():
            if preset in s.presets:
                out.setdefault(p.name, {})[key] = s.presets[preset]
    return out


def resolve(passes, overrides: dict[str, dict] | None, preset: str | None = None) -> dict[str, dict]:
    """Defaults, then the preset's values, then overrides; unknown passes or keys are errors that
    name them (with the closest known name)."""
    by_name = {p.name: p for p in passes}
    out = {p.name: {k: s.default for k, s in settings_of(p).items()} for p in passes}
    for layer, values_by_pass in (("preset", preset_values(passes, preset)), ("set", overrides or {})):
        for pass_name, values in values_by_pass.items():
            if pass_name not in by_name:
                raise UsageError(f"--set {pass_name}.*: unknown pass {pass_name!r}{_hint(pass_name, by_name)}")
            if not isinstance(values, dict):
                raise UsageError(f"--set {pass_name}.*: expected {{parameter: number}}, got {type(values).__name__}")
            decl = settings_of(by_name[pass_name])
            for key, value in values.items():
                if key not in decl:
                    known = ", ".join(decl) or "none"
                    raise UsageError(f"--set {pass_name}.{key}: unknown parameter (known: {known}){_hint(key, decl)}")
                out[pass_name][key] = check(pass_name, key, decl[key], value)
    return out


def pack(values: dict) -> bytes:
    data = np.zeros(max(4, -(-len(values) // 4) * 4), np.float32)
    data[: len(values)] = [float(v) for v in values.values()]
    return data.tobytes()


def table(passes) -> list[dict]:
    """Every setting of every pass, for `atoll passes`, the viewer's panel and the docs."""
    rows = []
    for p in passes:
        for key, s in settings_of(p).items():
            rows.append({"pass": p.name, "key": key, "type": s.type.__name__, "default": s.default,
                         "allowed": s.describe(), "doc": s.doc, "presets": dict(s.presets)})
    return rows
