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
import wgpu

from ...draw.indirect import IndirectSlots
from ...draw.terrain import VERTEX_LAYOUT, terrain_buffers
from ...graph import Compute, Pass, Program, Sampler, Setting, Tex, Use, write
from ...scene.ocean_spectrum import N
from ...scene.water import WATER_LEVEL

MAX_HEIGHT = 2.0  # metres above the water where steep faces still catch caustics
STEEP = 0.25      # above the water only faces with normal z below this catch them (caustics.wgsl)


def lit_triangles(vertices: np.ndarray, tri: np.ndarray, deepest: float) -> np.ndarray:
    """Per triangle ((n, 3) vertex ids): whether caustic_light can be non-zero anywhere on it.
    A fragment's position and normal interpolate its vertices' (weights >= 0 summing to 1, so
    the normalised normal's z is at least the vertices' least), so a triangle wholly above the
    water and either wholly above MAX_HEIGHT or wholly flatter than STEEP gets none; nor one
    wholly deeper than `deepest`, the depth below which the caustics have faded under 2 %
    (the patch rule in encode, triangle by triangle). A centimetre's margin for float32."""
    z = vertices["position"][:, 2][tri]
    nz = vertices["normal"][:, 2][tri]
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
        self._slots = None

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

    def _lit(self, ctx, terrain, deepest: float):
        """The index buffer of the wet patches' triangles that can catch caustics (lit_triangles),
        in the terrain drawable's order, and per triangle of the drawable's index buffer the
        count kept before it: a drawable range [a, b) is [kept[a], kept[b]) here. Once per
        terrain and depth cut. Why: lavapipe sets up and shades the vertices of every triangle
        drawn on one thread, and most of a wet patch's triangles get no caustics (from the sea:
        160k triangles drawn for 27k that can)."""
        key = (terrain, deepest)
        if self._lit_key is None or self._lit_key[0] is not terrain or self._lit_key[1] != deepest:
            vertices, idx = terrain_buffers(terrain)   # the drawable's own buffers, as uploaded
            tri = idx.reshape(-1, 3)
            keep = np.zeros(len(tri), bool)
            for first, count in self._wet(terrain)[0]:
                s = slice(first // 3, (first + count) // 3)
                keep[s] = lit_triangles(vertices, tri[s], deepest)
            kept = np.zeros(len(tri) + 1, np.int64)
            np.cumsum(keep, out=kept[1:])
            data = tri[keep].astype(np.uint32)
            buf = ctx.device.create_buffer_with_data(label="caustics-indices", data=data.tobytes() if len(data) else
                                                     np.zeros(3, np.uint32).tobytes(), usage=wgpu.BufferUsage.INDEX)
            self._lit_key, self._lit_buf = key, (buf, kept)
        return self._lit_buf

    def encode(self, ctx, encoder) -> None:
        # lavapipe shades vertices on one thread: skip patches where the caustics have faded below
        # 2% anyway (deeper than 3.9 depth_fade, or farther than k / (0.075 d^2) = 0.02).
        deepest = WATER_LEVEL - 3.9 * self.value(ctx, "depth_fade")
        farthest = float(np.sqrt(self.value(ctx, "distance_k") / (0.075 * 0.02)))
        eye = np.asarray(ctx.inputs.camera.eye, dtype=np.float64)
        terrain = ctx.inputs.scene.terrain
        wet = self._wet(terrain)
        buf, kept_before = self._lit(ctx, terrain, deepest)
        camera = ctx.inputs.drawables.camera
        drawable = ctx.inputs.drawables.terrain
        # the same camera patches, eye and settings as the last frame: the same records
        key = (camera.patches, tuple(eye), deepest, farthest)
        kept = getattr(self, "_drawn", None)
        if kept is not None and kept[0] is self._terrain and kept[1] == key and kept[2] is buf:
            records = kept[3]
        else:
            row, mins, maxs = wet   # every wet patch's test in one numpy call (a moving eye's each frame)
            ok = (maxs[:, 2] > deepest) & (
                np.linalg.norm(np.maximum(np.maximum(mins - eye, 0), eye - maxs), axis=1) < farthest)
            draws = tuple(d for d in camera.patches if (k := row.get(tuple(d))) is not None and ok[k])
            if kept is not None and kept[2] is buf and kept[4] == draws:
                records = kept[3]   # a moving eye that keeps its patches
            else:
                # the camera's ranges with the skirts it draws (the same pixels for depth EQUAL),
                # then each mapped onto the lit triangles' buffer
                fc = np.asarray(draws, np.int64).reshape(-1, 2)
                if drawable.skirts is not None and len(fc):
                    fc = drawable.skirts.records(fc)
                a, b = kept_before[fc[:, 0] // 3], kept_before[(fc[:, 0] + fc[:, 1]) // 3]
                records = np.zeros((int((b > a).sum()), 5), np.uint32)
                records[:, 0], records[:, 1], records[:, 2] = 3 * (b - a)[b > a], 1, 3 * a[b > a]
            self._drawn = (self._terrain, key, buf, records, draws)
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
        if lit and len(records):
            rp.set_pipeline(self.pipeline)
            rp.set_bind_group(0, ctx.program(self, "caustics").bind_group(ctx))
            rp.set_vertex_buffer(0, drawable.terrain.vertices)
            rp.set_index_buffer(buf, wgpu.IndexFormat.uint32)
            if self._slots is None or self._slots_max < len(records):
                self._slots_max = max(len(records), 3 * drawable.patches)
                self._slots = IndirectSlots(ctx.device, "caustics-indirect", self._slots_max)
            self._slots.draw(ctx, rp, "caustics", records)
            ctx.count(draws=len(records), triangles=int(records[:, 0].astype(np.int64).sum()) // 3)
        rp.end()
