"""Physically based sky at the far plane (docs/sky.md#sky).

The pass uploads the atmosphere model's sky LUT (scene/atmosphere.py: Nishita single
scattering integrated in numpy for this time of day, Rayleigh and Mie in-scattering stored
*without* their phase functions, for the sun and for the moon) into `sky_lut`, which the fog reads
too; the procedural moon texture is a static image, made once per device. CryEngine updated its
sky-dome textures on the CPU too; here the LUT is re-uploaded only when the sun or the moon moved
(the model is cached per time of day).

sky: first a small compute program evaluates the model (the phase functions applied to the LUT,
so the sun's halo stays sharp at any LUT size) over the upper hemisphere into `sky_view`, TABLE x
TABLE texels in a hemi-octahedral map (shaders/atmosphere.wgsl hemi_table_uv: the horizon on
the border, 0.35 degrees a texel there; no trigonometry to look up), only when the sky state or
mie_g changed. Then, on every pixel whose linear depth is 1 (the far plane), a full-screen
fragment pass, the HDR target's first writer (lavapipe writes a render target faster than a
compute shader's textureStore), takes the model from it with one bilinear tap (within 1 % of the per-pixel model, tests/test_sky.py; the
model per pixel, four LUT taps, an atan2, an asin and two phase functions, was 40 % of the pass
on lavapipe) and adds the sun's disc (limb-darkened, radiance = sunlight / solid angle,
capped for rgba16float), the moon from its texture at the moon's direction, lit by the sun with
Lommel-Seeliger shading (so its phase follows the real geometry and the full moon looks flat, as
it does), with CryEngine's corona C / (1.05 + m k), m = 1 - dir.moon, and stars that turn with
sidereal time and fade as the sky brightens. The high clouds' layer (passes/high_clouds, drawn
small before this pass) goes over all of it with one bilinear tap: the sky's radiance times
1 - alpha plus the clouds' premultiplied colour, the stars times 1 - max(alpha, cover). Geometry
pixels are left alone: the triangle lies at the far plane with the depth test EQUAL against the
prepass's depth (graph/declare.py Fullscreen far_only; a graph without a prepass, as pass tests build, shades them 0), so the rasteriser rejects them before the
shader runs (about half the pass at the beach), and the main pass writes every one of them.

Choices (unconfirmed in the reference): LUT 64 x 32 per block (CE5's sky-dome size), elevation
mapped v = sqrt(el / 90 deg); the moon drawn 3x its true size (CryEngine exposes a moon size
too; at 60 degrees field of view the true moon is 5 pixels wide at 720p); 0.26 deg true radius.
"""

from __future__ import annotations

import math

from ...graph import Buffer, Compute, Fullscreen, Image, Input, Pass, Sampler, Setting, Tex, Use, write
from ...graph.context import unchanged
from ...scene import atmosphere
from .moon import moon_texture

LUT_SIZE = (atmosphere.LUT_WIDTH, atmosphere.LUT_HEIGHT * atmosphere.LUT_BLOCKS)
TABLE = 256   # texels a side of sky_view (as the fog's own table, passes/fog)
MOON_SIZE = 256


class SkyPass(Pass):
    name = "sky"
    purpose = "sky radiance at the far plane: LUT x phase per pixel, sun disc, moon, stars"
    # the high clouds (none: a clear sky)
    # depth: the prepass's, as the sky's depth attachment (a graph without it, as pass tests
    # build, shades every pixel and gives geometry 0)
    inputs = ("linear_depth", Input("depth", optional=True), Input("cloud_layer", optional=True, format="rgba16float"),
              Input("cloud_cover", optional=True, format="r8unorm"))
    outputs = (
        Tex("hdr_color", "rgba16float", storage=True, about="the HDR scene (linear light)"),
        Tex("sky_lut", "rgba16float", fixed=LUT_SIZE, display="hdr",
            about="sky in-scattering without phase: sun Rayleigh, sun Mie, moon Rayleigh, moon Mie (stacked)"),
        # an output, not pooled scratch: it persists while the sky stands still, and the fog reads it
        Tex("sky_view", "rgba16float", fixed=(TABLE, TABLE), storage=True, display="hdr",
            about="the model's radiance over the upper hemisphere (hemi-octahedral; the horizon on the border)"),
    )
    settings = {
        "mie_g": Setting(atmosphere.MIE_G, "Mie asymmetry of the per-pixel phase (the LUT has none)",
                         range=(-0.99, 0.99)),
        "sun_size": Setting(1.0, "the sun disc's radius, x its true 0.27 degrees", range=(0, 100)),
        "moon_size": Setting(3.0, "the moon's drawn radius, x its true 0.26 degrees", range=(0, 100)),
        "moon_glow": Setting(0.04, "corona amount C (of the moonlight colour)", range=(0, 100)),
        "glow_inner": Setting(4000.0, "k of the inner corona 1 / (1.05 + m k)", range=(0, 1e6)),
        "glow_outer": Setting(60.0, "k of the outer corona", range=(0, 1e6)),
        "stars": Setting(1.0, "star brightness (0: none)", range=(0, 100)),
        "earthshine": Setting(0.02, "light on the moon's night side, of its lit side", range=(0, 1)),
        "moon": Setting(1.0, "the moon's disc (0: not drawn; its corona stays)", range=(0, 1)),
    }
    # procedural moon: albedo (rgb, x0.5) with maria and craters, disc in alpha
    images = (Image("moon_albedo", "rgba8unorm", lambda p: moon_texture(MOON_SIZE)),)
    buffers = (Buffer("sky", "SkyState", size=atmosphere.SKY_STATE_BYTES),)   # this frame's sun, moon, stars
    samplers = (Sampler("lut_sampler", address=("repeat", "clamp-to-edge")),   # the LUT's own addressing
                Sampler("layer_sampler"))                                       # the cloud layer's upsampling
    programs = {"table": Compute("sky_table.wgsl", ("frame", "sky_lut", "lut_sampler", "sky", "settings",
                                                    write("sky_view", "table_out")), grid="sky_view"),
                "sky": Fullscreen("sky.wgsl", ("frame", "linear_depth", "sky_view", Use("moon_albedo", "moon_tex"),
                                               "lut_sampler", "sky", "settings", "cloud_layer", "cloud_cover",
                                               "layer_sampler"),
                                  targets=("hdr_color",), defines=lambda p, ctx: p._shows(ctx),
                                  far_only=lambda p, ctx: "depth" in ctx.textures)}

    def __init__(self):
        self.uploads = 0          # LUT uploads so far (the LUT is reused while the sky is still)
        self.tables = 0           # sky_view evaluations so far (likewise)
        self._key = None
        self._table_key = None

    def setup(self, ctx) -> None:
        self._key = self._table_key = None   # new textures, or a reloaded shader

    def neutralised(self, ctx) -> None:
        self._key = self._table_key = None   # the graph cleared sky_lut and sky_view

    def _shows(self, ctx) -> dict:
        """Whether the sun, the moon and the stars can reach any sky pixel this frame (else the
        shader is built without their maths; the image is the same). The sun, the moon and the
        stars are 0 at dir.z <= -0.01; the sun's disc ends a pixel past its radius; the moon's
        corona is 0 at moon_dir.z <= -0.02, its disc ends half a pixel past its radius. The
        stars fade to 0 where the sky's luminance reaches 1/60: nowhere while the sun's Rayleigh
        light alone (the LUT's least texel x the least Rayleigh phase, 3 / (16 pi)) is twice that."""
        if ctx.inputs.scene is None:
            return {"SUN": "true", "MOON": "true", "STARS": "true"}
        state = atmosphere.state_for(ctx.inputs.scene.sun)
        p = self.values(ctx)
        cam = ctx.inputs.camera
        # the angular size of a pixel (as sky.wgsl's px); before the first frame's camera, 3 degrees
        px = 2.0 * math.tan(math.radians(cam.fov_y_deg) / 2) * cam.aspect / max(ctx.width, 1) if cam else 0.05
        reach = math.asin(max(-1.0, min(1.0, float(state.moon_dir[2])))) + math.atan(
            math.tan(atmosphere.MOON_RADIUS * p["moon_size"]) + px) + 1e-3
        moon = (p["moon"] > 0 or p["moon_glow"] > 0) and (state.moon_dir[2] > -0.02 or reach > math.asin(-0.01))
        sun_reach = (math.asin(max(-1.0, min(1.0, float(state.sun_dir[2]))))
                     + atmosphere.SUN_RADIUS * p["sun_size"] + px + 1e-3)
        sun = p["sun_size"] > 0 and sun_reach > math.asin(-0.01)
        stars = p["stars"] > 0 and _least_rayleigh_luminance(state) < 2.0 / 60.0
        return {"SUN": "true" if sun else "false", "MOON": "true" if moon else "false",
                "STARS": "true" if stars else "false"}

    def _upload_lut(self, ctx, state) -> None:
        tex = ctx.textures["sky_lut"]
        key = (tex, state)
        if unchanged(self._key, key):
            return
        atmosphere.write_lut(ctx.device.queue, tex, state)
        self._key = key
        self.uploads += 1

    def report(self, ctx) -> dict:
        st = atmosphere.state_for(ctx.inputs.scene.sun)
        return {"sun_light": st.sun_light.tolist(), "ambient": st.ambient.tolist(),
                "moon_direction": st.moon_dir.tolist(), "moon_lit_fraction": st.moon_fraction,
                "moon_light": st.moon_light.tolist(), "zenith": st.zenith.tolist(), "horizon": st.horizon.tolist()}

    def update(self, ctx) -> None:
        state = atmosphere.state_for(ctx.inputs.scene.sun)
        self._upload_lut(ctx, state)
        p = self.values(ctx)
        ctx.write_buffer(self, "sky", atmosphere.pack_sky_state(state, p["moon_size"], p["sun_size"]))
        # sky_view follows the LUT (the state), its directions (the state) and mie_g alone
        key = (ctx.textures["sky_lut"], ctx.textures["sky_view"], state, float(p["mie_g"]))
        self._table_due = not (self._table_key is not None and unchanged(self._table_key[:3], key[:3])
                               and self._table_key[3] == key[3])
        self._table_key = key

    def encode(self, ctx, encoder) -> None:
        """The table only when what it is made from changed (a still sky: the sky program alone)."""
        if self._table_due:
            cp = ctx.compute_pass(encoder)
            ctx.program(self, "table").dispatch(ctx, cp)
            cp.end()
            self.tables += 1
        # Only the far plane's pixels are shaded (the depth test, before the shader): the rest keep
        # what they held, and the main pass writes each of them (its depth EQUAL covers every
        # pixel the prepass drew).
        depth = {"depth_stencil_attachment": {"view": ctx.view("depth"), "depth_read_only": True,
                                              "stencil_read_only": True}} if "depth" in ctx.textures else {}
        rp = ctx.render_pass(encoder, color_attachments=[
            {"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"}], **depth)
        ctx.program(self, "sky").draw(ctx, rp)
        rp.end()


def _least_rayleigh_luminance(state) -> float:
    """A floor under the model's luminance in any direction: the sun's Rayleigh block's least
    texel x the least Rayleigh phase (the other three terms add to it). Kept per state."""
    kept = _LEAST.get(id(state))
    if kept is None or kept[0] is not state:
        if len(_LEAST) > 64:
            _LEAST.clear()
        block = state.lut[:atmosphere.LUT_HEIGHT, :, :3]
        kept = (state, float((block @ (0.2126, 0.7152, 0.0722)).min()) * 3.0 / (16.0 * math.pi))
        _LEAST[id(state)] = kept
    return kept[1]


_LEAST: dict = {}
