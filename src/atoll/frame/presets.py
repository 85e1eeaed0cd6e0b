"""Quality presets: plain data that set the reduced passes' resolutions, tap counts, shadow
cascades (count and map size), ocean tessellation and terrain detail. `medium` keeps the software adapter usable; `very_high` (the report's
"Ultra High") is what a real GPU gets by default.

Each preset holds
- params:    pass parameter overrides (graph/settings.py), applied to the passes the frame has;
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


def _shafts(scale: float) -> dict:
    return {k: {"scale": scale} for k in ("shafts_mask", "shafts_1", "shafts_2", "shafts")}


def _bloom(scale: float) -> dict:
    """The bloom chain at `scale` (near blur) and half that (far blur); the default is 1/4, 1/8."""
    return {**{k: {"scale": scale} for k in ("bloom_bright", "bloom_tmp", "bloom")},
            **{k: {"scale": scale / 2} for k in ("bloom_far", "bloom_far_tmp")}}


# What each preset sets, pass by pass (the defaults of the passes are medium's):
#   SSAO taps and the size of its depth input; the bloom and sun-shaft resolutions; the ocean's
#   projected-grid tessellation (grid_x x grid_y cells); terrain detail (terrain_lod_m). The sun
#   cascades (count, map size), the reflection's size and the vegetation quality are the passes'
#   own settings' per-preset values (Setting(..., presets=...)).
PRESETS: dict[str, Preset] = {p.name: p for p in (
    Preset("low", "software adapter, small windows: quarter-size AO taps, 8 taps, 3 cascades of 512, "
                  "quarter-size reflection, 1/8 bloom, coarse ocean grid and terrain",
           params={"ocean": {"grid_x": 96.0, "grid_y": 64.0}},
           resources={**_shafts(0.125), **_bloom(0.125)},
           terrain_lod_m=48.0),
    Preset("medium", "the software adapter's default: half-size AO taps, 16 taps, 5 cascades of 1024, "
                     "half-size reflection, 1/4 bloom",
           params={"ocean": {"grid_x": 192.0, "grid_y": 128.0}},
           terrain_lod_m=96.0),
    Preset("high", "a modest GPU: half-size AO taps, 5 cascades of 2048, finer ocean grid and terrain",
           params={"ocean": {"grid_x": 256.0, "grid_y": 160.0}},
           terrain_lod_m=160.0),
    Preset("very_high", "the report's Ultra High, a real GPU's default: full-size AO taps, 5 cascades of 2048, "
                        "full-size reflection, half-size shafts, fine ocean grid and terrain",
           params={"ocean": {"grid_x": 384.0, "grid_y": 256.0}},
           resources={**_shafts(0.5)},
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
