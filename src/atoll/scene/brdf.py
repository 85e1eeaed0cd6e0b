"""Cook-Torrance for metals (Beckmann D, Cook-Torrance G, Schlick F) in numpy, and its lookup
textures. shaders/brdf.wgsl evaluates the same formulas, analytically and through these LUTs.

LUT layout (the report's is unconfirmed; ours, after Dempski & Viale's D-by-(N.H, m) idea):
- D: 256 x 64 r16float holding E = exp(-tan^2(theta_h) / m^2) (0..1; D = E / (pi m^2 cos^4)),
  indexed by u = sqrt(1 - N.H) (texels crowd toward N.H = 1, where the lobe lives) and
  v = sqrt((m - M_MIN) / (1 - M_MIN)) (more rows at small m, where E changes fastest).
  Bilinear max error on E: 7.6e-4 (< 1/255), see tests/test_materials.py.
- F: 256 x 1 r16float (2D: WGSL cannot sample 1D textures at a level) of (1 - V.H)^5 indexed by V.H; F = F0 + (1 - F0) * lut.
G is three products and a min: cheaper than a texture read, so it stays analytic.
"""

from __future__ import annotations

import numpy as np

M_MIN = 0.1           # roughest-gloss material m is 0.7, the smoothest 0.12
D_LUT_SIZE = (256, 64)  # (N.H axis, m axis)
F_LUT_SIZE = 256


def beckmann_e(nh, m):
    nh2 = np.maximum(np.asarray(nh, np.float64) ** 2, 1e-12)
    return np.exp(-(1.0 - nh2) / (nh2 * np.asarray(m, np.float64) ** 2))


def beckmann_d(nh, m):
    nh = np.asarray(nh, np.float64)
    return beckmann_e(nh, m) / (np.pi * np.asarray(m, np.float64) ** 2 * np.maximum(nh ** 4, 1e-12))


def ct_geometry(nh, nv, nl, vh):
    vh = np.maximum(vh, 1e-6)
    return np.minimum(1.0, np.minimum(2 * nh * nv / vh, 2 * nh * nl / vh))


def schlick(f0, vh):
    return f0 + (1.0 - f0) * (1.0 - np.asarray(vh, np.float64)) ** 5


def cook_torrance(nl, nv, nh, vh, m, f0):
    """Specular BRDF value f (multiply by N.L and the light for radiance)."""
    nl, nv = np.maximum(nl, 1e-4), np.maximum(nv, 1e-4)
    return beckmann_d(nh, m) * ct_geometry(nh, nv, nl, vh) * schlick(f0, vh) / (4 * nl * nv)


def d_lut() -> np.ndarray:
    """(64, 256) float32 rows by m, columns by N.H (see module docstring)."""
    nu, nm = D_LUT_SIZE
    u = np.arange(nu) / (nu - 1)
    v = np.arange(nm) / (nm - 1)
    m = M_MIN + (1.0 - M_MIN) * v * v
    return beckmann_e((1.0 - u * u)[None, :], m[:, None]).astype(np.float32)


def f_lut() -> np.ndarray:
    vh = np.arange(F_LUT_SIZE) / (F_LUT_SIZE - 1)
    return ((1.0 - vh) ** 5).astype(np.float32)


def lut_coords(nh, m):
    """Texel-centre texture coordinates of (N.H, m) in the D LUT (as brdf.wgsl computes them)."""
    nu, nm = D_LUT_SIZE
    u = np.sqrt(np.clip(1.0 - np.asarray(nh), 0.0, 1.0))
    v = np.sqrt(np.clip((np.asarray(m) - M_MIN) / (1.0 - M_MIN), 0.0, 1.0))
    return (u * (nu - 1) + 0.5) / nu, (v * (nm - 1) + 0.5) / nm


def upload_luts(device):
    """(D LUT 2D, F LUT 1D) r16float textures."""
    import wgpu

    d = d_lut().astype(np.float16)
    f = f_lut().astype(np.float16)
    usage = wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST
    td = device.create_texture(label="brdf-d-lut", size=(d.shape[1], d.shape[0], 1), format="r16float", usage=usage)
    device.queue.write_texture({"texture": td, "mip_level": 0, "origin": (0, 0, 0)}, d.tobytes(),
                               {"offset": 0, "bytes_per_row": d.shape[1] * 2, "rows_per_image": d.shape[0]},
                               (d.shape[1], d.shape[0], 1))
    tf = device.create_texture(label="brdf-f-lut", size=(len(f), 1, 1), format="r16float", usage=usage)
    device.queue.write_texture({"texture": tf, "mip_level": 0, "origin": (0, 0, 0)}, f.tobytes(),
                               {"offset": 0, "bytes_per_row": len(f) * 2, "rows_per_image": 1}, (len(f), 1, 1))
    return td, tf
