"""Quality presets: plain data that set the reduced passes' resolutions, tap counts, shadow-map
sizes and terrain detail. `medium` keeps the software adapter usable; `very_high` (the report's
"Ultra High") is what a real GPU gets by default.

Each preset holds
- params:    pass parameter overrides (graph/params.py), applied to the passes the frame has;
- resources: resource overrides, {"name": {"scale": s}} for screen-relative targets or
             {"name": {"fixed": (w, h)}} for fixed-size ones (shadow maps);
- terrain_lod_m: the distance within which terrain patches are drawn at full detail (each
             doubling of distance halves the vertex density).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import UsageError


@dataclass(frozen=True)
class Preset:
    name: str
    about: str
    params: dict = field(default_factory=dict)
    resources: dict = field(default_factory=dict)
    terrain_lod_m: float = 96.0


PRESETS: dict[str, Preset] = {p.name: p for p in (
    Preset("low", "software adapter, small windows: quarter-size AO taps, 8 taps, coarse terrain",
           params={"ssao": {"taps": 8}, "vegetation": {"quality": 0}},
           resources={"ao_depth": {"scale": 0.25}, "shafts_mask": {"scale": 0.125},
                      "shafts_1": {"scale": 0.125}, "shafts_2": {"scale": 0.125}, "shafts": {"scale": 0.125}},
           terrain_lod_m=48.0),
    Preset("medium", "the software adapter's default: half-size AO taps, 16 taps",
           params={"ssao": {"taps": 16}, "vegetation": {"quality": 1}},
           resources={"ao_depth": {"scale": 0.5}},
           terrain_lod_m=96.0),
    Preset("high", "a modest GPU: half-size AO taps, finer terrain",
           params={"ssao": {"taps": 16}, "vegetation": {"quality": 2}},
           resources={"ao_depth": {"scale": 0.5}},
           terrain_lod_m=160.0),
    Preset("very_high", "the report's Ultra High, a real GPU's default: full-size AO taps, fine terrain",
           params={"ssao": {"taps": 16}, "vegetation": {"quality": 3}},
           resources={"ao_depth": {"scale": 1.0}, "shafts_mask": {"scale": 0.5},
                      "shafts_1": {"scale": 0.5}, "shafts_2": {"scale": 0.5}, "shafts": {"scale": 0.5}},
           terrain_lod_m=256.0),
)}
NAMES = tuple(PRESETS)


def default_preset(is_software: bool) -> str:
    return "medium" if is_software else "very_high"


def get(name: str) -> Preset:
    if not isinstance(name, str) or name not in PRESETS:
        raise UsageError(f"unknown preset {name!r} (presets: {', '.join(NAMES)})")
    return PRESETS[name]


def params_for(preset: Preset, passes) -> dict[str, dict]:
    """The preset's parameter overrides for the passes this frame has."""
    names = {p.name for p in passes}
    return {k: dict(v) for k, v in preset.params.items() if k in names}


def merge(base: dict, over: dict) -> dict:
    out = {k: dict(v) for k, v in base.items()}
    for k, v in (over or {}).items():
        out.setdefault(k, {}).update(v)
    return out
