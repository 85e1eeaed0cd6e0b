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
        _pass("shadows", "SunShadowPass"),  # sun cascades: 5 texel-snapped boxes in a depth array
        _pass("point_shadows", "PointShadowPass"),  # lamps' cube faces unfolded into a 2D atlas
        _pass("terrain_vsm", "TerrainVsmPass"),  # terrain depth moments from the sun, blurred
        _pass("zprepass", "ZPrepass"),     # depth + stencil, R32F linear depth
        _pass("ssao", "SsaoPass"),         # SSAO from depth alone (half-size depth taps) -> ssao_raw
        _pass("ssao_blur", "SsaoBlurPass"),  # depth-aware 4x4 blur -> ao.R (ao = AO target, G/B/A = 1)
        _pass("terrain_ao", "TerrainAoPass"),  # patch stencil boxes + screen rectangles -> ao.G
        _pass("shadow_mask", "ShadowMaskPass"),  # per-pixel shadow factor per light: R sun, G/B/A lamps
        _pass("sky", "SkyPass"),           # atmosphere LUT + sky at the far plane (the HDR target's first writer)
        _pass("clouds", "HighCloudsPass"),  # high cloud plane over the sky, 8-tap trace toward the sun
        _pass("main", "MainPass"),         # HDR lighting, depth EQUAL, no depth writes
        _pass("clouds", "LowCloudsPass"),  # low cloud clusters: reused impostors, soft against depth
        _pass("fog", "FogPass"),           # height fog from linear depth, coloured by the atmosphere
        # Luminance runs before bloom (the report lists bloom first): the bright pass thresholds
        # the exposed scene, so it needs this frame's exposure.
        _pass("luminance", "LuminancePass"),  # log-luminance -> 1x1 geometric mean, eye adaptation
        _pass("bloom", "BloomPass"),       # bright pass at 1/4 size, Gaussians at 1/4 and 1/8 -> bloom
        _pass("tonemap", "TonemapPass"),   # HDR -> LDR: exposure, bloom, filmic curve, sRGB
        _pass("sun_shafts", "SunShaftsPass"),  # depth == 1 mask, 3 radial passes, soft light into LDR
    ]


def pass_names() -> list[str]:
    return [p.name for p in build_passes()]
