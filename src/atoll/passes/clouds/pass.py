"""Clouds (crysis-techniques.md sections 5 and 6): the high cloud plane and the low cloud clusters.

high_clouds: one plane parallel to the ground, `height` metres up, drawn over the sky's far-plane
pixels. Its density comes from a procedural, tileable cirrus texture (clouds/texture.py) that the
wind moves with Settings.seconds; shading is CryEngine's DistanceClouds: opacity = T(uv), a trace
of 8 taps toward the light at a fixed texture-space step, density = sum_{i=0..7} T(uv + i toL
step), c = 2^(-attenuation density), colour = lerp(sky_mul sky, sun_mul sun, c), alpha =
opacity^alpha_saturation, blended premultiplied. toL is the key light's direction in the plane's
tangent space (world x, y). Sun and sky colours come from the atmosphere model at the plane's
height (so the clouds stay lit for a while after sunset on the ground).

Choices (unconfirmed): CryEngine's step 0.004, attenuation 0.6 and saturation 2; the colour
multipliers differ from CE5's 4 and 1.5 because atoll's light is in E/pi units (sun_mul 0.5,
sky_mul 1.5 as CE); 6 km up, one texture tile per 9 km; alpha fades out near the horizon, where the
plane's texels shrink below a pixel and would alias.
"""

from __future__ import annotations

import numpy as np

from ...graph import Pass, Tex
from ...graph.compute import linear_sampler, uniform_buffer
from ...scene import atmosphere
from .texture import cirrus_density

DENSITY_SIZE = 256


class HighCloudsPass(Pass):
    name = "high_clouds"
    purpose = "high cloud plane: density texture traced 8 steps toward the sun, over the sky"
    reads = ("linear_depth",)
    modifies = ("hdr_color",)
    creates = (Tex("cloud_density", "r8unorm", fixed=(DENSITY_SIZE, DENSITY_SIZE), display="unit",
                   about="high cloud density (procedural, tileable)"),)
    params = {
        "height": atmosphere.HIGH_CLOUD_HEIGHT,
        "tile": 9000.0,            # metres of plane per texture repeat
        "step": 0.004,             # texture-space step of the 8-tap trace
        "attenuation": 0.6,
        "alpha_saturation": 2.0,
        "sun_mul": 1.2,
        "sky_mul": 1.5,
        "wind_x": 12.0,            # metres per second
        "wind_y": 4.0,
        "horizon_fade": 0.12,      # dir.z over which alpha fades in above the horizon
    }

    def __init__(self, density: np.ndarray | None = None):
        # A crafted density (tests) replaces the procedural texture; same size.
        self.density = density
        self._uploaded = None

    def setup(self, ctx) -> None:
        module = ctx.shader(__file__, "high.wgsl")
        self._uploaded = None
        self.pipeline = ctx.pipeline(self.name, lambda: ctx.device.create_render_pipeline(
            label=self.name, layout="auto",
            vertex={"module": module, "entry_point": "vs_fullscreen"},
            primitive={"topology": "triangle-list"},
            fragment={"module": module, "entry_point": "fs_main", "targets": [{"format": "rgba16float", "blend": {
                "color": {"src_factor": "one", "dst_factor": "one-minus-src-alpha", "operation": "add"},
                "alpha": {"src_factor": "zero", "dst_factor": "one", "operation": "add"}}}]}))

    def encode(self, ctx, encoder) -> None:
        tex = ctx.textures["cloud_density"]
        if self._uploaded is not tex:
            d = cirrus_density(DENSITY_SIZE) if self.density is None else np.asarray(self.density, np.uint8)
            ctx.device.queue.write_texture({"texture": tex, "mip_level": 0, "origin": (0, 0, 0)},
                                           np.ascontiguousarray(d).tobytes(),
                                           {"offset": 0, "bytes_per_row": DENSITY_SIZE, "rows_per_image": DENSITY_SIZE},
                                           (DENSITY_SIZE, DENSITY_SIZE, 1))
            self._uploaded = tex
        state = atmosphere.state_for(ctx.inputs.scene.sun)
        sky = uniform_buffer(ctx, "high-clouds-sky-state", atmosphere.pack_sky_state(state))
        sampler = linear_sampler(ctx, "repeat", "repeat")
        bind = ctx.device.create_bind_group(layout=self.pipeline.get_bind_group_layout(0), entries=[
            {"binding": 0, "resource": {"buffer": ctx.frame_buffer}},
            {"binding": 1, "resource": ctx.view("linear_depth")},
            {"binding": 2, "resource": ctx.view("cloud_density")},
            {"binding": 3, "resource": sampler},
            {"binding": 4, "resource": {"buffer": sky}},
            {"binding": 5, "resource": {"buffer": ctx.params_buffer()}},
        ])
        rp = ctx.render_pass(encoder, color_attachments=[
            {"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"}])
        rp.set_pipeline(self.pipeline)
        rp.set_bind_group(0, bind)
        rp.draw(3)
        rp.end()


from .low import LowCloudsPass  # noqa: E402,F401  (the low cloud impostors: clouds/low.py)
