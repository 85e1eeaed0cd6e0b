"""SSAO as Crysis does it (crysis-techniques.md section 2): depth only, no normals, into R.

Two dispatches in one compute pass: the 2x2-mean downscale of linear depth that the taps read
(`ao_depth`, half size), then per raw texel (`scale`: every pixel, or at half size one pixel of
each 2x2 block, the lower right, which the blur brings back to full size) the 8 cube-corner rays mirrored about the 4x4
rotation vector of that pixel, scaled with distance, compared against the depth at their ends
over the full sphere, out-of-range taps pulled to 0.55, and `saturate(lerp(0.9, 2 mean - bias,
amount))`. `taps` = 16 adds the high-quality second tap per direction at half the offset.

Choices where the reference says "unconfirmed": half-size downscale, by the 2x2 mean (a plane's
depth at the block centre; a silhouette's mixed depth is out of range either way); taps read it
bilinearly (`filtered` = 1, where the adapter filters r32float; clamp to edge, so never outside
the screen): with nearest texels a plane seen at a grazing angle (the sea, hillsides from the
beach) shows broad horizontal bands, because each ray end reads the depth of a point up to a
texel away. On lavapipe it costs about a fifth more (64 vs 55 cpu-ms at 1280x720, beach);
`filtered` = 0 takes the nearest texel with textureLoad. 8 or 16 taps cost the same there (the
far taps' memory traffic dominates; the half-offset ones hit the same cache lines).
ssao_raw is rgba8unorm: R = AO, G B A = the centre's linear depth in 24-bit fixed point, so the
blur reads one 4-byte texel per tap (rg32float measured 2.5x slower per load). The rotation vectors are CE5's
PointsOnSphere4x4 set, in a small uniform buffer with the kernel (the same data as a
point-sampled, wrapped 4x4 texture with one texel per pixel; indexing a WGSL constant array per
pixel measured 3.5x slower on lavapipe); defaults radius = radius_z = 1 m, bias 0.075 (the
shader comment's value), amount 1, 16 taps (the report's Ultra High). As in the shader, the
screen offset is metres / depth in UV units (no field-of-view or aspect factor).
Sky pixels (d = 1) read 1.
"""

from __future__ import annotations

import numpy as np

from ...graph import Buffer, Fullscreen, Pass, Sampler, Setting, Tex


# The 8 cube corners in the shader's order, normalised, the k-th (1..8) scaled by 0.025 * 0.875 * k.
_CORNERS = np.array([(1, 1, 1), (-1, -1, -1), (-1, -1, 1), (-1, 1, -1),
                     (-1, 1, 1), (1, -1, -1), (1, -1, 1), (1, 1, -1)], np.float64)
KERNEL = _CORNERS / np.sqrt(3.0) * (0.025 * 0.875 * np.arange(1, 9))[:, None]

# The 4x4 rotation texture (CE5 PointsOnSphere4x4, decoded 2 * rgb - 1), row-major from the top row.
ROTATIONS = np.array([
    (0.169, -0.035, 0.984), (-0.012, -0.976, -0.247), (0.286, 0.929, -0.231), (0.208, 0.388, -0.898),
    (-0.592, -0.349, 0.725), (-0.992, 0.114, 0.114), (-0.749, -0.553, -0.380), (-0.624, 0.247, -0.749),
    (-0.561, 0.820, -0.106), (0.388, 0.694, 0.592), (-0.459, 0.537, 0.702), (0.882, 0.294, -0.365),
    (0.757, -0.561, -0.333), (0.820, -0.302, 0.482), (0.122, -0.804, 0.584), (-0.082, -0.427, -0.906),
], np.float64)


def _kernel_bytes() -> bytes:
    data = np.zeros((24, 4), np.float32)
    data[:16, :3] = ROTATIONS
    data[16:, :3] = KERNEL
    return data.tobytes()


def _tap(p, ctx) -> dict:
    """r32float filters only with float32-filterable: without it (or filtered=0), nearest texels."""
    filtered = bool(p.value(ctx, "filtered")) and ctx.gpu.has("float32-filterable")
    return {"TAP": "tap_depth_filtered" if filtered else "tap_depth_nearest"}


class SsaoPass(Pass):
    name = "ssao"
    purpose = "screen-space AO from depth alone (8/16 mirrored cube-corner taps on half-size depth)"
    inputs = ("linear_depth",)
    outputs = (
        Tex("ssao_raw", "rgba8unorm", scale="scale", neutral=(1.0, 1.0, 1.0, 1.0), display="unit",
            about="raw SSAO before the blur (R); G B A: linear depth, 24-bit fixed point, high byte first"),
    )
    transients = (
        Tex("ao_depth", "r32float", scale="depth_scale", neutral=(1.0, 0, 0, 0), display="depth",
            about="SSAO's downscaled linear depth (2x2 mean) the taps read"),
    )
    settings = {
        "amount": Setting(1.0, "0: flat 0.9, 1: full AO", range=(0, 4)),
        "bias": Setting(0.075, "subtracted from 2 x the mean tap", range=(-1, 1)),
        "radius": Setting(1.0, "sample area in metres, screen xy", range=(0, 100)),
        "radius_z": Setting(1.0, "sample area in metres, depth", range=(0, 100)),
        "taps": Setting(16, "8, or 16 with a second tap per direction at half the offset", choices=(8, 16),
                        presets={"low": 8}),
        "filtered": Setting(1, "1: bilinear depth taps where r32float filters, 0: nearest", choices=(0, 1)),
        "scale": Setting(0.5, "size of the raw AO relative to the screen (0.5: one pixel of each 2x2 block, a "
                         "quarter of the work; the blur fills in the rest by depth)", range=(0.25, 1),
                         presets={"very_high": 1.0}),
        "depth_scale": Setting(0.5, "size of the depth the taps read, relative to the screen", range=(0.125, 1),
                               presets={"low": 0.25, "very_high": 1.0}),
    }
    buffers = (Buffer("kernel", "Kernel", data=lambda p, ctx: _kernel_bytes()),)
    samplers = (Sampler("depth_sampler"),)   # bilinear, clamp to edge: never outside the screen
    # fragment passes: on lavapipe cheaper than compute with a storage write (docs/ambient-occlusion.md)
    programs = {
        "down": Fullscreen("ssao_depth.wgsl", ("frame", "linear_depth"), targets=("ao_depth",)),
        "ssao": Fullscreen("ssao.wgsl", ("frame", "settings", "linear_depth", "ao_depth", "kernel", "depth_sampler"),
                           targets=("ssao_raw",), defines=_tap),
    }
