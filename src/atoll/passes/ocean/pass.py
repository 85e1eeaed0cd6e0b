"""The ocean (crysis-techniques.md section 7): FFT waves and the water surface.

ocean_waves: the Tessendorf spectrum (scene/ocean_spectrum.py, numpy FFT on the CPU as in
[GDC08]) evolved to Settings.seconds and uploaded as two 64 x 64 rgba16float textures that wrap:
`wave_displacement` (dx, dy, dz, hxy) and `wave_slope` (dh/dx, dh/dy, hxx, hyy). rgba16float
rather than the report's FP32: it filters in core WebGPU (also in the vertex stage), and the
metre-sized values keep 3 decimals. Disabled: both zero, i.e. flat water.

ocean: drawn after the opaque main pass (and the caustics), like the report's transparent pass.
First it copies the scene behind the water (`refraction`, and its linear depth `scene_depth`),
then draws a projected grid (CE5's low-spec GetGridVertexPos: every vertex is a screen-grid ray
intersected with the plane, so undisplaced the rasterised depth *is* the plane's depth; the
report's "box to eye level" is one reading of this, unconfirmed) displaced by vertex texture
fetch of the waves. The water writes `hdr_color`, hardware `depth` and `linear_depth`, so later
passes (fog, low clouds, sun shafts) see the water surface; passes before it (SSAO, shadow mask)
saw the sea floor. `scene_depth` keeps the depth without the water.

Shading: reflection from the `reflection` texture at the pixel's own UV plus N.xy x bump (flat
water reflects exactly there: reflection_view_proj), masked chromatic refraction (R x1.025,
G x1, B x0.985 of the offset; a tap landing on something nearer than the water falls back to
the undisplaced UV), absorption per channel by the water's thickness along the view ray with
the deep-water colour scattered in, CE5's Fresnel with gloss 0.9, two normalised Phong sun
lobes, soft shores by thickness, and the camera under water (Snell's window with total internal
reflection on the surface, distance fog on everything behind). Choices where the reference is
silent: extinction (0.45, 0.075, 0.045)/m x density, a finer rotated copy of the FFT slopes as
the detail normal layer (CE5 uses normal-map textures), no sun shadow on the highlight.
"""

from __future__ import annotations

import numpy as np
import wgpu

from ...graph import Pass, Tex
from ...graph.compute import linear_sampler, uniform_buffer
from ...scene.ocean_spectrum import N, OceanSpectrum
from ...scene.water import WATER_LEVEL

_SPECTRA: dict = {}


def _spectrum(seed: int, wind_speed: float) -> OceanSpectrum:
    key = (seed, round(wind_speed, 4))
    if key not in _SPECTRA:
        _SPECTRA[key] = OceanSpectrum(seed, wind_speed=wind_speed, rms_height=1.0)
    return _SPECTRA[key]


class OceanWavesPass(Pass):
    name = "ocean_waves"
    purpose = "Tessendorf FFT waves (numpy) at this frame's time -> displacement and slope textures"
    creates = (
        Tex("wave_displacement", "rgba16float", fixed=(N, N), display="unit",
            about="FFT ocean: dx, dy, dz (m), d2h/dxdy; tiles every 64 m"),
        Tex("wave_slope", "rgba16float", fixed=(N, N), display="unit",
            about="FFT ocean: dh/dx, dh/dy, d2h/dx2, d2h/dy2"),
    )
    params = {"height": 0.2, "chop": 1.0, "wind_speed": 7.0}  # RMS wave height (m), choppiness, m/s

    def encode(self, ctx, encoder) -> None:
        spec = _spectrum(ctx.inputs.settings.seed, ctx.param("wind_speed"))
        a, b = spec.fields(ctx.inputs.settings.seconds, ctx.param("chop")).textures()
        scale = ctx.param("height")  # the spectrum is normalised to 1 m RMS: fields scale linearly
        for name, data in (("wave_displacement", a), ("wave_slope", b)):
            ctx.device.queue.write_texture(
                {"texture": ctx.textures[name]}, (data * scale).astype(np.float16).tobytes(),
                {"bytes_per_row": N * 8, "rows_per_image": N}, (N, N, 1))


def wrap_sampler(ctx):
    return ctx.pipeline(("sampler", "linear-repeat"), lambda: ctx.device.create_sampler(
        mag_filter="linear", min_filter="linear", address_mode_u="repeat", address_mode_v="repeat"))


def grid_indices(gx: int, gy: int) -> np.ndarray:
    jj, ii = np.mgrid[0:gy - 1, 0:gx - 1]
    a = (jj * gx + ii).ravel()
    b, d = a + 1, a + gx
    return np.stack([a, b, d + 1, a, d + 1, d], axis=1).ravel().astype(np.uint32)


class OceanPass(Pass):
    name = "ocean"
    purpose = "water surface over the opaque scene: reflection, chromatic refraction, sun, absorption"
    reads = ("reflection", "wave_displacement", "wave_slope")
    creates = (
        Tex("refraction", "rgba16float", display="hdr", about="copy of the scene behind the water"),
        Tex("scene_depth", "r32float", neutral=(1.0, 0, 0, 0), display="depth",
            about="linear depth without the water (the refraction copy's)"),
    )
    modifies = ("hdr_color", "linear_depth", "depth")
    params = {"waves": 1.0, "detail": 0.6, "refraction_bump": 0.1, "reflection_bump": 0.1,
              "gloss": 0.9, "soft_shore": 1.0, "specular": 1.0, "density": 1.0,
              "fade_distance": 1500.0, "grid_x": 192.0, "grid_y": 128.0,
              "refraction_mask": 1.0}  # 0: no mask (for comparison: nearer objects bleed in)
    limits = {"grid_x": (2, 2048), "grid_y": (2, 2048)}  # the grid's index buffer

    def setup(self, ctx) -> None:
        module = ctx.shader(__file__, "ocean.wgsl")
        dfmt = ctx.formats["depth"]
        targets = [{"format": "rgba16float"}, {"format": "r32float"}]

        def pipe(label, vs, fs, compare, write, targets):
            return ctx.device.create_render_pipeline(
                label=label, layout=layout, vertex={"module": module, "entry_point": vs, "buffers": []},
                primitive={"topology": "triangle-list", "cull_mode": "none"},
                depth_stencil={"format": dfmt, "depth_write_enabled": write, "depth_compare": compare},
                fragment={"module": module, "entry_point": fs, "targets": targets})

        vis = wgpu.ShaderStage.VERTEX | wgpu.ShaderStage.FRAGMENT
        tex = {"sample_type": "float"}
        entries = [{"binding": i, "visibility": vis, "buffer": {"type": "uniform"}} for i in (0, 1, 2)]
        entries += [{"binding": i, "visibility": vis, "texture": tex} for i in (3, 4, 5, 6)]
        entries += [{"binding": 7, "visibility": vis, "texture": {"sample_type": "unfilterable-float"}}]
        entries += [{"binding": i, "visibility": vis, "sampler": {"type": "filtering"}} for i in (8, 9)]
        bgl = ctx.pipeline("ocean-bgl", lambda: ctx.device.create_bind_group_layout(entries=entries))
        layout = ctx.pipeline("ocean-layout", lambda: ctx.device.create_pipeline_layout(bind_group_layouts=[bgl]))
        self.surface = ctx.pipeline(("ocean-surface", dfmt), lambda: pipe(
            "ocean-surface", "vs_main", "fs_main", "less", True, targets))
        # Under water: colour only (the scene's own linear depth stays), no depth test.
        self.under = ctx.pipeline(("ocean-under", dfmt), lambda: pipe(
            "ocean-under", "vs_under", "fs_under", "always", False,
            [targets[0], {"format": "r32float", "write_mask": 0}]))
        self.uniform = uniform_buffer(ctx, "ocean", bytes(16))
        self.params_buf = ctx.params_buffer()
        self.bind = ctx.device.create_bind_group(layout=bgl, entries=[
            {"binding": 0, "resource": {"buffer": ctx.frame_buffer}},
            {"binding": 1, "resource": {"buffer": self.uniform}},
            {"binding": 2, "resource": {"buffer": self.params_buf}},
            {"binding": 3, "resource": ctx.view("wave_displacement")},
            {"binding": 4, "resource": ctx.view("wave_slope")},
            {"binding": 5, "resource": ctx.view("reflection")},
            {"binding": 6, "resource": ctx.view("refraction")},
            {"binding": 7, "resource": ctx.view("scene_depth")},
            {"binding": 8, "resource": linear_sampler(ctx)},
            {"binding": 9, "resource": wrap_sampler(ctx)}])

    def _grid(self, ctx) -> tuple[int, int, object, int]:
        gx, gy = max(2, int(ctx.param("grid_x"))), max(2, int(ctx.param("grid_y")))
        idx = ctx.pipeline(("ocean-grid", gx, gy), lambda: ctx.device.create_buffer_with_data(
            label="ocean-grid", data=grid_indices(gx, gy).tobytes(), usage=wgpu.BufferUsage.INDEX))
        return gx, gy, idx, 6 * (gx - 1) * (gy - 1)

    def encode(self, ctx, encoder) -> None:
        for src, dst in (("hdr_color", "refraction"), ("linear_depth", "scene_depth")):
            encoder.copy_texture_to_texture({"texture": ctx.textures[src]}, {"texture": ctx.textures[dst]},
                                            ctx.textures[src].size)
        gx, gy, idx, count = self._grid(ctx)
        under = float(ctx.inputs.camera.eye[2] < WATER_LEVEL)
        ctx.device.queue.write_buffer(self.uniform, 0, np.array([under, gx, gy, 0], np.float32).tobytes())
        ctx.params_buffer()  # refresh this frame's parameters (same buffer as bound)
        rp = ctx.render_pass(
            encoder,
            color_attachments=[{"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"},
                               {"view": ctx.view("linear_depth"), "load_op": "load", "store_op": "store"}],
            depth_stencil_attachment={"view": ctx.view("depth"), "depth_load_op": "load",
                                      "depth_store_op": "store", "stencil_read_only": True})
        rp.set_bind_group(0, self.bind)
        draws = 1
        if under:
            rp.set_pipeline(self.under)
            rp.draw(3)
            draws += 1
        rp.set_pipeline(self.surface)
        rp.set_index_buffer(idx, wgpu.IndexFormat.uint32)
        rp.draw_indexed(count, 1, 0, 0, 0)
        rp.end()
        ctx.count(draws=draws, triangles=count // 3)
