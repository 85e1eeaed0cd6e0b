"""SSAO as Crysis does it (crysis-techniques.md section 2): depth only, no normals, into R.

Two dispatches in one compute pass: the 2x2-mean downscale of linear depth that the taps read
(`ao_depth`, half size), then per full-size pixel the 8 cube-corner rays mirrored about the 4x4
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
import wgpu

from ...errors import UsageError
from ...graph import Pass, Tex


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


_TAP_FILTERED = "return textureSampleLevel(ao_depth, depth_sampler, uv, 0.0).r;"
_TAP_NEAREST = "return tap_depth_nearest(uv);"


def _kernel_bytes() -> bytes:
    data = np.zeros((24, 4), np.float32)
    data[:16, :3] = ROTATIONS
    data[16:, :3] = KERNEL
    return data.tobytes()


class SsaoPass(Pass):
    name = "ssao"
    purpose = "screen-space AO from depth alone (8/16 mirrored cube-corner taps on half-size depth)"
    reads = ("linear_depth",)
    creates = (
        Tex("ao_depth", "r32float", scale=0.5, neutral=(1.0, 0, 0, 0), storage=True, display="depth",
            about="SSAO's downscaled linear depth (2x2 mean) the taps read"),
        Tex("ssao_raw", "rgba8unorm", neutral=(1.0, 1.0, 1.0, 1.0), storage=True, display="unit",
            about="raw SSAO before the blur (R); G B A: linear depth, 24-bit fixed point, high byte first"),
    )
    params = {"amount": 1.0, "bias": 0.075, "radius": 1.0, "radius_z": 1.0, "taps": 16, "filtered": 1}
    limits = {"taps": (8, 16)}

    def setup(self, ctx) -> None:
        dev = ctx.device

        def pipe(wgsl, defines=None):
            key = (self.name, wgsl, tuple(sorted((defines or {}).items())))
            return ctx.pipeline(key, lambda: dev.create_compute_pipeline(
                label=f"{self.name}:{wgsl}", layout="auto",
                compute={"module": ctx.shader(__file__, wgsl, defines), "entry_point": "main"}))

        self.down = pipe("ssao_depth.wgsl")
        # r32float filters only with float32-filterable: without it (or filtered=0), nearest texels.
        self.filtered = bool(ctx.param("filtered")) and ctx.gpu.has("float32-filterable")
        self.ssao = pipe("ssao.wgsl", {"TAP_DEPTH": _TAP_FILTERED if self.filtered else _TAP_NEAREST})
        self.down_bind = dev.create_bind_group(layout=self.down.get_bind_group_layout(0), entries=[
            {"binding": 1, "resource": ctx.view("linear_depth")},
            {"binding": 2, "resource": ctx.view("ao_depth")}])
        self.params_buf = ctx.params_buffer(self.name)
        self.kernel = ctx.pipeline(("ssao-kernel", id(dev)), lambda: dev.create_buffer_with_data(
            label="ssao-kernel", data=_kernel_bytes(), usage=wgpu.BufferUsage.UNIFORM))
        self.ssao_bind = dev.create_bind_group(layout=self.ssao.get_bind_group_layout(0), entries=[
            {"binding": 0, "resource": {"buffer": ctx.frame_buffer}},
            {"binding": 1, "resource": {"buffer": self.params_buf}},
            {"binding": 2, "resource": ctx.view("linear_depth")},
            {"binding": 3, "resource": ctx.view("ao_depth")},
            {"binding": 4, "resource": ctx.view("ssao_raw")},
            {"binding": 5, "resource": {"buffer": self.kernel}}]
            + ([{"binding": 6, "resource": ctx.pipeline(("ssao-sampler", id(dev)), lambda: dev.create_sampler(
                mag_filter="linear", min_filter="linear", address_mode_u="clamp-to-edge",
                address_mode_v="clamp-to-edge"))}] if self.filtered else []))
        self.grid_down = ctx.groups(*ctx.size_of("ao_depth"))
        self.grid = ctx.groups(*ctx.size_of("ssao_raw"))

    def encode(self, ctx, encoder) -> None:
        if ctx.param("taps") not in (8, 16):
            raise UsageError(f"--set ssao.taps={ctx.param('taps')}: must be 8 or 16")
        if (bool(ctx.param("filtered")) and ctx.gpu.has("float32-filterable")) != self.filtered:
            self.setup(ctx)            # --set ssao.filtered changed since the allocation
        ctx.params_buffer(self.name)   # rewritten every frame: the same buffer, this frame's values
        cp = ctx.compute_pass(encoder)
        cp.set_pipeline(self.down)
        cp.set_bind_group(0, self.down_bind)
        cp.dispatch_workgroups(*self.grid_down)
        # Same compute pass: WebGPU orders dispatches and makes the storage writes visible.
        cp.set_pipeline(self.ssao)
        cp.set_bind_group(0, self.ssao_bind)
        cp.dispatch_workgroups(*self.grid)
        cp.end()
