"""Average luminance and eye adaptation (crysis-techniques.md section 20).

The scene's log-luminance is reduced to a 1x1 texture, `avg_luminance` = exp(mean ln(Y + 1e-6)),
the geometric mean, in two dispatches: a 64x64 grid of block sums over every HDR pixel (exact,
unlike a chain of 4-tap downsamples that skips pixels when the size is not a power of 4), then one
256-thread workgroup that sums the grid. NaN/Inf pixels are left out; a frame with none valid
gives 1.

Eye adaptation keeps the adapted luminance in a small GPU buffer owned by this pass, so it
persists from frame to frame while the Renderer keeps its frame graph (same passes enabled):
    L_a <- L_a + (L - L_a) (1 - exp(-speed dt))
with dt = Settings.dt, the seconds since the previous frame of a sequence. A single render
(Settings.dt None), the first frame after the graph is built, or a non-finite previous value
starts converged (L_a = L). `adapted_luminance` (1x1 rgba32float) holds
(L_a, exposure, scene key, L): exposure = clamp(k / L_a, min_exposure, max_exposure) with the
CryEngine scene key k = 1.03 - 2 / (2 + log2(L_a + 1)) (shaders/exposure.wgsl); bloom and the
resolve multiply it by the manual --exposure. Disabled, the pass leaves (0, 1, 0, 0): exposure
1, i.e. the manual exposure alone.

Choices where the sources are silent: speed 1.0 per second (CE5's r_HDREyeAdaptationSpeed
default), exposure clamped to [0.05, 8].
"""

from __future__ import annotations

import numpy as np
import wgpu

from ...graph import Pass, Tex
from ...graph.compute import Dispatch, uniform_buffer

GRID = 64


class LuminancePass(Pass):
    name = "luminance"
    purpose = "geometric-mean scene luminance into 1x1, eye adaptation over time, exposure"
    reads = ("hdr_color",)
    creates = (
        Tex("lum_sums", "rg32float", fixed=(GRID, GRID), storage=True,
            about="per-block sum of ln(luminance) and pixel count (64x64)"),
        Tex("avg_luminance", "r32float", fixed=(1, 1), storage=True,
            about="this frame's geometric-mean luminance (1x1)"),
        Tex("adapted_luminance", "rgba32float", fixed=(1, 1), neutral=(0.0, 1.0, 0.0, 0.0), storage=True,
            about="eye adaptation (1x1): adapted luminance, exposure, scene key, frame average"),
    )
    params = {"speed": 1.0, "min_exposure": 0.05, "max_exposure": 8.0}

    def setup(self, ctx) -> None:
        if getattr(self, "state", None) is None:   # survives re-allocation (a new size): L is size-free
            self.state = ctx.device.create_buffer(label="adapted-luminance-state", size=16,
                                                  usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_DST)
        self.step = uniform_buffer(ctx, "luminance-step", np.zeros(4, np.float32).tobytes())
        self.reduce = Dispatch(ctx, __file__, "lum_reduce.wgsl", ["hdr_color", "lum_sums"], (GRID, GRID))
        self.adapt = Dispatch(ctx, __file__, "lum_adapt.wgsl",
                              [ctx.params_buffer(), self.step, "lum_sums", self.state, "avg_luminance",
                               "adapted_luminance"], (1, 1), groups=(1, 1, 1))

    def encode(self, ctx, encoder) -> None:
        ctx.params_buffer()
        dt = getattr(ctx.inputs.settings, "dt", None)
        ctx.device.queue.write_buffer(self.step, 0, np.array([-1.0 if dt is None else dt, 0, 0, 0], np.float32))
        cp = ctx.compute_pass(encoder)
        self.reduce.run(cp)
        self.adapt.run(cp)
        cp.end()

    def report(self, ctx) -> dict:
        """frame.json: this frame's average, the adapted luminance and the exposure it gave."""
        from ...gpu.textures import read_texture

        adapted, exposure, key, avg = (float(v) for v in read_texture(ctx.device, ctx.textures["adapted_luminance"])[0, 0])
        return {"average": round(avg, 6), "adapted": round(adapted, 6), "scene_key": round(key, 4),
                "auto_exposure": round(exposure, 4), "dt": getattr(ctx.inputs.settings, "dt", None)}
