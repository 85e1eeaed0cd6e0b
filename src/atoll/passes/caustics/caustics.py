"""Water caustics (docs/water.md#caustics) in the terrain's second pass.

The report's two-pass terrain: the main pass lays down the base colour, then this pass draws the
terrain patches that reach below (or up to 2 m above) the water again with the same vertex maths,
depth EQUAL, and adds albedo x caustic light onto `hdr_color` (blended as dst x (1 + light / lighting), so
the terrain's albedo need not be evaluated again). It has the real interpolated
terrain normal and world position (no reconstruction), so caustics land on underwater terrain
and on steep faces just above the water, only where N.L > 0, scaled by the sun's shadow mask,
fading with water depth (`depth_fade`) and distance (k / (0.075 d^2), CE5).

The pattern: CE5 refracts a normal-mapped sun vector per channel and looks the result up in a
caustic texture; here the same ingredients come from the FFT waves themselves (ocean_waves:
`wave_slope` / `wave_displacement` carry the height's second derivatives, which a 64 x 64 compute
packs into `caustic_hessian` each frame, so a fragment takes two bilinear taps, not four): the sun ray refracted
into the water is followed to the surface point it entered through, and the focusing there is
1 / |det(I - D k H)| with k = 1 - 1/eta spread per channel (dispersion), clamped to 10 and raised
to `sharpness`. Choices (unconfirmed): the FFT tile shrunk to `scale` metres, two rotated copies,
focus depth capped at 3 m. Bounded: the ratio r of caustic light to the floor's own lighting
goes through R (1 - exp(-r / R)), R = `max_ratio` - 1 (linear where faint, never above R), so the
floor is at most `max_ratio` times as bright as without caustics, per channel (no clipping to
white in the shallows). The caustic light alone goes to `caustics` (captured, tested).
"""

from __future__ import annotations

import numpy as np

from ...draw.terrain import VERTEX_LAYOUT
from ...draw.terrain_subset import TerrainSubset
from ...graph import Compute, Pass, Program, Sampler, Setting, Tex, Use, write
from ...scene.ocean_spectrum import N
from ...scene.water import WATER_LEVEL

MAX_HEIGHT = 2.0  # metres above the water where steep faces still catch caustics
STEEP = 0.25      # above the water only faces with normal z below this catch them (caustics.wgsl)


def lit_triangles(z: np.ndarray, nz: np.ndarray, deepest: float) -> np.ndarray:
    """Per triangle (its vertices' heights and normal z, (n, 3)): whether caustic_light can be
    non-zero anywhere on it.
    A fragment's position and normal interpolate its vertices' (weights >= 0 summing to 1, so
    the normalised normal's z is at least the vertices' least), so a triangle wholly above the
    water and either wholly above MAX_HEIGHT or wholly flatter than STEEP gets none; nor one
    wholly deeper than `deepest`, the depth below which the caustics have faded under 2 %
    (the patch rule in encode, triangle by triangle). A centimetre's margin for float32."""
    low, high = z.min(1) - WATER_LEVEL, z.max(1) - WATER_LEVEL
    dry = (low > 0.01) & ((low > MAX_HEIGHT + 0.01) | (nz.min(1) > STEEP + 0.01))
    return ~dry & (high > deepest - WATER_LEVEL - 0.01)


class CausticsPass(Pass):
    name = "caustics"
    purpose = "terrain second pass: FFT-wave caustics added on underwater terrain (depth EQUAL)"
    inputs = ("depth", "shadow_mask", "wave_displacement", "wave_slope")
    outputs = (Tex("caustics", "rgba16float", display="hdr",
                   about="caustic light on the terrain (before its albedo)"),)
    modifies = ("hdr_color",)
    # the Hessian packed into one texture: two bilinear taps a fragment instead of four
    transients = (Tex("caustic_hessian", "rgba16float", fixed=(N, N), storage=True, display="unit",
                      about="the waves' d2h/dx2, d2h/dxdy, d2h/dy2 in one texture"),)
    settings = {
        "strength": Setting(0.6, "caustic light x the sun's, at its brightest", range=(0, 100)),
        "sharpness": Setting(2.0, "power the focusing is raised to", range=(0, 16)),
        "scale": Setting(8.0, "metres the FFT tile is shrunk to", range=(0.01, 1e4)),
        "focus": Setting(100.0, "focusing gain of the wave curvature", range=(0, 1e4)),
        "depth_fade": Setting(6.0, "metres of water over which the caustics fade", range=(0.01, 1e4)),
        "distance_k": Setting(400.0, "distance fade k / (0.075 d^2)", range=(0, 1e6)),
        "max_ratio": Setting(3.0, "the lit floor at most this many times as bright as without caustics (soft bound)",
                             range=(1, 100)),
    }
    samplers = (Sampler("wrap_s", address=("repeat", "repeat")),)
    programs = {
        "pack": Compute("caustics_pack.wgsl", (Use("wave_displacement", "wave_disp"), "wave_slope",
                                               write("caustic_hessian", "hessian_out")), grid="caustic_hessian"),
        "caustics": Program("caustics.wgsl", ("frame", "settings", "shadow_mask", "caustic_hessian", "wrap_s")),
    }

    def setup(self, ctx) -> None:
        prog = ctx.program(self, "caustics")
        module = prog.module
        dfmt = ctx.formats["depth"]
        add = {"color": {"src_factor": "dst", "dst_factor": "one", "operation": "add"},  # dst (1 + src)
               "alpha": {"src_factor": "zero", "dst_factor": "one", "operation": "add"}}
        self.pipeline = ctx.pipeline(("caustics", dfmt), lambda: ctx.device.create_render_pipeline(
            label="caustics", layout=prog.pipeline_layout,
            vertex={"module": module, "entry_point": "vs_main", "buffers": [VERTEX_LAYOUT]},
            primitive={"topology": "triangle-list", "cull_mode": "back", "front_face": "ccw"},
            depth_stencil={"format": dfmt, "depth_write_enabled": False, "depth_compare": "equal"},
            fragment={"module": module, "entry_point": "fs_main",
                      "targets": [{"format": "rgba16float", "blend": add}, {"format": "rgba16float"}]}))
        self._terrain = None   # the patches near the water: picked per terrain in encode
        self._lit_key = None

    def _wet(self, terrain) -> tuple[dict, np.ndarray, np.ndarray]:
        """The patches reaching below the highest waves, once per terrain: {LOD range: row} and
        the rows' AABB corners (mins, maxs: (n, 3))."""
        if self._terrain is not terrain:
            low = [p for p in terrain.patches if p.aabb_min[2] < WATER_LEVEL + MAX_HEIGHT]
            self.wet = ({tuple(r): k for k, p in enumerate(low) for r in p.lod_ranges},
                        np.array([p.aabb_min for p in low], np.float64).reshape(-1, 3),
                        np.array([p.aabb_max for p in low], np.float64).reshape(-1, 3))
            self._terrain = terrain
        return self.wet

    def _lit(self, ctx, terrain, deepest: float) -> TerrainSubset:
        """The wet patches' triangles that can catch caustics (lit_triangles), once per terrain
        and depth cut: from the sea camera 27k triangles are drawn instead of 160k."""
        if self._lit_key is None or self._lit_key[0] is not terrain or self._lit_key[1] != deepest:
            subset = TerrainSubset(ctx.device, terrain, self._wet(terrain)[0],
                                   lambda z, nz: lit_triangles(z, nz, deepest), "caustics")
            self._lit_key, self._subset = (terrain, deepest), subset
        return self._subset

    def encode(self, ctx, encoder) -> None:
        # lavapipe shades vertices on one thread: skip patches where the caustics have faded below
        # 2% anyway (deeper than 3.9 depth_fade, or farther than k / (0.075 d^2) = 0.02).
        deepest = WATER_LEVEL - 3.9 * self.value(ctx, "depth_fade")
        farthest = float(np.sqrt(self.value(ctx, "distance_k") / (0.075 * 0.02)))
        eye = np.asarray(ctx.inputs.camera.eye, dtype=np.float64)
        terrain = ctx.inputs.scene.terrain
        wet = self._wet(terrain)
        subset = self._lit(ctx, terrain, deepest)
        camera = ctx.inputs.drawables.camera
        # the same camera patches, eye and settings as the last frame: the same patches
        key = (camera.patches, tuple(eye), deepest, farthest)
        kept = getattr(self, "_drawn", None)
        if kept is not None and kept[0] is self._terrain and kept[1] == key:
            draws = kept[2]
        else:
            row, mins, maxs = wet   # every wet patch's test in one numpy call (a moving eye's each frame)
            ok = (maxs[:, 2] > deepest) & (
                np.linalg.norm(np.maximum(np.maximum(mins - eye, 0), eye - maxs), axis=1) < farthest)
            draws = [d for d in camera.patches if (k := row.get(tuple(d))) is not None and ok[k]]
            self._drawn = (self._terrain, key, draws)
        # The sun below the horizon lights no caustics (caustic_light): only the clear is left.
        lit = ctx.inputs.scene.sun.direction()[2] > 0.0
        if lit:
            cp = ctx.compute_pass(encoder)
            ctx.program(self, "pack").dispatch(ctx, cp)
            cp.end()
        rp = ctx.render_pass(
            encoder,
            color_attachments=[{"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"},
                               {"view": ctx.view("caustics"), "clear_value": (0, 0, 0, 0),
                                "load_op": "clear", "store_op": "store"}],
            depth_stencil_attachment={"view": ctx.view("depth"), "depth_read_only": True,
                                      "stencil_read_only": True})
        if lit:
            rp.set_pipeline(self.pipeline)
            rp.set_bind_group(0, ctx.program(self, "caustics").bind_group(ctx))
            subset.draw(ctx, rp, ctx.inputs.drawables.terrain, draws, "caustics")
        rp.end()
