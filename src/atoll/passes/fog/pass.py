"""Volumetric height fog after the main pass (crysis-techniques.md section 18, CryEngine's form).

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
aerial perspective), phases applied per pixel, so the fog glows toward the sun through the Mie
phase and reddens at dusk with the sky. The visibility is also written to `fog_visibility` for
captures.

Choices (unconfirmed): a full-screen fragment pass (blending is what CryEngine used and WebGPU
cannot read-modify-write an rgba16float storage texture); density 1.2e-4 / m at sea level with a
200 m falloff height (clear tropical air, a visual range near 30 km: about 38 % of the light
crosses 8 km at sea level, 92 % crosses the island; 2.5e-4 hid the sea in a brown haze);
ramp off by default (influence 0).
"""

from __future__ import annotations

from ...graph import Pass, Tex
from ...graph.compute import linear_sampler, uniform_buffer
from ...scene import atmosphere


class FogPass(Pass):
    name = "fog"
    purpose = "height fog from linear depth, analytic along the view ray, coloured by the atmosphere"
    reads = ("linear_depth", "sky_lut")
    modifies = ("hdr_color",)
    creates = (Tex("fog_visibility", "r16float", neutral=(1.0, 0, 0, 0), display="unit",
                   about="fraction of the scene that the fog lets through (1 = clear)"),)
    params = {
        "density": 1.2e-4,        # extinction per metre at sea level
        "falloff_height": 200.0,  # metres per e-fold of density (0: constant density)
        "ramp_start": 0.0,        # CryEngine's distance ramp (metres)
        "ramp_end": 100.0,
        "ramp_influence": 0.0,    # 0: no ramp, 1: fog fades in over the ramp
        "min_visibility": 0.0,    # CryEngine's clamp
        "mie_g": atmosphere.MIE_G,
    }

    def setup(self, ctx) -> None:
        module = ctx.shader(__file__, "fog.wgsl")
        keep_alpha = {"src_factor": "zero", "dst_factor": "one", "operation": "add"}
        self.pipeline = ctx.pipeline(self.name, lambda: ctx.device.create_render_pipeline(
            label=self.name, layout="auto",
            vertex={"module": module, "entry_point": "vs_fullscreen"},
            primitive={"topology": "triangle-list"},
            fragment={"module": module, "entry_point": "fs_main", "targets": [
                {"format": "rgba16float", "blend": {
                    "color": {"src_factor": "one", "dst_factor": "src-alpha", "operation": "add"},
                    "alpha": keep_alpha}},
                {"format": "r16float"}]}))

    def encode(self, ctx, encoder) -> None:
        state = atmosphere.state_for(ctx.inputs.scene.sun)
        sky = uniform_buffer(ctx, "fog-sky-state", atmosphere.pack_sky_state(state))
        sampler = linear_sampler(ctx, "repeat", "clamp-to-edge")   # the sky LUT's addressing
        bind = ctx.device.create_bind_group(layout=self.pipeline.get_bind_group_layout(0), entries=[
            {"binding": 0, "resource": {"buffer": ctx.frame_buffer}},
            {"binding": 1, "resource": ctx.view("linear_depth")},
            {"binding": 2, "resource": ctx.view("sky_lut")},
            {"binding": 3, "resource": sampler},
            {"binding": 4, "resource": {"buffer": sky}},
            {"binding": 5, "resource": {"buffer": ctx.params_buffer()}},
        ])
        rp = ctx.render_pass(encoder, color_attachments=[
            {"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"},
            {"view": ctx.view("fog_visibility"), "clear_value": (1.0, 0, 0, 0), "load_op": "clear", "store_op": "store"}])
        rp.set_pipeline(self.pipeline)
        rp.set_bind_group(0, bind)
        rp.draw(3)
        rp.end()
