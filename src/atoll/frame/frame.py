"""THE frame: its passes in the order they run (the report's order, as far as built so far).

The report's full order (docs/frame.md#order-of-passes): water reflection, shadow maps,
z-prepass, SSAO + terrain AO, shadow mask, main HDR pass (sky, terrain, objects, vegetation,
ocean, particles), fog, bloom, luminance, camera effects, tone-map resolve, sun shafts, UI.
"""

from __future__ import annotations

from importlib import import_module


def _pass(package: str, cls: str):
    # passes still in the old layout live in passes/<package>/pass.py (a keyword, hence
    # import_module); the declared form is passes/<package>/<package>.py
    try:
        module = import_module(f"atoll.passes.{package}.{package}")
    except ModuleNotFoundError:
        module = import_module(f"atoll.passes.{package}.pass")
    return getattr(module, cls)()


def build_passes() -> list:
    return [
        _pass("reflection", "ReflectionPass"),  # the scene mirrored about the water, half size HDR
        _pass("vegetation", "VegetationPass"),  # this frame's plant batches + wind (drawn by the geometry passes)
        _pass("sun_shadows", "SunShadowPass"),  # sun cascades: 5 texel-snapped boxes in a depth array
        _pass("point_shadows", "PointShadowPass"),  # lamps' cube faces unfolded into a 2D atlas
        _pass("terrain_vsm", "TerrainVsmPass"),  # terrain depth moments from the sun, blurred
        _pass("zprepass", "ZPrepass"),     # depth + stencil, R32F linear depth
        _pass("ssao", "SsaoPass"),         # SSAO from depth alone (half-size depth taps) -> ssao_raw
        _pass("ssao_blur", "SsaoBlurPass"),  # depth-aware 4x4 blur -> ao.R (ao = AO target, G/B/A = 1)
        _pass("terrain_ao", "TerrainAoPass"),  # patch stencil boxes + screen rectangles -> ao.G
        _pass("shadow_mask", "ShadowMaskPass"),  # per-pixel shadow factor per light: R sun, G/B/A lamps
        _pass("sky", "SkyPass"),           # atmosphere LUT + sky at the far plane (the HDR target's first writer)
        _pass("high_clouds", "HighCloudsPass"),  # high cloud plane over the sky, 8-tap trace toward the sun
        _pass("main", "MainPass"),         # HDR lighting, depth EQUAL, no depth writes
        _pass("ocean_waves", "OceanWavesPass"),  # Tessendorf FFT waves (numpy) -> displacement/slope textures
        _pass("caustics", "CausticsPass"),  # terrain second pass: caustics added under the water
        _pass("ocean", "OceanPass"),       # water surface: reflection, chromatic refraction, sun, absorption
        _pass("low_clouds", "LowCloudsPass"),  # low cloud clusters: reused impostors, soft against depth
        _pass("weapon", "WeaponPass"),     # first-person weapon: own depth range, near linear depth, weapon_mask
        _pass("particles", "SoftParticlesPass"),  # smoke + shore spray: sorted sprites, soft against linear depth
        _pass("fog", "FogPass"),           # height fog from linear depth, coloured by the atmosphere
        # Luminance runs before bloom (the report lists bloom first): the bright pass thresholds
        # the exposed scene, so it needs this frame's exposure.
        _pass("luminance", "LuminancePass"),  # log-luminance -> 1x1 geometric mean, eye adaptation
        _pass("bloom", "BloomPass"),       # bright pass at 1/4 size, Gaussians at 1/4 and 1/8 -> bloom
        # camera effects in HDR, after luminance and bloom, before the resolve (the report's order)
        _pass("motion_blur", "MotionBlurPass"),  # reprojected depth -> per-pixel velocity, taps, weapon mask
        _pass("dof", "DofPass"),           # half-size Gaussian blended by a blur factor around the focus
        _pass("chroma_shift", "ChromaShiftPass"),  # R out, B in about the centre (amount 0: off)
        _pass("radial_blur", "RadialBlurPass"),    # stun blur toward a screen point (amount 0: off)
        _pass("wet_screen", "WetScreenPass"),      # droplets after leaving the water (amount 0: off)
        _pass("vignette", "VignettePass"),  # darker corners (the example pass of README's "Adding a pass"; off)
        _pass("tonemap", "TonemapPass"),   # HDR -> LDR: exposure, bloom, filmic curve, sRGB
        _pass("sun_shafts", "SunShaftsPass"),  # depth == 1 mask, 3 radial passes, soft light into LDR
        _pass("ui", "UiPass"),             # HUD letter by letter from a font atlas, alpha over LDR (off: --hud)
    ]


def pass_names() -> list[str]:
    return [p.name for p in build_passes()]
