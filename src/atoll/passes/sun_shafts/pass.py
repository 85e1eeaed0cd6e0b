"""Sun shafts, three radial passes, and the soft-light composite (crysis-techniques.md section 25).

After the resolve, as the report orders it, in LDR:
1. mask at 1/4 size from the linear depth: depth == 1 (sky) lets light pass, geometry blocks
   (four taps per 4x4 block): (sky brightness, sky fraction, geometry fraction);
2. three radial passes toward the sun's screen position, 8 bilinear taps each with weights
   1 - i/8 and gain 2/8, at steps 0.1, 0.025, 0.01 of the way to the sun (8^3 = 512 virtual
   samples); the first also attenuates with distance from the sun,
   saturate(1 - attenuation * distance in screen heights)^2 (CE5's is linear but applied in
   every pass; one squared falloff leaves no visible ring where it ends);
3. composite, reading a copy of the tone-mapped image (`ldr_scene`) and writing `ldr_color`:
       lit = a + rays * shafts.r * tint * (1 - a)                              (screen-like add)
       out = softlight(lit, 0.5 + 0.5 * amount * (shafts.g * tint - shafts.b))  (pegtop)
   tint = the sun's colour over its largest channel. Toward the sun, open sky brightens and the
   streaks behind occluders darken; far from it the shafts are 0 and b = 0.5 is the identity.

The sun's screen position is the projection of its direction (a point at infinity) through the
camera's view_proj; `facing` = dot(sun direction, camera forward). The pass is skipped (no
composite: ldr_color stays the resolve's image, the shaft textures are cleared to 0) when the
sun is behind the camera (facing <= 0), below the horizon (no sunlight) or so far off screen
that the attenuation leaves nothing, and faded in over facing 0..0.3 so it does not pop. Disabled, ldr_color is the resolve's image as well.

Choices where the sources are silent: the composite's b (CE5's b = 0.5 + 0.5 sunColour mask only
brightens; the report says soft light makes some regions brighter and others darker, so the
blocked fraction pulls b below 0.5); the blend works on the display-encoded LDR values, as an
image editor's soft light does (no second sRGB encoding); the third step 0.01 (inferred in the
spec); attenuation 1.5 (zero 2/3 of a screen height from the sun), amount 0.4, rays 0.4.
"""

from __future__ import annotations

import numpy as np

from ...graph import Pass, Tex
from ...graph.compute import Dispatch, linear_sampler, uniform_buffer

STEPS = (0.1, 0.025, 0.01)


def sun_screen(camera, sun_dir) -> tuple[np.ndarray, float]:
    """(sun uv with origin top-left, facing): the sun direction projected as a point at infinity."""
    clip = camera.view_proj() @ np.append(np.asarray(sun_dir, np.float64), 0.0)
    facing = float(np.dot(camera.basis()[2], sun_dir))
    w = clip[3] if abs(clip[3]) > 1e-9 else 1e-9
    ndc = clip[:2] / w
    return np.array([0.5 + 0.5 * ndc[0], 0.5 - 0.5 * ndc[1]]), facing


def _tex(name: str, about: str) -> Tex:
    return Tex(name, "rgba16float", scale=0.25, storage=True, about=about, display="unit")


class SunShaftsPass(Pass):
    name = "sun_shafts"
    purpose = "sun-shaft mask from depth == 1, 3 radial passes toward the sun, soft-light composite in LDR"
    reads = ("linear_depth",)
    creates = (
        Tex("ldr_scene", "rgba8unorm", about="the resolve's LDR image, before the shafts (composite input)"),
        _tex("shafts_mask", "sky brightness, sky (light passes), geometry (blocks); 1/4 size"),
        _tex("shafts_1", "radial pass 1 (step 0.1, distance attenuation)"),
        _tex("shafts_2", "radial pass 2 (step 0.025)"),
        _tex("shafts", "radial pass 3 (step 0.01): rays, visible, blocked"),
    )
    modifies = ("ldr_color",)
    params = {"amount": 0.4, "rays": 0.4, "attenuation": 1.5}

    def _radial(self, ctx, k: int, data: np.ndarray):
        return uniform_buffer(ctx, f"sun-shafts-radial-{k}", np.asarray(data, np.float32).tobytes())

    def setup(self, ctx) -> None:
        lin = linear_sampler(ctx)
        self.radial = [self._radial(ctx, k, np.zeros(8)) for k in range(3)]
        self.composite_buf = uniform_buffer(ctx, "sun-shafts-composite", np.zeros(8, np.float32).tobytes())
        chain = ["shafts_mask", "shafts_1", "shafts_2", "shafts"]
        self.steps = [Dispatch(ctx, __file__, "shafts_mask.wgsl", ["linear_depth", "ldr_scene", "shafts_mask"],
                               "shafts_mask")]
        self.steps += [Dispatch(ctx, __file__, "shafts_radial.wgsl", [self.radial[k], chain[k], lin, chain[k + 1]],
                                chain[k + 1]) for k in range(3)]
        self.steps.append(Dispatch(ctx, __file__, "shafts_composite.wgsl",
                                   [self.composite_buf, "ldr_scene", "shafts", lin, "ldr_color"], "ldr_color"))
        self.info = {}

    def encode(self, ctx, encoder) -> None:
        sun = ctx.inputs.scene.sun
        color = np.asarray(sun.color(), np.float64)
        uv, facing = sun_screen(ctx.inputs.camera, sun.direction())
        fade = float(np.clip(facing / 0.3, 0.0, 1.0))
        p = ctx.inputs.params[self.name]
        aspect = ctx.width / ctx.height
        # how far the sun lies outside the screen, in screen heights: past 1 / attenuation the
        # attenuated shafts are 0 on every pixel, so there is nothing to composite
        out_u, out_v = max(0.0, -uv[0], uv[0] - 1.0) * aspect, max(0.0, -uv[1], uv[1] - 1.0)
        too_far = p["attenuation"] > 0 and float(np.hypot(out_u, out_v)) * p["attenuation"] >= 1.0
        skipped = facing <= 0.0 or color.max() < 1e-4 or too_far
        self.info = {"sun_uv": [round(float(x), 4) for x in uv], "facing": round(facing, 4),
                     "fade": round(fade, 4), "skipped": bool(skipped)}
        size = ctx.textures["ldr_color"].size
        encoder.copy_texture_to_texture({"texture": ctx.textures["ldr_color"]}, {"texture": ctx.textures["ldr_scene"]},
                                        (size[0], size[1], 1))
        if skipped:
            for t in self.creates[1:]:
                ctx.render_pass(encoder, color_attachments=[{"view": ctx.view(t.name), "clear_value": (0, 0, 0, 0),
                                                             "load_op": "clear", "store_op": "store"}]).end()
            return
        for k, step in enumerate(STEPS):
            ctx.device.queue.write_buffer(self.radial[k], 0, np.array(
                [uv[0], uv[1], step, p["attenuation"], aspect, 1.0 if k == 0 else 0.0, 0, 0], np.float32).tobytes())
        tint = color / color.max()
        self.info["tint"] = [round(float(x), 4) for x in tint]
        ctx.device.queue.write_buffer(self.composite_buf, 0, np.array(
            [p["rays"] * fade, p["amount"] * fade, 0, 0, *tint, 0], np.float32).tobytes())
        cp = ctx.compute_pass(encoder)
        for step in self.steps:
            step.run(cp)
        cp.end()

    def report(self, ctx) -> dict:
        """frame.json: where the sun was on screen and whether the shafts ran."""
        return dict(self.info)
