"""Physically based sky at the far plane (crysis-techniques.md section 17).

The pass uploads the atmosphere model's sky LUT (scene/atmosphere.py: Nishita single
scattering integrated in numpy for this time of day, Rayleigh and Mie in-scattering stored
*without* their phase functions, for the sun and for the moon) and the procedural moon texture.
CryEngine updated its sky-dome textures on the CPU too; here the LUT is re-uploaded only when the
sun or the moon moved (the model is cached per time of day).

sky: a compute pass over every pixel whose linear depth is 1 (the far plane), the HDR target's
first writer. Per pixel it applies the phase functions to the LUT (so the sun's halo stays sharp
at any LUT size), then adds the sun's disc (limb-darkened, radiance = sunlight / solid angle,
capped for rgba16float), the moon from its texture at the moon's direction, lit by the sun with
Lommel-Seeliger shading (so its phase follows the real geometry and the full moon looks flat, as
it does), with CryEngine's corona C / (1.05 + m k), m = 1 - dir.moon, and stars that turn with
sidereal time and fade as the sky brightens. Geometry pixels get 0 (the main pass shades them).

Choices (unconfirmed in the reference): LUT 64 x 32 per block (CE5's sky-dome size), elevation
mapped v = sqrt(el / 90 deg); the moon drawn 3x its true size (CryEngine exposes a moon size
too; at 60 degrees field of view the true moon is 5 pixels wide at 720p); 0.26 deg true radius.
"""

from __future__ import annotations

import numpy as np

from ...graph import Pass, Tex
from ...graph.context import unchanged
from ...graph.compute import linear_sampler, uniform_buffer
from ...scene import atmosphere
from .moon import moon_texture

LUT_SIZE = (atmosphere.LUT_WIDTH, atmosphere.LUT_HEIGHT * atmosphere.LUT_BLOCKS)
MOON_SIZE = 256


def lut_sampler(ctx):
    """Bilinear, azimuth repeating, elevation clamped: the LUT's own addressing."""
    return linear_sampler(ctx, "repeat", "clamp-to-edge")


def _upload(ctx, name: str, array: np.ndarray) -> None:
    tex = ctx.textures[name]
    a = np.ascontiguousarray(array)
    ctx.device.queue.write_texture({"texture": tex, "mip_level": 0, "origin": (0, 0, 0)}, a.tobytes(),
                                   {"offset": 0, "bytes_per_row": a.shape[1] * a.shape[2] * a.itemsize,
                                    "rows_per_image": a.shape[0]}, (a.shape[1], a.shape[0], 1))


class SkyPass(Pass):
    name = "sky"
    purpose = "sky radiance at the far plane: LUT x phase per pixel, sun disc, moon, stars"
    reads = ("linear_depth",)
    creates = (
        Tex("hdr_color", "rgba16float", storage=True, about="the HDR scene (linear light)"),
        Tex("sky_lut", "rgba16float", fixed=LUT_SIZE, display="hdr",
            about="sky in-scattering without phase: sun Rayleigh, sun Mie, moon Rayleigh, moon Mie (stacked)"),
        Tex("moon_albedo", "rgba8unorm", fixed=(MOON_SIZE, MOON_SIZE),
            about="procedural moon: albedo (rgb, x0.5) with maria and craters, disc in alpha"),
    )
    params = {
        "mie_g": atmosphere.MIE_G,  # Mie asymmetry of the per-pixel phase (the LUT has none)
        "sun_size": 1.0,            # the sun disc's radius, x its true 0.27 degrees
        "moon_size": 3.0,           # the moon's drawn radius, x its true 0.26 degrees
        "moon_glow": 0.04,          # corona amount C (of the moonlight colour)
        "glow_inner": 4000.0,       # k of the inner corona 1 / (1.05 + m k)
        "glow_outer": 60.0,         # k of the outer corona
        "stars": 1.0,               # star brightness (0: none)
        "earthshine": 0.02,         # light on the moon's night side, of its lit side
        "moon": 1.0,                # the moon's disc (0: not drawn; its corona stays)
    }

    def __init__(self):
        self.uploads = 0          # LUT uploads so far (the LUT is reused while the sky is still)
        self._key = None

    def _upload_model(self, ctx, state) -> None:
        key = (ctx.textures["sky_lut"], state)
        if unchanged(self._key, key):
            return
        _upload(ctx, "sky_lut", state.lut.astype(np.float16))
        _upload(ctx, "moon_albedo", moon_texture(MOON_SIZE))
        self._key = key
        self.uploads += 1

    def report(self, ctx) -> dict:
        st = atmosphere.state_for(ctx.inputs.scene.sun)
        return {"sun_light": st.sun_light.tolist(), "ambient": st.ambient.tolist(),
                "moon_direction": st.moon_dir.tolist(), "moon_lit_fraction": st.moon_fraction,
                "moon_light": st.moon_light.tolist(), "zenith": st.zenith.tolist(), "horizon": st.horizon.tolist()}

    def setup(self, ctx) -> None:
        self._key = None          # new textures after a re-allocation: upload again
        module = ctx.shader(__file__, "sky.wgsl")
        self.pipeline = ctx.pipeline(self.name, lambda: ctx.device.create_compute_pipeline(
            label=self.name, layout="auto", compute={"module": module, "entry_point": "main"}))
        self.grid = ctx.groups(*ctx.size_of("hdr_color"))

    def encode(self, ctx, encoder) -> None:
        p = ctx.inputs.params[self.name]
        state = atmosphere.state_for(ctx.inputs.scene.sun)
        self._upload_model(ctx, state)
        sky = uniform_buffer(ctx, "sky-state", atmosphere.pack_sky_state(state, p["moon_size"], p["sun_size"]))
        bind = ctx.device.create_bind_group(layout=self.pipeline.get_bind_group_layout(0), entries=[
            {"binding": 0, "resource": {"buffer": ctx.frame_buffer}},
            {"binding": 1, "resource": ctx.view("linear_depth")},
            {"binding": 2, "resource": ctx.view("hdr_color")},
            {"binding": 3, "resource": ctx.view("sky_lut")},
            {"binding": 4, "resource": ctx.view("moon_albedo")},
            {"binding": 5, "resource": lut_sampler(ctx)},
            {"binding": 6, "resource": {"buffer": sky}},
            {"binding": 7, "resource": {"buffer": ctx.params_buffer()}},
        ])
        cp = ctx.compute_pass(encoder)
        cp.set_pipeline(self.pipeline)
        cp.set_bind_group(0, bind)
        cp.dispatch_workgroups(*self.grid)
        cp.end()
