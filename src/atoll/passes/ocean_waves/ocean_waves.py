"""Ocean waves (docs/water.md#ocean_waves): the Tessendorf spectrum of scene/ocean_spectrum.py
evolved to the frame's time and synthesised on the GPU into two 64 x 64 rgba16float textures that
wrap: `wave_displacement` (dx, dy, dz, hxy) and `wave_slope` (dh/dx, dh/dy, hxx, hyy).

The report (after Crytek's GDC 2008 talk) runs the FFT on the CPU; here two compute programs do it
(ocean_waves.wgsl): the spectrum's 8 fields' coefficients per wave vector and their inverse FFTs
along the rows, then the inverse FFTs down the columns. Only the random amplitudes h0(k) are uploaded, once per seed and wind
speed; per frame nothing is (the time comes from the Frame uniforms). The numpy synthesis
(OceanSpectrum.fields) stays as the reference the tests compare with. rgba16float rather than the
report's FP32: it filters in core WebGPU (also in the vertex stage), and the metre-sized values
keep 3 decimals. Disabled: both zero, i.e. flat water. The ocean pass (passes/ocean) draws the
surface from them.
"""

from __future__ import annotations

import numpy as np

from ...graph import Buffer, Compute, Pass, Setting, Tex, write
from ...scene.ocean_spectrum import N, OceanSpectrum

_SPECTRA: dict = {}
_FIELDS = 8            # dx, dy, dz, sx, sy, hxx, hyy, hxy: one complex coefficient each per texel
# One shader, two entry points in order (rows, then columns), one binding list they share; one
# workgroup of 64 per row / column.
_USES = ("frame", "settings", "spectrum", "rows", write("wave_displacement", "displacement_out"),
         write("wave_slope", "slope_out"))


def _spectrum(seed: int, wind_speed: float) -> OceanSpectrum:
    key = (seed, round(wind_speed, 4))
    if key not in _SPECTRA:
        _SPECTRA[key] = OceanSpectrum(seed, wind_speed=wind_speed, rms_height=1.0)
    return _SPECTRA[key]


def spectrum_table(spec: OceanSpectrum) -> np.ndarray:
    """Per wave vector two vec4f: h0 (re, im), conj(h0(-k)) (re, im); kx, ky, omega and the
    curvature's low-pass weight (the same as OceanSpectrum.fields)."""
    n = spec.n
    h0n = np.conj(spec.h0[spec._neg()])
    low = np.exp(-(spec.k / (0.18 * np.pi * n / spec.tile)) ** 2)
    t = np.stack([spec.h0.real, spec.h0.imag, h0n.real, h0n.imag, spec.kx, spec.ky, spec.omega, low], -1)
    return t.reshape(n * n * 2, 4).astype(np.float32)


class OceanWavesPass(Pass):
    name = "ocean_waves"
    purpose = "Tessendorf waves at this frame's time, synthesised in compute -> displacement and slope textures"
    outputs = (
        Tex("wave_displacement", "rgba16float", fixed=(N, N), display="unit", storage=True,
            about="FFT ocean: dx, dy, dz (m), d2h/dxdy; tiles every 64 m"),
        Tex("wave_slope", "rgba16float", fixed=(N, N), display="unit", storage=True,
            about="FFT ocean: dh/dx, dh/dy, d2h/dx2, d2h/dy2"),
    )
    settings = {
        "height": Setting(0.2, "RMS wave height in metres (0: flat water)", range=(0, 10)),
        "chop": Setting(1.0, "choppiness: horizontal displacement, x the spectrum's", range=(0, 10)),
        "wind_speed": Setting(7.0, "wind speed of the spectrum (m/s)", range=(1, 50)),
    }
    buffers = (
        Buffer("spectrum", "array<vec4f>", kind="storage", size=N * N * 2 * 16),
        Buffer("rows", "array<vec4f>", kind="storage_rw", size=N * N * _FIELDS * 8),
    )
    programs = {entry: Compute("ocean_waves.wgsl", _USES, grid=lambda p, ctx: (N, 1, 1), entry=f"{entry}_main")
                for entry in ("rows", "columns")}

    def setup(self, ctx) -> None:
        self._uploaded = (None, None)   # (spectrum key, the buffer it went into)

    def update(self, ctx) -> None:
        """The random amplitudes, uploaded when the seed or the wind speed changes."""
        p = self.values(ctx)
        key = (ctx.inputs.settings.seed, round(p["wind_speed"], 4))
        buf = ctx.pass_buffer(self, "spectrum")
        if self._uploaded[0] != key or self._uploaded[1] is not buf:
            ctx.write_buffer(self, "spectrum", spectrum_table(_spectrum(*key)).tobytes())
            self._uploaded = (key, buf)
