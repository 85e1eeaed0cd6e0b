"""The water surface (docs/water.md#ocean), displaced by the waves of passes/ocean_waves.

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
the detail normal layer (CE5 uses normal-map textures), no sun shadow on the highlight. The
moon has the same two lobes with its own light (the atmosphere model's moonlight), so a risen
moon lays a glint path on the sea.
"""

from __future__ import annotations

import numpy as np
import wgpu

from ...graph import Buffer, Pass, Program, Sampler, Setting, Tex, Use
from ...scene import atmosphere
from ...scene.water import WATER_LEVEL


GRID_MIN = 16   # the projected grid's fewest vertices a side, however small the output


def clamped_rows(camera, gx: int, gy: int, fade_distance: float) -> int:
    """The projected grid's top rows that lie wholly above the water's horizon (every vertex
    clamped onto the plane at 0.9 of the far distance, beyond the waves' fade: flat).
    Their vertices on one column sit on one straight line on the plane (the far corners
    interpolate linearly down the screen), so one strip from the top row to the last of them
    covers what the strips between them did. Returns the row drawn as the top row (the strips
    above it are skipped); 0 when nothing can be skipped (camera under water)."""
    fc = np.asarray(camera.far_corners(), np.float64)
    dz = WATER_LEVEL - float(camera.eye[2])
    if dz >= 0.0:
        return 0
    v = 0.5 - np.linspace(1.15, -1.3, gy) * 0.5         # the rows' screen v, as vs_main places them
    clamped = np.ones(gy, bool)
    for x in (-1.15, 1.15):                             # ray.z is linear along a row: its ends decide
        u = x * 0.5 + 0.5
        top, bottom = fc[0] + (fc[1] - fc[0]) * u, fc[2] + (fc[3] - fc[2]) * u
        ray = top + (bottom - top) * v[:, None]
        # clamped in the shader when t = dz / ray.z is not in (0, 0.9); a margin for float32,
        # and far enough out that the clamped points lie beyond the waves' fade
        clamped &= (ray[:, 2] >= dz / 0.9 * (1 - 1e-3)) & (0.9 * np.linalg.norm(ray[:, :2], axis=1) > fade_distance)
    k = int(np.argmin(clamped)) if not clamped.all() else gy   # the first row not wholly clamped
    return max(k - 2, 0)   # row k - 1 stays: the strip to row k is not on that line


def grid_indices(gx: int, gy: int) -> np.ndarray:
    jj, ii = np.mgrid[0:gy - 1, 0:gx - 1]
    a = (jj * gx + ii).ravel()
    b, d = a + 1, a + gx
    return np.stack([a, b, d + 1, a, d + 1, d], axis=1).ravel().astype(np.uint32)


class OceanPass(Pass):
    name = "ocean"
    purpose = "water surface over the opaque scene: reflection, chromatic refraction, sun, absorption"
    inputs = ("reflection", "wave_displacement", "wave_slope")
    outputs = (
        Tex("refraction", "rgba16float", display="hdr", about="copy of the scene behind the water"),
        Tex("scene_depth", "r32float", neutral=(1.0, 0, 0, 0), display="depth",
            about="linear depth without the water (the refraction copy's)"),
    )
    modifies = ("hdr_color", "linear_depth", "depth")
    settings = {
        "waves": Setting(1.0, "FFT displacement, x the waves' own", range=(0, 10)),
        "detail": Setting(0.6, "the finer rotated copy of the slopes (detail normals)", range=(0, 10)),
        "refraction_bump": Setting(0.1, "refraction offset per unit of N.xy (uv)", range=(-1, 1)),
        "reflection_bump": Setting(0.1, "reflection offset per unit of N.xy (uv)", range=(-1, 1)),
        "gloss": Setting(0.9, "CE5's Fresnel gloss; the sun lobes' sharpness", range=(0, 1)),
        "soft_shore": Setting(1.0, "soft shores: opacity per metre of water thickness", range=(0, 1e4)),
        "specular": Setting(1.0, "sun highlight, x", range=(0, 100)),
        "density": Setting(1.0, "absorption, x the extinction (0.45, 0.075, 0.045)/m", range=(0, 100)),
        "fade_distance": Setting(1500.0, "metres over which the waves fade out toward the horizon", range=(1, 1e6)),
        # the projected grid's vertices across and down a 1280x720 output, per preset; scaled with
        # the output's size (grid_size), so a cell spans the same pixels at every size
        "grid_x": Setting(192, "projected-grid vertices across a 1280-pixel-wide output (scaled with the width)",
                          range=(2, 2048), presets={"low": 96, "high": 256, "very_high": 384}),
        "grid_y": Setting(128, "projected-grid vertices down a 720-pixel-high output (scaled with the height)",
                          range=(2, 2048), presets={"low": 64, "high": 160, "very_high": 256}),
        "refraction_mask": Setting(1, "0: no mask (for comparison: nearer objects bleed in)", choices=(0, 1)),
    }
    # x: 1 when the camera is under water; y: the first grid row drawn (drawn as the top row)
    buffers = (Buffer("ocean", "Ocean", size=16),
               Buffer("sky", "SkyState", size=atmosphere.SKY_STATE_BYTES))   # the moon: its glint path
    samplers = (Sampler("clamp_s"), Sampler("wrap_s", address=("repeat", "repeat")))
    programs = {"ocean": Program("ocean.wgsl", (
        "frame", "ocean", "sky", "settings", Use("wave_displacement", "wave_disp"), "wave_slope", "reflection",
        "refraction", "scene_depth", "clamp_s", "wrap_s"))}

    def setup(self, ctx) -> None:
        prog = ctx.program(self, "ocean")
        dfmt = ctx.formats["depth"]
        targets = [{"format": "rgba16float"}, {"format": "r32float"}]

        def pipe(label, vs, fs, compare, write, targets):
            return ctx.pipeline((label, dfmt) + prog.key, lambda: ctx.device.create_render_pipeline(
                label=label, layout=prog.pipeline_layout,
                vertex={"module": prog.module, "entry_point": vs, "buffers": []},
                primitive={"topology": "triangle-list", "cull_mode": "none"},
                depth_stencil={"format": dfmt, "depth_write_enabled": write, "depth_compare": compare},
                fragment={"module": prog.module, "entry_point": fs, "targets": targets}))

        self.surface = pipe("ocean-surface", "vs_main", "fs_main", "less", True, targets)
        # Under water: colour only (the scene's own linear depth stays), no depth test.
        self.under = pipe("ocean-under", "vs_under", "fs_under", "always", False,
                          [targets[0], {"format": "r32float", "write_mask": 0}])

    def grid_size(self, ctx) -> tuple[int, int]:
        """The grid's vertices across and down this output: the settings' counts are for 1280x720
        and scale with the output, so a cell covers the same pixels (~6.7 at medium) at every size
        (a projected grid is a screen-space tessellation; lavapipe sets up its triangles on one
        thread). At least GRID_MIN a side."""
        w, h = ctx.width, ctx.height
        return (max(GRID_MIN, min(int(self.value(ctx, "grid_x")), round(self.value(ctx, "grid_x") * w / 1280))),
                max(GRID_MIN, min(int(self.value(ctx, "grid_y")), round(self.value(ctx, "grid_y") * h / 720))))

    def _grid(self, ctx) -> tuple[object, int]:
        gx, gy = self.grid_size(ctx)
        idx = ctx.pipeline(("ocean-grid", gx, gy), lambda: ctx.device.create_buffer_with_data(
            label="ocean-grid", data=grid_indices(gx, gy).tobytes(), usage=wgpu.BufferUsage.INDEX))
        return idx, 6 * (gx - 1) * (gy - 1)

    def update(self, ctx) -> None:
        camera = ctx.inputs.camera
        self._under = bool(camera.eye[2] < WATER_LEVEL)
        # lavapipe sets up triangles on one thread: the rows above the horizon (over half the
        # grid from the beach) collapse onto the far plane; one strip stands in for them all
        gx, gy = self.grid_size(ctx)
        key = (tuple(camera.eye), tuple(camera.target), camera.fov_y_deg, camera.far, camera.aspect, gx, gy,
               self.value(ctx, "fade_distance"))
        if getattr(self, "_rows_key", None) != key:
            self._rows_key, self._skip = key, clamped_rows(camera, gx, gy, key[-1])
        ctx.write_buffer(self, "ocean", np.array([self._under, self._skip, gx, gy], np.float32).tobytes())
        ctx.write_buffer(self, "sky", atmosphere.pack_sky_state(atmosphere.state_for(ctx.inputs.scene.sun)))

    def encode(self, ctx, encoder) -> None:
        for src, dst in (("hdr_color", "refraction"), ("linear_depth", "scene_depth")):
            ctx.pass_descriptors.copy_texture(encoder, ctx.textures[src], ctx.textures[dst], ctx.textures[src].size)
        idx, count = self._grid(ctx)
        rp = ctx.render_pass(
            encoder,
            color_attachments=[{"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"},
                               {"view": ctx.view("linear_depth"), "load_op": "load", "store_op": "store"}],
            depth_stencil_attachment={"view": ctx.view("depth"), "depth_load_op": "load",
                                      "depth_store_op": "store", "stencil_read_only": True})
        rp.set_bind_group(0, ctx.program(self, "ocean").bind_group(ctx))
        draws = 1
        if self._under:
            rp.set_pipeline(self.under)
            rp.draw(3)
            draws += 1
        rp.set_pipeline(self.surface)
        rp.set_index_buffer(idx, wgpu.IndexFormat.uint32)
        first = 6 * (self.grid_size(ctx)[0] - 1) * self._skip   # cells of the rows skipped
        rp.draw_indexed(count - first, 1, first, 0, 0)
        rp.end()
        ctx.count(draws=draws, triangles=(count - first) // 3)
