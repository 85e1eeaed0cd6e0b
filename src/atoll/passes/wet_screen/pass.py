"""Wet screen after the camera leaves the water (crysis-techniques.md section 24, CE5's
waterDropletsPS form): two lookups of a droplet normal map (droplets.py, made at start-up), one
still at uv 0.5 and one sliding down, uv (1, 0.25) 0.5 - (0, t speed) with a sine wobble; their
normals bend the image, sampled at uv - n.xy refraction amount', and a highlight where a drop
faces the light from the top of the screen, 0.5 pow(saturate(n . l), 12) amount', brightens it.

amount' = amount (1 - smoothstep(0, duration, since)): `since` = seconds since the camera left
the water; the fade curve is unconfirmed in the sources: a smoothstep over `duration` (4 s),
so the drops thin out gently and are gone. Amount 0 (the default) leaves the image as it is
(nothing runs); `atoll render --wet-screen AMOUNT [--set wet_screen.since=SECONDS]`.

In a sequence (Settings.dt set) the pass also starts by itself: when the camera's eye comes up
through the water level between two frames, the drops appear at `auto` strength and fade from
that moment (Settings.seconds), whatever `amount` says.
"""

from __future__ import annotations

import numpy as np

from ...graph import Pass, Tex
from ...graph.compute import uniform_buffer
from ...graph.fullscreen import filter_in_place, fullscreen_pipeline
from ...graph.params import pack
from .droplets import droplet_normals


def faded(amount: float, since: float, duration: float) -> float:
    t = float(np.clip(since / duration, 0.0, 1.0)) if duration > 0 else 1.0
    return amount * (1.0 - t * t * (3.0 - 2.0 * t))


class WetScreenPass(Pass):
    name = "wet_screen"
    purpose = "droplets on the lens after leaving the water: refraction + highlights, fading out"
    modifies = ("hdr_color",)
    creates = (Tex("wet_source", "rgba16float", display="hdr", about="hdr_color before the wet screen"),)
    params = {"amount": 0.0, "since": 0.0, "duration": 4.0, "refraction": 0.015, "speed": 0.06, "auto": 1.0}

    def __init__(self):
        self._last_eye_z: float | None = None
        self._emerged_at: float | None = None   # Settings.seconds when the eye left the water

    def _track_emergence(self, ctx) -> float:
        """The automatic amount: drops after the eye rose out of the water in a sequence."""
        from ...scene.water import WATER_LEVEL

        s = ctx.settings
        eye_z = float(ctx.camera.eye[2]) if getattr(ctx, "camera", None) is not None else None
        if s is None or s.dt is None or eye_z is None:   # single renders: no history
            self._last_eye_z = eye_z
            return 0.0
        if self._last_eye_z is not None and self._last_eye_z < WATER_LEVEL <= eye_z:
            self._emerged_at = s.seconds
        self._last_eye_z = eye_z
        if self._emerged_at is None:
            return 0.0
        p = ctx.params[self.name]
        return faded(p["auto"], s.seconds - self._emerged_at, p["duration"])

    def setup(self, ctx) -> None:
        import wgpu

        module = ctx.shader(__file__, "wet_screen.wgsl")
        self.pipeline = fullscreen_pipeline(ctx, module, self.name)

        def upload():
            data = droplet_normals()
            tex = ctx.device.create_texture(label="droplet-normals", size=(data.shape[1], data.shape[0], 1),
                                            format="rgba8unorm",
                                            usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST)
            ctx.device.queue.write_texture({"texture": tex, "mip_level": 0, "origin": (0, 0, 0)}, data.tobytes(),
                                           {"offset": 0, "bytes_per_row": data.shape[1] * 4,
                                            "rows_per_image": data.shape[0]}, (data.shape[1], data.shape[0], 1))
            return tex

        drops = ctx.pipeline(("wet_screen", "droplets"), upload)
        repeat = ctx.pipeline(("sampler", "linear-repeat"), lambda: ctx.device.create_sampler(
            mag_filter="linear", min_filter="linear", address_mode_u="repeat", address_mode_v="repeat"))
        clamp = ctx.pipeline(("sampler", "linear-clamp"), lambda: ctx.device.create_sampler(
            mag_filter="linear", min_filter="linear", address_mode_u="clamp-to-edge", address_mode_v="clamp-to-edge"))
        self.bind = ctx.device.create_bind_group(layout=self.pipeline.get_bind_group_layout(0), entries=[
            {"binding": 0, "resource": {"buffer": ctx.frame_buffer}},
            {"binding": 1, "resource": {"buffer": self._uniform(ctx)}},
            {"binding": 2, "resource": ctx.view("wet_source")},
            {"binding": 3, "resource": drops.create_view()},
            {"binding": 4, "resource": repeat},
            {"binding": 5, "resource": clamp}])

    def _uniform(self, ctx):
        """The parameters in declared order, then the faded amount the shader uses."""
        p = ctx.params[self.name]
        self.effective = max(faded(p["amount"], p["since"], p["duration"]), getattr(self, "auto_amount", 0.0))
        shader = {k: v for k, v in p.items() if k != "auto"}   # `auto` stays on the CPU side
        return uniform_buffer(ctx, "wet-screen", pack({**shader, "effective": self.effective}))

    def encode(self, ctx, encoder) -> None:
        self.auto_amount = self._track_emergence(ctx)
        self._uniform(ctx)
        if self.effective <= 0.0:
            return
        filter_in_place(ctx, encoder, "hdr_color", "wet_source", self.pipeline, self.bind)
