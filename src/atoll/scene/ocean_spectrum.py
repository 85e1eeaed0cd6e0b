"""Tessendorf ocean waves: a Phillips spectrum on a 64 x 64 grid, evolved in time and turned into
a tileable displacement field with numpy's inverse FFT (the report's CPU FFT, after Crytek's GDC 2008 talk: docs/water.md#ocean_waves).

    h(x, t) = sum_k h~(k, t) exp(i k.x),  h~(k, t) = h0(k) e^{i w t} + conj(h0(-k)) e^{-i w t}
    h0(k) = (xi_r + i xi_i) sqrt(P(k) / 2),  w = sqrt(g |k|)   (deep water)
    P(k) = A exp(-1 / (k L)^2) / k^4 |k^ . w^|^2 exp(-(k l)^2),  L = V^2 / g

Everything is a sum of whole periods over the tile, so the fields wrap exactly (no seams). The
same spectrum gives the choppy horizontal displacement (-i k^ h~), the slopes (i k h~) for
normals, and the second derivatives (-k k h~) that the caustics turn into focused light.
The expected height variance is sum_k (P(k) + P(-k)); `amplitude` scales A to a chosen RMS height.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

GRAVITY = 9.81
N = 64           # grid cells per side (the GDC 2008 talk: 64 x 64, uploaded as floating point)
TILE = 64.0      # metres per tile (CE5's uvFFT = P.xy * 0.0125 * 1.25 = P.xy / 64)


@dataclass
class OceanFields:
    displacement: np.ndarray  # (N, N, 3) dx, dy (choppy), dz (height), metres
    slope: np.ndarray         # (N, N, 2) dh/dx, dh/dy
    hessian: np.ndarray       # (N, N, 3) d2h/dx2, d2h/dy2, d2h/dxdy (1/m)

    def textures(self) -> tuple[np.ndarray, np.ndarray]:
        """Two (N, N, 4) float32 arrays: (dx, dy, dz, hxy) and (sx, sy, hxx, hyy)."""
        a = np.concatenate([self.displacement, self.hessian[..., 2:3]], axis=-1)
        b = np.concatenate([self.slope, self.hessian[..., 0:2]], axis=-1)
        return a.astype(np.float32), b.astype(np.float32)


class OceanSpectrum:
    """Fixed random amplitudes h0(k) for a seed; fields(t) evolves them to time t."""

    def __init__(self, seed: int = 1, wind_speed: float = 7.0, wind_dir=(1.0, 0.35),
                 rms_height: float = 0.25, n: int = N, tile: float = TILE, small: float = 0.05):
        self.n, self.tile = n, tile
        f = np.fft.fftfreq(n, d=tile / n) * 2.0 * np.pi        # wave numbers in FFT order
        self.kx, self.ky = np.meshgrid(f, f)                    # [row j = y, column i = x]
        self.k = np.hypot(self.kx, self.ky)
        self.omega = np.sqrt(GRAVITY * self.k)
        p = self.phillips(np.asarray(wind_dir, float), wind_speed, small)
        # Scale A so the expected RMS height is rms_height: var = sum (P(k) + P(-k)).
        var = float((p + p[self._neg()]).sum())
        self.power = p * (rms_height ** 2 / var if var > 0 else 0.0)
        rng = np.random.default_rng(seed)
        xi = rng.standard_normal((2, n, n))
        self.h0 = (xi[0] + 1j * xi[1]) * np.sqrt(self.power / 2.0)

    def _neg(self):
        """Index arrays that map k to -k on the FFT grid."""
        idx = (-np.arange(self.n)) % self.n
        return np.ix_(idx, idx)

    def phillips(self, wind_dir: np.ndarray, wind_speed: float, small: float) -> np.ndarray:
        w = wind_dir / np.linalg.norm(wind_dir)
        big = wind_speed ** 2 / GRAVITY
        k = np.where(self.k > 0, self.k, 1.0)
        cos = (self.kx * w[0] + self.ky * w[1]) / k
        p = np.exp(-1.0 / (k * big) ** 2) / k ** 4 * cos ** 2 * np.exp(-(k * small) ** 2)
        return np.where(self.k > 0, p, 0.0)

    def expected_variance(self) -> float:
        return float((self.power + self.power[self._neg()]).sum())

    def spectrum(self, t: float) -> np.ndarray:
        e = np.exp(1j * self.omega * t)
        return self.h0 * e + np.conj(self.h0[self._neg()]) / e

    def fields(self, t: float, chop: float = 1.0) -> OceanFields:
        h = self.spectrum(t)
        k = np.where(self.k > 0, self.k, 1.0)

        def synth(c):  # sum over k of c(k) exp(i k.x) at the grid points: ifft2 * N^2, real part
            return (np.fft.ifft2(c) * self.n ** 2).real

        kx, ky = self.kx, self.ky
        disp = np.stack([synth(-1j * kx / k * h) * chop, synth(-1j * ky / k * h) * chop, synth(h)], -1)
        slope = np.stack([synth(1j * kx * h), synth(1j * ky * h)], -1)
        # The curvature (caustics) low-passed to a few texels: k^2 weights the finest waves most,
        # and unfiltered they turn the caustic pattern into per-texel speckle.
        hs = h * np.exp(-(self.k / (0.18 * np.pi * self.n / self.tile)) ** 2)
        hess = np.stack([synth(-kx * kx * hs), synth(-ky * ky * hs), synth(-kx * ky * hs)], -1)
        return OceanFields(disp, slope, hess)
