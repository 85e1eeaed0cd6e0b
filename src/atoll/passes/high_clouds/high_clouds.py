"""The high cloud plane (docs/sky.md#high_clouds); the low cloud clusters are passes/low_clouds.

high_clouds: one plane parallel to the ground, `height` metres up, seen in the sky's far-plane
pixels. Its density comes from a procedural, tileable cirrus texture (scene/clouds.py) that the
wind moves with Settings.seconds; shading is CryEngine's DistanceClouds: opacity = T(uv), a trace
of 8 taps toward the light at a fixed texture-space step, density = sum_{i=0..7} T(uv + i toL
step), c = 2^(-attenuation density), colour = lerp(sky_mul sky, sun_mul sun, c), alpha =
opacity^alpha_saturation, kept premultiplied. toL is the key light's direction in the plane's
tangent space (world x, y). Sun and sky colours come from the atmosphere model at the plane's
height (so the clouds stay lit for a while after sunset on the ground).

Choices (unconfirmed): CryEngine's step 0.004, attenuation 0.6 and saturation 2; sun_mul 5.5
against the reference's sun factor 4 (the prefilter's averaging lowers the brightest texels; 5
kept sunlit cirrus near white at noon, 5.5 once the multiply scattered sky lowered the exposure), sky_mul 1.5 as CE; 6 km up, one texture tile per 9 km.
Prefilter: the density is also kept with its full box-filtered mip chain (`density_mips`, 256
to 1) and every tap of the trace is a trilinear textureSampleGrad with the plane's own uv derivatives per pixel, so far away, where a
pixel covers many texels, the clouds average into a thin haze (the chain's coarse levels)
instead of sparkling; alpha still fades over the last `horizon_fade` of dir.z. The footprint
grows from `prefilter` pixels where a texel covers half a pixel or more (overhead: the blue gaps
between the cirrus stay clear) to `prefilter_far` where a pixel covers ~6 texels (low in the sky,
where the cirrus' detail is finer than a pixel and a turn of the view shimmers it).

Drawn small, composited by the sky: the trace runs at `scale` of the screen (0.5: a quarter of the
pixels) into `cloud_layer` (premultiplied colour, alpha) for every direction above the horizon,
and the sky pass lays it over its own radiance with one bilinear tap per sky pixel. The layer is
a function of direction alone, so there are no edges against geometry to respect; its footprint
is computed in screen pixels (the derivatives times `scale`), so the filter and the mip levels
are those of a full-size trace, and the prefilter's 5-8 pixel footprint hides the upsampling.
On lavapipe at 1280x720 the full-size pass cost about 220 cpu-ms (9 trilinear taps a sky pixel).

Clouds occlude the stars: `cloud_cover` holds 1 - e^(-star_cover opacity) (faded like alpha),
and the sky pass dims its stars by 1 - max(alpha, cover) where the rest of the sky gets 1 - alpha,
so a star behind a cloud of opacity T shows e^(-star_cover T) of itself.
"""

from __future__ import annotations

import numpy as np

from ...graph import Buffer, Fullscreen, Image, Pass, Sampler, Setting, Tex, Use
from ...scene import atmosphere
from ...scene.clouds import cirrus_density, mipped_texture

DENSITY_SIZE = 256


class HighCloudsPass(Pass):
    name = "high_clouds"
    purpose = "high cloud plane: density texture traced 8 steps toward the sun, into a small layer the sky lays over its radiance"
    outputs = (Tex("cloud_density", "r8unorm", fixed=(DENSITY_SIZE, DENSITY_SIZE), display="unit",
                   about="high cloud density (procedural, tileable)"),
               Tex("cloud_layer", "rgba16float", scale="scale", display="hdr",
                   about="the high clouds over every direction above the horizon: premultiplied colour, alpha"),
               Tex("cloud_cover", "r8unorm", scale="scale", display="unit",
                   about="how much of a star the high clouds hide: 1 - e^(-star_cover opacity)"))
    settings = {
        "height": Setting(atmosphere.HIGH_CLOUD_HEIGHT, "the plane's height (metres)", range=(1, 1e5)),
        "tile": Setting(9000.0, "metres of plane per texture repeat", range=(1, 1e6)),
        "step": Setting(0.004, "texture-space step of the 8-tap trace", range=(0, 1)),
        "attenuation": Setting(0.6, "A of c = 2^-(A sum)", range=(0, 100)),
        "alpha_saturation": Setting(2.0, "alpha = opacity^saturation", range=(0, 100)),
        "sun_mul": Setting(5.5, "multiplier of the key light's colour", range=(0, 100)),
        "sky_mul": Setting(1.5, "multiplier of the sky light's colour", range=(0, 100)),
        "wind_x": Setting(12.0, "wind, metres per second (x)", range=(-1000, 1000)),
        "wind_y": Setting(4.0, "wind, metres per second (y)", range=(-1000, 1000)),
        "prefilter": Setting(5.0, "the trace's texture footprint, in pixels (the mip chain's filter width)",
                             range=(0.25, 16)),
        "prefilter_far": Setting(8.0, "... where a pixel covers ~6 texels or more (low in the sky: detail finer than a pixel)",
                                 range=(0.25, 16)),
        "star_cover": Setting(6.0, "how much cloud opacity hides the stars: they show e^(-cover T)",
                              range=(0, 100)),
        "horizon_fade": Setting(0.25, "dir.z over which alpha fades in above the horizon", range=(0, 1)),
        "scale": Setting(0.5, "size of the cloud layer relative to the screen (the sky pass upsamples it)",
                         range=(0.125, 1)),
    }
    buffers = (Buffer("sky", "SkyState", size=atmosphere.SKY_STATE_BYTES),)   # this frame's lights
    # the density with its mip chain (written in update, from the same array as cloud_density)
    images = (Image("density_mips", texture=lambda p, ctx: mipped_texture(ctx.device, cirrus_density(DENSITY_SIZE))),)
    samplers = (Sampler("wrap_sampler", address=("repeat", "repeat"), mipmap="linear"),)
    programs = {"plane": Fullscreen("high_clouds.wgsl", ("frame", Use("density_mips", "density_tex"),
                                                         "wrap_sampler", "sky", "settings"),
                                    targets=("cloud_layer", "cloud_cover"))}

    def __init__(self, density: np.ndarray | None = None):
        # A crafted density (tests) replaces the procedural texture; same size.
        self.density = density
        self._uploaded = None

    def update(self, ctx) -> None:
        tex, mipped = ctx.textures["cloud_density"], ctx.texture_of(self, "density_mips")
        if self._uploaded != (tex, mipped, id(self.density)):   # once per allocation: the density is static
            d = cirrus_density(DENSITY_SIZE) if self.density is None else np.asarray(self.density, np.uint8)
            mipped_texture(ctx.device, d, tex)     # mip 0: the captured resource
            mipped_texture(ctx.device, d, mipped)
            self._uploaded = (tex, mipped, id(self.density))
        ctx.write_buffer(self, "sky", atmosphere.pack_sky_state(atmosphere.state_for(ctx.inputs.scene.sun)))
