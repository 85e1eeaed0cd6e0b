"""Quality presets: a name, one line about it, and the terrain detail distance.

What a preset changes in the passes (tap counts, texture sizes, cascade count and size, ocean
tessellation, vegetation quality) is each pass's own business: its typed settings carry
per-preset values (graph/declare.py Setting(..., presets={"low": ...})), so a preset never names
another pass's resources. `atoll passes` lists them. `medium` keeps the software adapter usable;
`very_high` (the report's "Ultra High") is what a real GPU gets by default.

terrain_lod_m: the terrain's LOD distance L (scene/terrain.py _levels): patches nearer than L / 2
are drawn at full detail, and the vertex spacing doubles at L / 2, L, 2 L, 4 L; the terrain is a
drawable, not a pass.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import UsageError


@dataclass(frozen=True)
class Preset:
    name: str
    about: str
    terrain_lod_m: float = 96.0


PRESETS: dict[str, Preset] = {p.name: p for p in (
    Preset("low", "software adapter, small windows: quarter-size AO taps, 8 taps, 3 cascades of 512, "
                  "quarter-size reflection, 1/8 bloom, coarse ocean grid and terrain",
           terrain_lod_m=48.0),
    Preset("medium", "the software adapter's default: half-size AO taps, 16 taps, 5 cascades of 1024, "
                     "half-size reflection, 1/4 bloom",
           terrain_lod_m=96.0),
    Preset("high", "a modest GPU: half-size AO taps, 5 cascades of 2048, finer ocean grid and terrain",
           terrain_lod_m=160.0),
    Preset("very_high", "the report's Ultra High, a real GPU's default: full-size AO taps, 5 cascades of 2048, "
                        "full-size reflection, half-size shafts, fine ocean grid and terrain",
           terrain_lod_m=256.0),
)}
NAMES = tuple(PRESETS)


def default_preset(is_software: bool) -> str:
    return "medium" if is_software else "very_high"


def get(name: str) -> Preset:
    if not isinstance(name, str) or name not in PRESETS:
        raise UsageError(f"unknown preset {name!r} (presets: {', '.join(NAMES)})")
    return PRESETS[name]


def merge(base: dict, over: dict) -> dict:
    out = {k: dict(v) for k, v in base.items()}
    for k, v in (over or {}).items():
        out.setdefault(k, {}).update(v)
    return out
