"""Volumetric height fog after the main pass (docs/atmosphere-effects.md#fog, CryEngine's form).

Density falls off exponentially with height, rho(z) = density * e^(c z), c = -1 / falloff_height
(0: constant density). Along the ray camera -> P (vector v from linear depth, length L) the
optical depth integrates in closed form:
    tau = L rho(z_cam) (e^(c v.z) - 1) / (c v.z)        (L rho(z_cam) when |c v.z| < 0.01)
transmittance T = e^-tau; CryEngine's distance ramp r = saturate((L - start) / (end - start)),
r = r (2 - r), r = r infl + (1 - infl); fog amount A = (1 - T) r; visibility max(1 - A, clamp);
out = lerp(fog colour, scene, visibility), as a premultiplied blend into hdr_color. Sky pixels
use L = far.

The fog colour comes from the atmosphere model: the sky LUT's radiance in the view direction,
taken at the horizon for rays that point down (the in-scattered light of a long horizontal ray:
aerial perspective), with the phase functions, so the fog glows toward the sun through the Mie
phase and reddens at dusk with the sky. The model over the upper hemisphere is a table (TABLE x
TABLE texels, a hemi-octahedral map with the horizon on its border: 4 x 255 texels around the
horizon, 0.35 degrees each, finer than the LUT's own 5.6), and the full-screen pass takes one
bilinear tap of it; the model per pixel (four LUT taps, an atan2, an asin and two phase
functions) was half the pass's cost on lavapipe. With the fog's mie_g equal to the sky's (the
default) that table is the sky pass's own `sky_view`, read as it is; otherwise a small compute
program evaluates the fog's into `fog_colour`, again only when the sky state or mie_g changed
(both tables persist across frames). The visibility is also written to `fog_visibility` for
captures.

Choices (unconfirmed): a full-screen fragment pass (blending is what CryEngine used and WebGPU
cannot read-modify-write an rgba16float storage texture); density 1.2e-4 / m at sea level with a
200 m falloff height (clear tropical air, a visual range near 30 km: about 38 % of the light
crosses 8 km at sea level, 92 % crosses the island; 2.5e-4 hid the sea in a brown haze);
ramp off by default (influence 0).
"""

from __future__ import annotations

from ...graph import Buffer, Compute, Fullscreen, Pass, Sampler, Setting, Tex, Use, write
from ...graph.context import unchanged
from ...scene import atmosphere

TABLE = 256   # texels a side of the fog colour table

KEEP_ALPHA = {"src_factor": "zero", "dst_factor": "one", "operation": "add"}
# out = fog (1 - vis) + scene vis: the shader writes (fog (1 - vis), vis), alpha kept
FOG_BLEND = {"color": {"src_factor": "one", "dst_factor": "src-alpha", "operation": "add"}, "alpha": KEEP_ALPHA}


class FogPass(Pass):
    name = "fog"
    purpose = "height fog from linear depth, analytic along the view ray, coloured by the atmosphere"
    inputs = ("linear_depth", "sky_lut", "sky_view")
    modifies = ("hdr_color",)
    outputs = (Tex("fog_visibility", "r16float", neutral=(1.0, 0, 0, 0), display="unit",
                   about="fraction of the scene that the fog lets through (1 = clear)"),
               # an output, not pooled scratch: kept while the sky stands still (a mie_g of its own only)
               Tex("fog_colour", "rgba16float", fixed=(TABLE, TABLE), storage=True, display="hdr",
                   about="the fog colour over the upper hemisphere, when its mie_g is not the sky's"),)
    settings = {
        "density": Setting(1.2e-4, "extinction per metre at sea level", range=(0, 1)),
        "falloff_height": Setting(200.0, "metres per e-fold of density (0: constant density)", range=(0, 1e5)),
        "ramp_start": Setting(0.0, "CryEngine's distance ramp: start (metres)", range=(0, 1e6)),
        "ramp_end": Setting(100.0, "CryEngine's distance ramp: end (metres)", range=(0, 1e6)),
        "ramp_influence": Setting(0.0, "0: no ramp, 1: fog fades in over the ramp", range=(0, 1)),
        "min_visibility": Setting(0.0, "CryEngine's clamp", range=(0, 1)),
        "mie_g": Setting(atmosphere.MIE_G, "Mie asymmetry of the fog colour's phase", range=(-0.99, 0.99)),
    }
    buffers = (Buffer("sky", "SkyState", size=atmosphere.SKY_STATE_BYTES),)   # this frame's sun and moon
    samplers = (Sampler("lut_sampler", address=("repeat", "clamp-to-edge")),   # the sky LUT's addressing
                Sampler("table_sampler"))
    programs = {
        # the sky pass's table program (one source for both), bound to the fog's settings (mie_g)
        "table": Compute("../sky/sky_table.wgsl", ("frame", "sky_lut", "lut_sampler", "sky", "settings",
                                                   write("fog_colour", "table_out")), grid="fog_colour"),
        # the sky's table (the fog's mie_g is the sky's, or the sky is off and both are 0) ...
        "fog": Fullscreen("fog.wgsl", ("frame", "linear_depth", Use("sky_view", "fog_colour"), "table_sampler",
                                       "settings"), targets=(("hdr_color", FOG_BLEND), "fog_visibility")),
        # ... or its own
        "fog_own": Fullscreen("fog.wgsl", ("frame", "linear_depth", "fog_colour", "table_sampler", "settings"),
                              targets=(("hdr_color", FOG_BLEND), "fog_visibility")),
    }

    def __init__(self):
        self.tables = 0           # fog_colour evaluations so far
        self._key = None

    def setup(self, ctx) -> None:
        self._key = None

    def neutralised(self, ctx) -> None:
        self._key = None          # the graph cleared fog_colour

    def update(self, ctx) -> None:
        sky = ctx.inputs.params.get("sky")
        g = float(self.value(ctx, "mie_g"))
        # a sky pass that is off leaves sky_lut and sky_view at 0: the same table either way
        self._own = sky is not None and "sky" not in ctx.graph.disabled and g != float(sky["mie_g"])
        if not self._own:
            return
        state = atmosphere.state_for(ctx.inputs.scene.sun)
        key = (ctx.textures["sky_lut"], ctx.textures["fog_colour"], state, g)
        self._due = not (self._key is not None and unchanged(self._key[:3], key[:3]) and self._key[3] == key[3])
        self._key = key
        if self._due:
            ctx.write_buffer(self, "sky", atmosphere.pack_sky_state(state))

    def encode(self, ctx, encoder) -> None:
        if self._own and self._due:
            cp = ctx.compute_pass(encoder)
            ctx.program(self, "table").dispatch(ctx, cp)
            cp.end()
            self.tables += 1
        prog = ctx.program(self, "fog_own" if self._own else "fog")
        rp = ctx.render_pass(encoder, color_attachments=[
            {"view": ctx.view(t if isinstance(t, str) else t[0]), "load_op": "load", "store_op": "store"}
            for t in prog.program.targets])
        prog.draw(ctx, rp)
        rp.end()
