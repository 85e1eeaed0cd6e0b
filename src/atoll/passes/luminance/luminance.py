"""Average luminance and eye adaptation (docs/post.md#luminance).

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
default), exposure clamped to [0.05, 64] (the top only in a moonless night: a moonlit
scene gets 16-53 from the key; 8 showed it nearly black, docs/post.md#luminance).
"""

from __future__ import annotations

import numpy as np

from ...graph import Buffer, Compute, Pass, Setting, Tex, Use, write

GRID = 64


class LuminancePass(Pass):
    name = "luminance"
    purpose = "geometric-mean scene luminance into 1x1, eye adaptation over time, exposure"
    inputs = ("hdr_color",)
    outputs = (
        Tex("adapted_luminance", "rgba32float", fixed=(1, 1), neutral=(0.0, 1.0, 0.0, 0.0), storage=True,
            about="eye adaptation (1x1): adapted luminance, exposure, scene key, frame average"),
    )
    transients = (
        Tex("lum_sums", "rg32float", fixed=(GRID, GRID), storage=True,
            about="per-block sum of ln(luminance) and pixel count (64x64)"),
        Tex("avg_luminance", "r32float", fixed=(1, 1), storage=True,
            about="this frame's geometric-mean luminance (1x1)"),
    )
    settings = {
        "speed": Setting(1.0, "eye adaptation rate, per second (1 - exp(-speed dt) of the way each frame)",
                         range=(0, 1000)),
        "min_exposure": Setting(0.05, "lowest automatic exposure", range=(0, 1e4)),
        "max_exposure": Setting(64.0, "highest automatic exposure", range=(0, 1e4)),
    }
    buffers = (
        Buffer("step", "Step", size=16),                          # x: dt of this frame, < 0: converge at once
        # the adapted luminance carried from frame to frame: the pass's own buffer (never pooled)
        Buffer("state", "State", kind="storage_rw", size=16),
    )
    programs = {
        "reduce": Compute("lum_reduce.wgsl", (Use("hdr_color", "hdr"), write("lum_sums", "dst")), grid="lum_sums"),
        "adapt": Compute("lum_adapt.wgsl", ("settings", "step", Use("lum_sums", "sums"), "state",
                                            write("avg_luminance", "avg_out"),
                                            write("adapted_luminance", "adapted_out")),
                         grid=lambda p, ctx: (1, 1, 1)),
    }

    def setup(self, ctx) -> None:
        # A new pass (a new graph) starts converged: the state it finds on the context is cleared
        # once; re-allocation (a new size) keeps it, as L is size-free.
        if not getattr(self, "_state_cleared", False):
            ctx.write_buffer(self, "state", np.zeros(4, np.float32).tobytes())
            self._state_cleared = True

    def update(self, ctx) -> None:
        dt = getattr(ctx.inputs.settings, "dt", None)
        ctx.write_buffer(self, "step", np.array([-1.0 if dt is None else dt, 0, 0, 0], np.float32).tobytes())

    def report(self, ctx) -> dict:
        """frame.json: this frame's average, the adapted luminance and the exposure it gave."""
        from ...gpu.textures import read_texture

        adapted, exposure, key, avg = (float(v) for v in read_texture(ctx.device, ctx.textures["adapted_luminance"])[0, 0])
        return {"average": round(avg, 6), "adapted": round(adapted, 6), "scene_key": round(key, 4),
                "auto_exposure": round(exposure, 4), "dt": getattr(ctx.inputs.settings, "dt", None)}
