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

from ...graph import Buffer, Image, Sampler, Setting
from ...graph.fullscreen import HdrFilterPass, hdr_filter
from .droplets import droplet_normals


def faded(amount: float, since: float, duration: float) -> float:
    t = float(np.clip(since / duration, 0.0, 1.0)) if duration > 0 else 1.0
    return amount * (1.0 - t * t * (3.0 - 2.0 * t))


class WetScreenPass(HdrFilterPass):
    name = "wet_screen"
    purpose = "droplets on the lens after leaving the water: refraction + highlights, fading out"
    settings = {
        "amount": Setting(0.0, "droplets on the lens, fading over wet_screen.since (0: off unless a sequence "
                          "leaves the water)", range=(0, 4), flag="wet-screen"),
        "since": Setting(0.0, "seconds since the camera left the water", range=(0, 1e6)),
        "duration": Setting(4.0, "seconds until the drops are gone", range=(0, 1e6)),
        "refraction": Setting(0.015, "how far a drop bends the image (uv)", range=(-1, 1)),
        "speed": Setting(0.06, "how fast the sliding drops run down (uv per second)", range=(-100, 100)),
        "auto": Setting(1.0, "strength of the drops a sequence starts by itself on leaving the water", range=(0, 4)),
    }
    images = (Image("drops", "rgba8unorm", lambda p: droplet_normals()),)
    samplers = HdrFilterPass.samplers + (Sampler("repeat", address=("repeat", "repeat")),)
    buffers = (Buffer("fade", "vec4f", size=16),)   # x: the faded amount this frame
    programs = hdr_filter("wet_screen.wgsl", "lin", "frame", "drops", "repeat", "fade")

    def __init__(self):
        self._last_eye_z: float | None = None
        self._emerged_at: float | None = None   # Settings.seconds when the eye left the water

    def _track_emergence(self, ctx) -> float:
        """The automatic amount: drops after the eye rose out of the water in a sequence."""
        from ...scene.water import WATER_LEVEL

        s = ctx.inputs.settings
        eye_z = float(ctx.inputs.camera.eye[2]) if ctx.inputs.camera is not None else None
        if s is None or s.dt is None or eye_z is None:   # single renders: no history
            self._last_eye_z = eye_z
            return 0.0
        if self._last_eye_z is not None and self._last_eye_z < WATER_LEVEL <= eye_z:
            self._emerged_at = s.seconds
        self._last_eye_z = eye_z
        if self._emerged_at is None:
            return 0.0
        p = ctx.inputs.params[self.name]
        return faded(p["auto"], s.seconds - self._emerged_at, p["duration"])

    def update(self, ctx) -> None:
        p = self.values(ctx)
        auto = self._track_emergence(ctx)
        self.effective = max(faded(p["amount"], p["since"], p["duration"]), auto)
        ctx.write_buffer(self, "fade", np.array([self.effective, 0, 0, 0], np.float32).tobytes())

    def active(self, ctx) -> bool:
        return self.effective > 0.0
