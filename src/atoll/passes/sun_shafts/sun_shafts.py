"""Sun shafts, three radial passes, and the soft-light composite (docs/post.md#sun_shafts).

After the resolve, as the report orders it, in LDR:
1. mask at 1/4 size (`scale`: 1/8 on the low preset, 1/2 on very_high) from the linear depth:
   depth == 1 (sky) lets light pass, geometry blocks (four taps per 4x4 block): (sky brightness,
   sky fraction, geometry fraction);
2. three radial passes toward the sun's screen position, 8 bilinear taps each with weights
   1 - i/8 and gain 2/8, at steps 0.1, 0.025, 0.01 of the way to the sun (8^3 = 512 virtual
   samples); the first also attenuates with distance from the sun,
   saturate(1 - attenuation * distance in screen heights)^2 (CE5's is linear but applied in
   every pass; one squared falloff leaves no visible ring where it ends);
3. composite, reading the graph's copy of the tone-mapped image (`ldr_color_before`) and
   writing `ldr_color`:
       lit = a + rays * shafts.r * tint * (1 - a)                              (screen-like add)
       out = softlight(lit, 0.5 + 0.5 * amount * (shafts.g * tint - shafts.b))  (pegtop)
   tint = the sun's colour over its largest channel. Toward the sun, open sky brightens and the
   streaks behind occluders darken; far from it the shafts are 0 and b = 0.5 is the identity.

The sun's screen position is the projection of its direction (a point at infinity) through the
camera's view_proj; `facing` = dot(sun direction, camera forward). The pass is skipped (inactive:
nothing runs, ldr_color stays the resolve's image) when the sun is behind the camera (facing <= 0),
below the horizon (no sunlight) or so far off screen that the attenuation leaves nothing, and
faded in over facing 0..0.3 so it does not pop. Disabled, ldr_color is the resolve's image as well.

Choices where the sources are silent: the composite's b (CE5's b = 0.5 + 0.5 sunColour mask only
brightens; the report says soft light makes some regions brighter and others darker, so the
blocked fraction pulls b below 0.5); the blend works on the display-encoded LDR values, as an
image editor's soft light does (no second sRGB encoding); the third step 0.01 (inferred from
commented-out CRYENGINE 5 code; docs/post.md#sun_shafts); attenuation 1.5 (zero 2/3 of a screen
height from the sun), amount 0.4, rays 0.4.
"""

from __future__ import annotations

import numpy as np

from ...graph import Buffer, Fullscreen, Modify, Pass, Sampler, Setting, Tex, Use

STEPS = (0.1, 0.025, 0.01)
CHAIN = ("shafts_mask", "shafts_1", "shafts_2", "shafts")


def sun_screen(camera, sun_dir) -> tuple[np.ndarray, float]:
    """(sun uv with origin top-left, facing): the sun direction projected as a point at infinity."""
    clip = camera.view_proj() @ np.append(np.asarray(sun_dir, np.float64), 0.0)
    facing = float(np.dot(camera.basis()[2], sun_dir))
    w = clip[3] if abs(clip[3]) > 1e-9 else 1e-9
    ndc = clip[:2] / w
    return np.array([0.5 + 0.5 * ndc[0], 0.5 - 0.5 * ndc[1]]), facing


def _tex(name: str, about: str) -> Tex:
    return Tex(name, "rgba16float", scale="scale", about=about, display="unit")


def _radial(k: int) -> Fullscreen:
    return Fullscreen("shafts_radial.wgsl", (Use(f"radial_{k}", "r"), Use(CHAIN[k], "src"), "lin"),
                      targets=(CHAIN[k + 1],))


class SunShaftsPass(Pass):
    name = "sun_shafts"
    purpose = "sun-shaft mask from depth == 1, 3 radial passes toward the sun, soft-light composite in LDR"
    inputs = ("linear_depth",)
    modifies = (Modify("ldr_color", copy=True),)
    transients = (
        _tex("shafts_mask", "sky brightness, sky (light passes), geometry (blocks); 1/4 size"),
        _tex("shafts_1", "radial pass 1 (step 0.1, distance attenuation)"),
        _tex("shafts_2", "radial pass 2 (step 0.025)"),
        _tex("shafts", "radial pass 3 (step 0.01): rays, visible, blocked"),
    )
    settings = {
        "amount": Setting(0.4, "soft-light strength: brighter toward the sun, darker behind occluders", range=(0, 10)),
        "rays": Setting(0.4, "strength of the screen-like add of the rays", range=(0, 10)),
        "attenuation": Setting(1.5, "falloff from the sun: 0 at 1/attenuation screen heights (0: none)",
                               range=(0, 100)),
        "scale": Setting(0.25, "size of the mask and the radial passes relative to the screen", range=(0.0625, 1),
                         presets={"low": 0.125, "very_high": 0.5}),
    }
    # Written in update() each frame the shafts run; storage, not uniform (see shafts_radial.wgsl)
    buffers = tuple(Buffer(f"radial_{k}", "Radial", kind="storage", size=32) for k in range(3)) + (
        Buffer("composite", "Composite", kind="storage", size=32),)
    samplers = (Sampler("lin"),)
    programs = {
        # fragment passes: on lavapipe cheaper than compute with a storage write (docs/post.md#sun_shafts)
        "mask": Fullscreen("shafts_mask.wgsl", ("frame", "settings", Use("linear_depth", "depth"),
                                                Use("ldr_color_before", "scene")), targets=("shafts_mask",)),
        **{f"radial_{k}": _radial(k) for k in range(3)},
        "composite": Fullscreen("shafts_composite.wgsl", ("frame", Use("composite", "c"), Use("ldr_color_before", "scene"),
                                                          "shafts", "lin"), targets=("ldr_color",)),
    }

    def __init__(self):
        self.info: dict = {}

    def update(self, ctx) -> None:
        # the values below follow the camera, the sun and the settings only: a still view and
        # sun keep the last frame's (and write_buffer uploads nothing that did not change)
        sun = ctx.inputs.scene.sun
        p = self.values(ctx)
        key = (ctx.inputs.camera._state(), sun._state(), ctx.width, ctx.height)
        buf = ctx.pass_buffer(self, "composite")   # a new context's buffers hold nothing yet
        kept = getattr(self, "_kept", None)
        if kept is not None and kept[0] == key and kept[1] == p and kept[3] is buf:
            self.info = kept[2]
            return
        self._kept = None
        self._update(ctx, sun, p)
        self._kept = (key, dict(p), self.info, buf)

    def _update(self, ctx, sun, p) -> None:
        color = np.asarray(sun.color(), np.float64)
        uv, facing = sun_screen(ctx.inputs.camera, sun.direction())
        fade = float(np.clip(facing / 0.3, 0.0, 1.0))
        aspect = ctx.width / ctx.height
        # how far the sun lies outside the screen, in screen heights: past 1 / attenuation the
        # attenuated shafts are 0 on every pixel, so there is nothing to composite
        out_u, out_v = max(0.0, -uv[0], uv[0] - 1.0) * aspect, max(0.0, -uv[1], uv[1] - 1.0)
        too_far = p["attenuation"] > 0 and float(np.hypot(out_u, out_v)) * p["attenuation"] >= 1.0
        skipped = facing <= 0.0 or color.max() < 1e-4 or too_far
        self.info = {"sun_uv": [round(float(x), 4) for x in uv], "facing": round(facing, 4),
                     "fade": round(fade, 4), "skipped": bool(skipped)}
        if skipped:
            return
        for k, step in enumerate(STEPS):
            ctx.write_buffer(self, f"radial_{k}", np.array(
                [uv[0], uv[1], step, p["attenuation"], aspect, 1.0 if k == 0 else 0.0, 0, 0], np.float32).tobytes())
        tint = color / color.max()
        self.info["tint"] = [round(float(x), 4) for x in tint]
        ctx.write_buffer(self, "composite", np.array(
            [p["rays"] * fade, p["amount"] * fade, 0, 0, *tint, 0], np.float32).tobytes())

    def active(self, ctx) -> bool:
        """Skipped (the sun behind, below the horizon or too far off screen): the resolve's image."""
        return not self.info["skipped"]

    def report(self, ctx) -> dict:
        """frame.json: where the sun was on screen and whether the shafts ran."""
        return dict(self.info)
