"""Ocean waves (docs/water.md#ocean_waves): the Tessendorf spectrum (scene/ocean_spectrum.py, numpy
FFT on the CPU as in Crytek's GDC 2008 talk) evolved to Settings.seconds and uploaded as two
64 x 64 rgba16float textures that wrap: `wave_displacement` (dx, dy, dz, hxy) and `wave_slope`
(dh/dx, dh/dy, hxx, hyy). rgba16float rather than the report's FP32: it filters in core WebGPU
(also in the vertex stage), and the metre-sized values keep 3 decimals. Disabled: both zero, i.e.
flat water. The ocean pass (passes/ocean) draws the surface from them.
"""

from __future__ import annotations

import numpy as np

from ...graph import Pass, Setting, Tex
from ...scene.ocean_spectrum import N, OceanSpectrum

_SPECTRA: dict = {}


def _spectrum(seed: int, wind_speed: float) -> OceanSpectrum:
    key = (seed, round(wind_speed, 4))
    if key not in _SPECTRA:
        _SPECTRA[key] = OceanSpectrum(seed, wind_speed=wind_speed, rms_height=1.0)
    return _SPECTRA[key]


class OceanWavesPass(Pass):
    name = "ocean_waves"
    purpose = "Tessendorf FFT waves (numpy) at this frame's time -> displacement and slope textures"
    outputs = (
        Tex("wave_displacement", "rgba16float", fixed=(N, N), display="unit",
            about="FFT ocean: dx, dy, dz (m), d2h/dxdy; tiles every 64 m"),
        Tex("wave_slope", "rgba16float", fixed=(N, N), display="unit",
            about="FFT ocean: dh/dx, dh/dy, d2h/dx2, d2h/dy2"),
    )
    settings = {
        "height": Setting(0.2, "RMS wave height in metres (0: flat water)", range=(0, 10)),
        "chop": Setting(1.0, "choppiness: horizontal displacement, x the spectrum's", range=(0, 10)),
        "wind_speed": Setting(7.0, "wind speed of the spectrum (m/s)", range=(1, 50)),
    }

    def update(self, ctx) -> None:
        """The spectrum at this frame's time, uploaded (the pass has no GPU program)."""
        p = self.values(ctx)
        spec = _spectrum(ctx.inputs.settings.seed, p["wind_speed"])
        a, b = spec.fields(ctx.inputs.settings.seconds, p["chop"]).textures()
        scale = p["height"]  # the spectrum is normalised to 1 m RMS: fields scale linearly
        for name, data in (("wave_displacement", a), ("wave_slope", b)):
            ctx.device.queue.write_texture(
                {"texture": ctx.textures[name]}, (data * scale).astype(np.float16).tobytes(),
                {"bytes_per_row": N * 8, "rows_per_image": N}, (N, N, 1))
