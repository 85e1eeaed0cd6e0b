"""THE frame: its passes in the order they run (the report's order, as far as built so far).

The report's full order (docs/frame.md#order-of-passes): water reflection, shadow maps,
z-prepass, SSAO + terrain AO, shadow mask, main HDR pass (sky, terrain, objects, vegetation,
ocean, particles), fog, bloom, luminance, camera effects, tone-map resolve, sun shafts, UI.
"""

from __future__ import annotations

from ..passes.bloom.bloom import BloomPass
from ..passes.caustics.caustics import CausticsPass
from ..passes.chroma_shift.chroma_shift import ChromaShiftPass
from ..passes.dof.dof import DofPass
from ..passes.fog.fog import FogPass
from ..passes.high_clouds.high_clouds import HighCloudsPass
from ..passes.low_clouds.low_clouds import LowCloudsPass
from ..passes.luminance.luminance import LuminancePass
from ..passes.main.main import MainPass
from ..passes.motion_blur.motion_blur import MotionBlurPass
from ..passes.ocean.ocean import OceanPass
from ..passes.ocean_waves.ocean_waves import OceanWavesPass
from ..passes.particles.particles import SoftParticlesPass
from ..passes.point_shadows.point_shadows import PointShadowPass
from ..passes.radial_blur.radial_blur import RadialBlurPass
from ..passes.reflection.reflection import ReflectionPass
from ..passes.shadow_mask.shadow_mask import ShadowMaskPass
from ..passes.sky.sky import SkyPass
from ..passes.ssao.ssao import SsaoPass
from ..passes.ssao_blur.ssao_blur import SsaoBlurPass
from ..passes.sun_shadows.sun_shadows import SunShadowPass
from ..passes.sun_shafts.sun_shafts import SunShaftsPass
from ..passes.terrain_ao.terrain_ao import TerrainAoPass
from ..passes.terrain_vsm.terrain_vsm import TerrainVsmPass
from ..passes.tonemap.tonemap import TonemapPass
from ..passes.ui.ui import UiPass
from ..passes.vegetation.vegetation import VegetationPass
from ..passes.vignette.vignette import VignettePass
from ..passes.weapon.weapon import WeaponPass
from ..passes.wet_screen.wet_screen import WetScreenPass
from ..passes.zprepass.zprepass import ZPrepass


def build_passes() -> list:
    return [
        VegetationPass(),   # this frame's plant lists + wind (culled per view, drawn by the geometry passes)
        ReflectionPass(),   # the scene mirrored about the water (plants as impostors), half size HDR
        SunShadowPass(),    # sun cascades: 5 texel-snapped boxes in a depth array
        PointShadowPass(),  # lamps' cube faces unfolded into a 2D atlas
        TerrainVsmPass(),   # terrain depth moments from the sun, blurred
        ZPrepass(),         # depth + stencil, R32F linear depth
        SsaoPass(),         # SSAO from depth alone (half-size depth taps) -> ssao_raw
        SsaoBlurPass(),     # depth-aware 4x4 blur -> ao.R (ao = AO target, G/B/A = 1)
        TerrainAoPass(),    # patch stencil boxes + screen rectangles -> ao.G
        ShadowMaskPass(),   # per-pixel shadow factor per light: R sun, G/B/A lamps
        HighCloudsPass(),   # high cloud plane, 8-tap trace toward the sun, into a half-size layer
        SkyPass(),          # atmosphere LUT + sky at the far plane under the cloud layer (the HDR target's first writer)
        MainPass(),         # HDR lighting, depth EQUAL, no depth writes
        OceanWavesPass(),   # Tessendorf FFT waves (numpy) -> displacement/slope textures
        CausticsPass(),     # terrain second pass: caustics added under the water
        OceanPass(),        # water surface: reflection, chromatic refraction, sun, absorption
        LowCloudsPass(),    # low cloud clusters: reused impostors, soft against depth
        WeaponPass(),       # first-person weapon: own depth range, near linear depth, weapon_mask
        SoftParticlesPass(),# smoke + shore spray: sorted sprites, soft against linear depth
        FogPass(),          # height fog from linear depth, coloured by the atmosphere
        # Luminance runs before bloom (the report lists bloom first): the bright pass thresholds
        # the exposed scene, so it needs this frame's exposure.
        LuminancePass(),    # log-luminance -> 1x1 geometric mean, eye adaptation
        BloomPass(),        # bright pass at 1/4 size, Gaussians at 1/4 and 1/8 -> bloom
        # camera effects in HDR, after luminance and bloom, before the resolve (the report's order)
        MotionBlurPass(),   # reprojected depth -> per-pixel velocity, taps, weapon mask
        DofPass(),          # half-size Gaussian blended by a blur factor around the focus
        ChromaShiftPass(),  # R out, B in about the centre (amount 0: off)
        RadialBlurPass(),   # stun blur toward a screen point (amount 0: off)
        WetScreenPass(),    # droplets after leaving the water (amount 0: off)
        VignettePass(),     # darker corners (the example pass of README's "Adding a pass"; off)
        TonemapPass(),      # HDR -> LDR: exposure, bloom, filmic curve, sRGB
        SunShaftsPass(),    # depth == 1 mask, 3 radial passes, soft light into LDR
        UiPass(),           # HUD letter by letter from a font atlas, alpha over LDR (off: --hud)
    ]


def pass_names() -> list[str]:
    return [p.name for p in build_passes()]
