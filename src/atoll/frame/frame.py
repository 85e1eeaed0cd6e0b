"""THE frame: its passes in the order they run (the report's order, as far as built so far).

The report's full order (crysis-techniques.md section 29): water reflection, shadow maps,
z-prepass, SSAO + terrain AO, shadow mask, main HDR pass (sky, terrain, objects, vegetation,
ocean, particles), fog, bloom, luminance, camera effects, tone-map resolve, sun shafts, UI.
"""

from __future__ import annotations

from importlib import import_module


def _pass(package: str, cls: str):
    # Each technique lives in passes/<package>/pass.py; `pass` is a keyword, hence import_module.
    return getattr(import_module(f"atoll.passes.{package}.pass"), cls)()


def build_passes() -> list:
    return [
        _pass("zprepass", "ZPrepass"),     # depth + stencil, R32F linear depth
        _pass("sky", "SkyPass"),           # sky at the far plane (the HDR target's first writer)
        _pass("main", "MainPass"),         # HDR lighting, depth EQUAL, no depth writes
        _pass("tonemap", "TonemapPass"),   # HDR -> LDR, sRGB
    ]


def pass_names() -> list[str]:
    return [p.name for p in build_passes()]
