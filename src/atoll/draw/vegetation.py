"""Vegetation as a drawable: plant meshes, leaf textures, the impostor atlas and the per-frame
instance batches the geometry passes draw.

Batching (the report: near vegetation in small detailed batches, far vegetation as screen-aligned
quads in huge batches): every frame a compute pass (vegetation_cull.py) culls the instances per
view (camera, sun cascades, reflection) and sorts them by distance into, per species, one
instanced mesh draw for the near ones and, for all species together, one instanced impostor draw
for the far ones, as index lists with indirect draws; the numpy `reference` does the same on the
CPU (the tests' reference; gpu_cull 0). A pass therefore issues at most 5 draws for vegetation
whatever the instance count. Near and far overlap over a band around each species' switch
distance, where each plant switches whole at its own distance (foliage.wgsl instance_fade).

The impostor atlas is rendered at start-up from the real meshes: VIEWS directions around each
species (our choice: 8, the technique does not give the count), level and raised by RAISED_DEG
(a palm's fronds seen from 20-50 degrees up spread far wider than its level view shows: from the
overview its impostors covered 0.29x its meshes' pixels), and one from above, each mip
baked at its own size: albedo with coverage, the visible side's normal with translucency, the
baked AO and depth, so impostors are shaded by the mesh's function and write its depth.

The vegetation pass (passes/vegetation) prepares the frame's batches before any geometry pass
runs; those then call `draw(ctx, rp, view, phase)` (draw/__init__.py) in the phases "prepass",
"main", "shadow" (the sun's cascades, culled by sun_shadows through `cull_lights` first) and
"reflection" (impostors only); other phases draw no vegetation.
"""

from __future__ import annotations

import numpy as np
import wgpu

from ..scene import vegetation as veg_cpu
from ..scene.vegetation import SPECIES, VERTEX_DTYPE
from pathlib import Path


from ..gpu.textures import read_texture
from ..gpu.wgsl import compile_wgsl
from ..scene.water import WATER_LEVEL, reflection_frustum_planes
from .vegetation_cull import (CAMERA, CASTERS, LIGHT_SLOTS, LIGHTS, OPEN, RECORD_BYTES, RECORDS, REFLECTION,
                              SLOT_BYTES, VegetationCull, view_record)

HERE = __file__
VIEWS = 8            # impostor views per species around it (the atlas has one more: from above)
RAISED_DEG = 35.0    # the raised views' elevation (foliage.wgsl picks them from half of it up to the top view's 53 degrees)
# Species drawn with their raised views: the palm, whose fronds spread level and read as a thin arc
# seen level (from the overview at 17:30 its impostors covered 0.29x its meshes' pixels, 0.80x
# with them). The tree's level view, its card stretched by the crown's depth, covers its mesh
# better (0.90x) than its raised view (0.82x). Their raised views are an atlas row of their own
# after the species' rows (no top view there).
RAISED_SPECIES = ("palm",)
COLUMNS = VIEWS + 1  # atlas tiles per species row: the side views, then the top view
TILE = 128           # atlas texels per view
ATLAS_LEVELS = 6     # mips of the atlas, each baked at its size (128 .. 4 texels a view)
IMPOSTOR_MARGIN = 1.05
SHADOW_RANGE_M = 500.0  # the sun cascades reach ~486 m (passes/sun_shadows)
SHADOW_VIEWS = 5     # light views per frame the shadow instance buffer has room for (sun cascades)
FAR_M = {"palm": 1800.0, "bush": 450.0, "fern": 260.0, "tree": 1800.0}   # impostors fade out beyond (our choice)
SWITCH_RATIO = {"palm": 1.0, "bush": 0.55, "fern": 0.45, "tree": 1.0}   # of the switch distance
BEND = {"palm": 0.12, "bush": 0.25, "fern": 0.35, "grass": 0.6, "tree": 0.06}  # main bending per plant height
IMPOSTOR_SPECIES = ("palm", "bush", "fern", "tree")
ATLAS_ROWS = tuple((n, False) for n in IMPOSTOR_SPECIES) + tuple((n, True) for n in RAISED_SPECIES)   # (species, raised)
CROWN_SPECIES = ("palm", "tree")   # leaf normals out of the crown (scene/vegetation.py), kept unflipped in the atlas
UNIFORM_FLOATS = 4 * (3 + 2 * len(SPECIES))   # foliage.wgsl Vegetation: wind, detail, size[], bend[], atlas
# quality presets: density scale, switch distance m, grass distance m
QUALITY = {0: (0.5, 45.0, 25.0), 1: (1.0, 70.0, 35.0), 2: (2.0, 100.0, 50.0), 3: (8.0, 140.0, 70.0)}

MESH_LAYOUT = {
    "array_stride": VERTEX_DTYPE.itemsize, "step_mode": "vertex",
    "attributes": [
        {"format": "float32x3", "offset": VERTEX_DTYPE.fields["position"][1], "shader_location": 0},
        {"format": "float32x3", "offset": VERTEX_DTYPE.fields["normal"][1], "shader_location": 1},
        {"format": "float32x3", "offset": VERTEX_DTYPE.fields["uv"][1], "shader_location": 2},
        {"format": "unorm8x4", "offset": VERTEX_DTYPE.fields["color"][1], "shader_location": 3},
    ],
}
def preset(params: dict) -> tuple[float, float, float]:
    """(density scale, switch distance m, grass distance m) from the vegetation pass's params."""
    d, s, g = QUALITY[int(np.clip(params["quality"], 0, 3))]
    return d * params["density_scale"], s * params["switch_scale"], g * params["switch_scale"]


def _texture_with_mips(device, levels: list[np.ndarray], label: str, layers: int = 1):
    """Upload (layers, n, n, 4) or (h, w, 4) uint8 mips."""
    first = levels[0] if layers > 1 else levels[0][None]
    tex = device.create_texture(label=label, size=(first.shape[2], first.shape[1], layers), format="rgba8unorm",
                                mip_level_count=len(levels),
                                usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST)
    for m, lv in enumerate(levels):
        lv = lv if layers > 1 else lv[None]
        for k in range(layers):
            h, w = lv.shape[1:3]
            device.queue.write_texture({"texture": tex, "mip_level": m, "origin": (0, 0, k)},
                                       np.ascontiguousarray(lv[k]).tobytes(),
                                       {"offset": 0, "bytes_per_row": w * 4, "rows_per_image": h}, (w, h, 1))
    return tex


def _weighted_mips(img: np.ndarray, coverage: np.ndarray, levels: int) -> list[np.ndarray]:
    """Mips of the normal atlas averaged over covered texels only."""
    out, cur, cov = [img], img.astype(np.float64) / 255, coverage.astype(np.float64)[..., None] / 255
    for _ in range(levels - 1):
        h, w = cur.shape[0] // 2, cur.shape[1] // 2
        q = (cur * cov).reshape(h, 2, w, 2, 4).sum(axis=(1, 3))
        c = cov.reshape(h, 2, w, 2, 1).sum(axis=(1, 3))
        cur, cov = q / np.maximum(c, 1e-6), c / 4
        out.append(np.round(np.clip(cur, 0, 1) * 255).astype(np.uint8))
    return out


def _dilated(levels: list[np.ndarray], coverage: list[np.ndarray], channels: int, steps: int = 4) -> list[np.ndarray]:
    """Each mip with its empty texels (coverage 0) filled from their covered neighbours, `steps`
    texels out: bilinear filtering at a cut-out's edge then blends toward the plant's own colour
    and normal, not toward the cleared black (a dark fringe) or a zero normal. The bake clears
    the empty texels to 0, so a neighbour's sum needs no mask (uint16 sums: the bake's time was
    mostly this)."""
    out = []
    for img, cov in zip(levels, coverage):
        val = img[..., :channels].astype(np.uint16)
        have = cov > 0
        val[~have] = 0
        for _ in range(steps):
            acc = np.zeros_like(val)
            cnt = np.zeros(have.shape, np.uint8)
            for axis, shift in ((0, 1), (0, -1), (1, 1), (1, -1)):
                cnt += np.roll(have, shift, axis)
                acc += np.roll(val, shift, axis)
            fill = ~have & (cnt > 0)
            n = cnt[fill][:, None]
            val[fill] = (acc[fill] + n // 2) // n
            have = have | fill
        res = img.copy()
        res[..., :channels] = val.astype(np.uint8)
        out.append(res)
    return out


def _in_planes(centre: np.ndarray, radius: np.ndarray, planes: np.ndarray) -> np.ndarray:
    """Spheres inside (or cutting) every plane. Plane by plane: a (N, 3) @ (3, 6) matmul goes
    through BLAS threads that fight lavapipe's for the cores (50 ms for 55k spheres, here ~1 ms)."""
    keep = np.ones(len(centre), bool)
    for a, b, c, w in planes:
        keep &= centre[:, 0] * a + centre[:, 1] * b + centre[:, 2] * c + w >= -radius
    return keep


def receiver_planes(planes: np.ndarray, eye, reach_m: float | None) -> np.ndarray:
    """A camera's frustum planes with the far one pulled in to view depth `reach_m` from `eye`
    (None: unchanged): where the pixels a sun cascade shadows lie (passes/sun_shadows)."""
    if reach_m is None:
        return planes
    fwd = planes[4, :3] / np.linalg.norm(planes[4, :3])   # the near plane faces along the view
    out = np.array(planes, np.float64)
    out[5, :3], out[5, 3] = -fwd, float(fwd @ np.asarray(eye, np.float64)[:3]) + float(reach_m)
    return out


class VegetationDrawable:
    """GPU data of one island's vegetation at one density."""

    def __init__(self, device, terrain, seed: int, density: float, species_scale: dict | None = None):
        self.device, self.seed, self.density = device, seed, density
        self.terrain, self.species_scale = terrain, species_scale
        meshes = veg_cpu.species_meshes(seed)
        self.meshes = meshes
        verts = np.concatenate([m.vertices for m in meshes])
        self.ranges, first, base = [], 0, 0   # per species (first_index, count, base_vertex)
        for m in meshes:
            self.ranges.append((first, len(m.indices), base))
            first += len(m.indices)
            base += len(m.vertices)
        self.vertices = device.create_buffer_with_data(label="vegetation-vertices", data=verts.tobytes(),
                                                       usage=wgpu.BufferUsage.VERTEX)
        self.indices = device.create_buffer_with_data(
            label="vegetation-indices", data=np.concatenate([m.indices for m in meshes]).tobytes(),
            usage=wgpu.BufferUsage.INDEX)
        leaves = veg_cpu.leaf_textures(seed)
        self.leaf_tex = _texture_with_mips(device, veg_cpu.mip_chain(leaves, 6), "leaf-textures", layers=len(leaves))
        self.sampler = device.create_sampler(label="foliage", mag_filter="linear", min_filter="linear",
                                             mipmap_filter="linear", address_mode_u="repeat",
                                             address_mode_v="repeat")
        self.instances = veg_cpu.place(terrain, density, species_scale)
        # the shaders read the plants from one storage binding: past its limit (4M plants on
        # lavapipe; very_high x 16 asks 7M) an even subsample, still sorted by species
        cap = device.limits["max-storage-buffer-binding-size"] // self.instances.itemsize
        self.dropped = max(len(self.instances) - cap, 0)
        if self.dropped:
            self.instances = self.instances[np.linspace(0, len(self.instances) - 1, cap).astype(np.int64)]
        self.species = self.instances["yaw_phase"][:, 2].astype(np.int64)
        self.pos = self.instances["pos_scale"][:, :3].astype(np.float64)
        self.scale = self.instances["pos_scale"][:, 3].astype(np.float64)
        self.uniform = device.create_buffer(label="vegetation-uniform", size=UNIFORM_FLOATS * 4,
                                            usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST)
        # bounding spheres (for culling): a height above the base, at least half the height wide
        self.heights = np.array([m.height for m in meshes])[self.species] * self.scale
        self.radii = np.maximum(np.array([m.radius for m in meshes])[self.species] * self.scale, self.heights * 0.5)
        self.centre = self.pos.copy()
        self.centre[:, 2] += self.heights * 0.5
        self.cull = VegetationCull(device, self.instances, self.species, self.centre, self.radii, self.heights,
                                   self.ranges, tuple(SPECIES.index(n) for n in IMPOSTOR_SPECIES))
        # indirect draws with first_instance (else the numpy path: its direct draws set it)
        self.indirect_first_instance = "indirect-first-instance" in device.features
        self.gpu_path, self.light_slots, self.list_buf, self._group0s = False, {}, None, {}
        self._bundles: dict = {}   # (phase, dynamic offsets) -> (objects bound, {slot: render bundle})
        self._light_records: dict = {}   # {key: (casts, the sun cascades' cull records)} of the last frames
        self.bake_ms = 0.0
        self._bake_impostors()
        self.batches = {"camera": [], "shadow": [], "reflection": []}

    # -- impostor atlas -------------------------------------------------------------------------

    def extents(self, name: str) -> tuple[float, float]:
        m = self.meshes[SPECIES.index(name)]
        return m.radius * IMPOSTOR_MARGIN, m.height * IMPOSTOR_MARGIN

    def _bake_impostors(self) -> None:
        import time

        t0 = time.perf_counter()
        dev = self.device
        rows = len(ATLAS_ROWS)
        module = compile_wgsl(dev, Path(__file__).with_name("impostor_bake.wgsl"), label="impostor-bake")
        vis = wgpu.ShaderStage.VERTEX | wgpu.ShaderStage.FRAGMENT
        layout = dev.create_bind_group_layout(entries=[
            {"binding": 0, "visibility": vis, "buffer": {"type": "uniform", "has_dynamic_offset": True}},
            {"binding": 1, "visibility": wgpu.ShaderStage.FRAGMENT,
             "texture": {"sample_type": "float", "view_dimension": "2d-array"}},
            {"binding": 2, "visibility": wgpu.ShaderStage.FRAGMENT, "sampler": {"type": "filtering"}}])
        pipe = dev.create_render_pipeline(
            layout=dev.create_pipeline_layout(bind_group_layouts=[layout]),
            vertex={"module": module, "entry_point": "vs_main", "buffers": [MESH_LAYOUT]},
            primitive={"topology": "triangle-list", "cull_mode": "none"},
            depth_stencil={"format": "depth32float", "depth_write_enabled": True, "depth_compare": "less"},
            fragment={"module": module, "entry_point": "fs_main",
                      "targets": [{"format": "rgba8unorm"}] * 3})
        slots = np.zeros((rows * COLUMNS, 64), np.float32)
        for r, (name, raised) in enumerate(ATLAS_ROWS):
            rx, hz = self.extents(name)
            flip = float(name not in CROWN_SPECIES)   # impostor_bake.wgsl: which normal the atlas keeps
            elevation = np.sin(np.radians(RAISED_DEG)) if raised else 0.0
            for k in range(VIEWS):
                a = 2 * np.pi * k / VIEWS
                slots[r * COLUMNS + k, :8] = (np.cos(a), np.sin(a), 0, flip, rx, hz, elevation, 0)
            slots[r * COLUMNS + VIEWS, :8] = (0, 0, 1, flip, rx, hz, 0, 0)   # from above: dir z = 1
        ubuf = dev.create_buffer_with_data(data=slots.tobytes(), usage=wgpu.BufferUsage.UNIFORM)
        bind = dev.create_bind_group(layout=layout, entries=[
            {"binding": 0, "resource": {"buffer": ubuf, "offset": 0, "size": 32}},
            {"binding": 1, "resource": self.leaf_tex.create_view(dimension="2d-array")},
            {"binding": 2, "resource": self.sampler}])
        # Every mip level is a bake of its own at its size, not a filtered copy of the first: the
        # mesh drawn that small (its leaf textures at the matching mip, its thin fronds and
        # twigs kept or lost by the same pixel sampling) is what the impostor shows there, so
        # mesh and impostor cover alike at the switch whatever its size on screen.
        mips = {"albedo": [], "normal": [], "extra": []}
        usage = wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.COPY_SRC
        for level in range(ATLAS_LEVELS):
            tile = TILE >> level
            w, h = COLUMNS * tile, rows * tile
            targets = [dev.create_texture(size=(w, h, 1), format="rgba8unorm", usage=usage) for _ in mips]
            depth = dev.create_texture(size=(w, h, 1), format="depth32float", usage=wgpu.TextureUsage.RENDER_ATTACHMENT)
            enc = dev.create_command_encoder()
            rp = enc.begin_render_pass(
                color_attachments=[{"view": t.create_view(), "clear_value": (0, 0, 0, 0), "load_op": "clear",
                                    "store_op": "store"} for t in targets],
                depth_stencil_attachment={"view": depth.create_view(), "depth_clear_value": 1.0,
                                          "depth_load_op": "clear", "depth_store_op": "store"})
            rp.set_pipeline(pipe)
            rp.set_vertex_buffer(0, self.vertices)
            rp.set_index_buffer(self.indices, wgpu.IndexFormat.uint32)
            for r, (name, raised) in enumerate(ATLAS_ROWS):
                first, count, base = self.ranges[SPECIES.index(name)]
                for k in range(VIEWS if raised else COLUMNS):
                    rp.set_viewport(k * tile, r * tile, tile, tile, 0.0, 1.0)
                    rp.set_bind_group(0, bind, [(r * COLUMNS + k) * 256])
                    rp.draw_indexed(count, 1, first, base, 0)
            rp.end()
            dev.queue.submit([enc.finish()])
            for key, t in zip(mips, targets):
                mips[key].append(read_texture(dev, t))
                t.destroy()
            depth.destroy()
        self.atlas_images = (mips["albedo"][0], mips["normal"][0])   # kept for tests and captures
        self.atlas_extra_image = mips["extra"][0]   # AO, depth
        cover = [m[..., 3] for m in mips["albedo"]]
        self.atlas_albedo = _texture_with_mips(dev, _dilated(mips["albedo"], cover, 3), "impostor-albedo")
        self.atlas_normal = _texture_with_mips(dev, _dilated(mips["normal"], cover, 4), "impostor-normal")
        self.atlas_extra = _texture_with_mips(dev, _dilated(mips["extra"], cover, 4), "impostor-extra")
        self.bake_ms = (time.perf_counter() - t0) * 1e3

    # -- per frame ------------------------------------------------------------------------------

    def pack_uniform(self, params: dict, switch_m: float, grass_m: float) -> bytes:
        u = np.zeros(UNIFORM_FLOATS, np.float32)
        ns = len(SPECIES)
        d = np.array([params["wind_x"], params["wind_y"]], np.float64)
        d = d / max(np.linalg.norm(d), 1e-9)
        u[0:4] = (d[0], d[1], params["wind_strength"], params["detail_freq"])
        u[4:8] = (params["leaf_amp"], params["branch_amp"], params["fade_band_m"], veg_cpu.ALPHA_CUTOFF)
        for s, name in enumerate(SPECIES):
            m = self.meshes[s]
            imp = name in IMPOSTOR_SPECIES
            rx, hz = self.extents(name)
            far = FAR_M.get(name, grass_m)
            u[8 + 4 * s:12 + 4 * s] = (switch_m * SWITCH_RATIO.get(name, 1.0), far, hz, rx)
            row = IMPOSTOR_SPECIES.index(name) if imp else 0
            # z: has an impostor (1), or 1 + the atlas row of its raised views
            high = ATLAS_ROWS.index((name, True)) + 1.0 if name in RAISED_SPECIES else float(imp)
            u[8 + 4 * (ns + s):12 + 4 * (ns + s)] = (BEND[name] / m.height, float(name != "grass"), high, row)
        u[-4:] = (VIEWS, len(ATLAS_ROWS), COLUMNS, np.sin(np.radians(RAISED_DEG / 2)))
        return u.tobytes()

    def _ranges(self, kind: str, switch_m: float, grass_m: float, band: float) -> np.ndarray:
        """(species, 4) distance ranges of a view kind: x near mesh below, y impostor above,
        z impostor below (m); the GPU cull and the numpy reference both sort by these."""
        r = np.zeros((len(SPECIES), 4))
        r[:, 0], r[:, 2] = -1.0, -1.0          # off: nothing is nearer than -1 m
        reach = SHADOW_RANGE_M if kind == "shadow" else np.inf
        for s, name in enumerate(SPECIES):
            if name in IMPOSTOR_SPECIES:
                sw = switch_m * SWITCH_RATIO[name]
                if kind != "reflection":       # the reflection draws impostors only
                    r[s, 0] = min(sw + band, reach)
                r[s, 1:3] = (sw - band, min(FAR_M[name], reach)) if kind != "reflection" else (-1.0, FAR_M[name])
            elif kind == "camera":             # grass casts no shadow (cheap, hardly visible), is not reflected
                r[s, 0] = grass_m
        return r

    def _casts_into(self, idx, casts, sun) -> np.ndarray:
        """Of the plants `idx`, those whose shadow on the ground reaches into `casts`' planes (a
        sphere around plant and shadow, the shadow heights / tan(sun elevation) long, capped for
        a low sun), as vegetation_cull.wgsl tests it."""
        sun = np.asarray(sun, np.float64)
        h = self.heights[idx]
        length = h / max(sun[2], 0.15)
        flat = -sun[:2] / max(np.linalg.norm(sun[:2]), 1e-6)
        mid = self.centre[idx].copy()
        mid[:, :2] += flat * (0.5 * length[:, None])
        mid[:, 2] -= h * 0.5
        return _in_planes(mid, self.radii[idx] + 0.5 * length, casts)

    def reference(self, ranges: np.ndarray, eye, planes, casts=None, sun=None) -> dict:
        """The numpy reference of the GPU cull (vegetation_cull.wgsl): {(kind, species): plant
        indices} of the plants whose sphere is inside `planes` (and, given `casts`, the camera's
        planes, whose sphere around plant + shadow on the ground is inside those), sorted into
        near meshes / impostors by their distance to `eye`."""
        d = np.linalg.norm(self.pos - np.asarray(eye, np.float64)[:3], axis=1)
        cull = _in_planes(self.centre, self.radii, planes)
        if casts is not None:
            cull &= self._casts_into(slice(None), casts, sun)
        r = ranges[self.species]
        out = {("mesh", s): np.flatnonzero(cull & (self.species == s) & (d < r[:, 0])) for s in range(len(SPECIES))}
        out[("impostor", -1)] = np.flatnonzero(cull & (d > r[:, 1]) & (d < r[:, 2]))
        return out

    def prepare(self, ctx, params: dict) -> None:
        """This frame's uniforms and views. GPU path: the view records (culled in encode and by
        sun_shadows via cull_lights); numpy path (`gpu_cull` 0, or an adapter without indirect
        first-instance): the reference's index lists, uploaded."""
        _, switch_m, grass_m = preset(params)
        band = float(params["fade_band_m"])
        self.impostor_depth = bool(params.get("impostor_depth", 0))
        cam = ctx.inputs.camera
        sun = np.asarray(ctx.inputs.scene.sun.direction(), np.float64)
        # A still camera and sun with the same settings (a steady loop) make the same ranges,
        # uniform and view records: made once (~0.3 ms of small numpy calls a frame).
        state = getattr(cam, "_state", None)
        key = (tuple(params.items()), state() if state else None, sun.tobytes())
        kept = getattr(self, "_prepared", None)
        if key[1] is None or kept is None or kept[0] != key:
            planes = cam.frustum_planes()
            refl_planes = reflection_frustum_planes(cam, WATER_LEVEL)
            rk = {k: self._ranges(k, switch_m, grass_m, band) for k in ("camera", "shadow", "reflection")}
            views = [view_record(CAMERA, planes, cam.eye, rk["camera"]),
                     view_record(CASTERS, OPEN, cam.eye, rk["shadow"], planes, sun),
                     view_record(REFLECTION, refl_planes, cam.eye, rk["reflection"])]
            kept = self._prepared = (key, (planes, refl_planes, rk, self.pack_uniform(params, switch_m, grass_m), views))
        planes, refl_planes, self.ranges_by_kind, uniform, views = kept[1]
        if uniform != getattr(self, "_uniform_written", None):
            self.device.queue.write_buffer(self.uniform, 0, uniform)
            self._uniform_written = uniform
        wanted = int(params.get("gpu_cull", 1)) == 1
        self.gpu_path = wanted and self.cull.fits and self.indirect_first_instance
        self.drawn = {}          # pass -> (vegetation draw calls, triangles) this frame
        self.light_slots, self.light_casts = {}, {}
        self.eye, self.sun, self.camera_planes = np.asarray(cam.eye, np.float64), sun, planes
        if self.gpu_path:
            self.frame_views = views
            return
        self.frame_views = None
        d = np.linalg.norm(self.pos - self.eye, axis=1)
        parts, batches, first = [], {"camera": [], "shadow": [], "reflection": []}, 0
        self.shadow_sets, self.shadow_view_counts = [], []
        for set_name, lists in (("camera", self.reference(self.ranges_by_kind["camera"], cam.eye, planes)),
                                ("shadow", self.reference(self.ranges_by_kind["shadow"], cam.eye, OPEN, planes, sun)),
                                ("reflection", self.reference(self.ranges_by_kind["reflection"], cam.eye, refl_planes))):
            for (kind, species), idx in lists.items():
                if not len(idx):
                    continue
                if set_name == "shadow":   # culled again per cascade at draw time (shadow_batches)
                    self.shadow_sets.append((kind, species, idx))
                if set_name == "camera" and kind == "mesh":
                    idx = idx[np.argsort(d[idx], kind="stable")]   # near to far: early depth rejects more
                parts.append(idx.astype(np.uint32))
                batches[set_name].append((kind, species, first, len(idx)))
                first += len(idx)
        self.shadow_cursor = first
        shadow_room = sum(len(x[2]) for x in self.shadow_sets) * SHADOW_VIEWS
        data = np.concatenate(parts) if parts else np.zeros(1, np.uint32)
        self.list_buf = self._fit_buffer(getattr(self, "list_buf", None), (first + shadow_room) * 4, "vegetation-cpu-lists")
        self.device.queue.write_buffer(self.list_buf, 0, data.tobytes())
        self.batches = batches

    def encode(self, ctx, encoder) -> None:
        """GPU path: cull the camera, casters and reflection views (those that moved)."""
        if self.gpu_path:
            self.cull.cull(ctx, encoder, CAMERA, self.frame_views)

    def cull_lights(self, ctx, encoder, view_projs: list, reach_m: list | None = None) -> None:
        """Cull the sun's light views (GPU path: before the pass draws them; a view beyond the
        slots draws the casters' list). `reach_m`, per view: the farthest view depth of the pixels
        that view shadows (None: the camera's far plane); a caster whose shadow on the ground ends
        before it is left out (most of a near cascade's box looks toward the sun across the island)."""
        from ..scene.light_space import frustum_planes

        reach_m = list(reach_m) if reach_m is not None else [None] * len(view_projs)
        keys = [np.asarray(vp, np.float64).tobytes() for vp in view_projs]
        shadow = self.ranges_by_kind["shadow"]
        # a still camera and sun: the same casts and records as an earlier frame's (made once;
        # the last few sets kept: sun_shadows redraws its standing far cascades in turn, so the
        # set of views alternates from frame to frame)
        key = (tuple(keys), tuple(reach_m), self.eye.tobytes(), self.sun.tobytes(), self.camera_planes.tobytes(),
               shadow.tobytes(), self.gpu_path)
        kept_all = self._light_records
        kept = kept_all.get(key)
        if kept is None:
            casts = {k: receiver_planes(self.camera_planes, self.eye, r) for k, r in zip(keys, reach_m)}
            records = [view_record(LIGHTS + k, frustum_planes(np.asarray(vp, np.float64)), self.eye, shadow,
                                   casts[keys[k]], self.sun) for k, vp in enumerate(view_projs[:LIGHT_SLOTS])] \
                if self.gpu_path else []
            if len(kept_all) >= 4:
                kept_all.pop(next(iter(kept_all)))
            kept = kept_all[key] = (casts, records)
        self.light_casts = kept[0]   # the numpy path's
        if not self.gpu_path:
            return
        keys = keys[:LIGHT_SLOTS]
        for k, vp_key in enumerate(keys):
            self.light_slots[vp_key] = LIGHTS + k
        self.cull.cull(ctx, encoder, LIGHTS, kept[1])

    def _fit_buffer(self, buf, nbytes: int, label: str):
        if buf is not None and buf.size >= nbytes:
            return buf
        if buf is not None:
            buf.destroy()
        return self.device.create_buffer(label=label, size=max(int(nbytes * 1.25) // 32 * 32 + 32, 1 << 16),
                                         usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_DST)

    def shadow_batches(self, view_proj) -> list:
        """Numpy path: the shadow candidates inside one light view, written to their own part of
        the list buffer (queue writes land before the frame's submit; each view has its own range)."""
        from ..scene.light_space import frustum_planes

        planes = frustum_planes(np.asarray(view_proj, np.float64))
        out, parts, first = [], [], self.shadow_cursor
        casts = getattr(self, "light_casts", {}).get(np.asarray(view_proj, np.float64).tobytes())
        for kind, s, idx in self.shadow_sets:
            keep = idx[_in_planes(self.centre[idx], self.radii[idx], planes)]
            if casts is not None:   # the cascade's own receivers (cull_lights)
                keep = keep[self._casts_into(keep, casts, self.sun)]
            if len(keep):
                parts.append(keep.astype(np.uint32))
                out.append((kind, s, first, len(keep)))
                first += len(keep)
        self.shadow_view_counts.append(first - self.shadow_cursor)
        if parts:
            if first * 4 > self.list_buf.size:   # more light views than planned for: the candidates
                return self.batches["shadow"]
            self.device.queue.write_buffer(self.list_buf, self.shadow_cursor * 4, np.concatenate(parts).tobytes())
            self.shadow_cursor = first
        return out

    def report(self) -> dict:
        """Counts of this frame's lists (the GPU path reads its records back: a report waits)."""
        gpu = getattr(self, "gpu_path", False)
        counts = self.cull.counts() if gpu else None

        def count(set_name):
            out = {}
            if gpu:
                slot = {"camera": CAMERA, "shadow": CASTERS, "reflection": REFLECTION}[set_name]
                for r, n in enumerate(counts[slot]):
                    if n:
                        out[f"{SPECIES[r]}_mesh" if r < len(SPECIES) else "impostors"] = int(n)
                return out
            for kind, s, _, n in self.batches[set_name]:
                out[f"{SPECIES[s]}_mesh" if kind == "mesh" else "impostors"] = n
            return out
        lights = [int(counts[LIGHTS + k].sum()) for k in range(len(self.light_slots))] if gpu else \
            list(getattr(self, "shadow_view_counts", []))
        return {"instances": int(len(self.instances)), "instances_dropped": int(self.dropped),
                "by_species": {n: int((self.species == s).sum()) for s, n in enumerate(SPECIES)},
                "camera_batches": count("camera"), "shadow_candidates": count("shadow"),
                "reflection_batches": count("reflection"), "culled_on_gpu": gpu,
                "shadow_instances_per_view": lights,
                "draw_calls": {k: v[0] for k, v in getattr(self, "drawn", {}).items()},
                "triangles": {k: v[1] for k, v in getattr(self, "drawn", {}).items()},
                "triangles_per_plant": {m.name: int(len(m.indices) // 3) for m in self.meshes},
                "impostor_atlas": [COLUMNS * TILE, len(ATLAS_ROWS) * TILE],
                "impostor_views": COLUMNS + VIEWS * len(RAISED_SPECIES) // len(IMPOSTOR_SPECIES),
                "impostor_bake_ms": round(self.bake_ms, 1)}

    # -- pipelines and drawing ------------------------------------------------------------------

    def _group1_layout(self, ctx):
        frag = wgpu.ShaderStage.FRAGMENT
        vis = wgpu.ShaderStage.VERTEX | frag
        return ctx.pipeline("vegetation-layout", lambda: ctx.device.create_bind_group_layout(entries=[
            {"binding": 0, "visibility": vis, "buffer": {"type": "uniform"}},
            {"binding": 1, "visibility": frag, "texture": {"sample_type": "float", "view_dimension": "2d-array"}},
            {"binding": 2, "visibility": frag, "sampler": {"type": "filtering"}},
            {"binding": 3, "visibility": frag, "texture": {"sample_type": "float"}},
            {"binding": 4, "visibility": frag, "texture": {"sample_type": "float"}},
            {"binding": 5, "visibility": vis, "buffer": {"type": "read-only-storage"}},
            {"binding": 6, "visibility": vis, "buffer": {"type": "read-only-storage"}},
            {"binding": 7, "visibility": frag, "texture": {"sample_type": "float"}}]))

    def _group1(self, ctx, lists):
        # kept on self, not in ctx's cache: a rebuilt VegetationDrawable (new density) must not find
        # the old one's bind group under a recycled id(); one per list buffer (GPU lists, numpy's)
        kept = getattr(self, "_bind1", None)
        if kept is None or kept[0] is not lists:
            kept = self._bind1 = (lists, self._make_group1(ctx, lists))
        return kept[1]

    def _make_group1(self, ctx, lists):
        return ctx.device.create_bind_group(layout=self._group1_layout(ctx), entries=[
            {"binding": 0, "resource": {"buffer": self.uniform}},
            {"binding": 1, "resource": self.leaf_tex.create_view(dimension="2d-array")},
            {"binding": 2, "resource": self.sampler},
            {"binding": 3, "resource": self.atlas_albedo.create_view()},
            {"binding": 4, "resource": self.atlas_normal.create_view()},
            {"binding": 5, "resource": {"buffer": self.cull.plants}},
            {"binding": 6, "resource": {"buffer": lists}},
            {"binding": 7, "resource": self.atlas_extra.create_view()}])

    def _camera_layout(self, ctx, main: bool):
        vis = wgpu.ShaderStage.VERTEX | wgpu.ShaderStage.FRAGMENT
        entries = [{"binding": 0, "visibility": vis, "buffer": {"type": "uniform"}}]
        if main:
            entries += [{"binding": b, "visibility": wgpu.ShaderStage.FRAGMENT,
                         "texture": {"sample_type": "unfilterable-float"}} for b in (1, 2)]
        return ctx.pipeline(("vegetation-group0", main), lambda: ctx.device.create_bind_group_layout(entries=entries))

    def _pipelines(self, ctx, kind: str):
        """(mesh pipeline, impostor pipeline) for a geometry pass kind (the reflection: impostors only)."""
        from .terrain import light_view_layout

        depth_fmt = {"shadow": "depth32float", "reflection": ctx.formats.get("reflection_depth")}.get(kind, ctx.formats["depth"])
        # impostors that write the atlas's depth (the mesh's surface) or stay flat cards (cheaper:
        # a written depth turns the early depth test off)
        written = getattr(self, "impostor_depth", True) and kind != "reflection"
        key = ("vegetation-pipelines", kind, depth_fmt, written)

        def build():
            file = {"prepass": "vegetation_prepass.wgsl", "main": "vegetation_main.wgsl",
                    "shadow": "vegetation_shadow.wgsl", "reflection": "vegetation_reflection.wgsl"}[kind]
            module = compile_wgsl(ctx.device, Path(__file__).with_name(file), label=f"vegetation-{kind}")
            light = kind in ("shadow", "reflection")
            g0 = light_view_layout(ctx) if light else self._camera_layout(ctx, kind == "main")
            layout = ctx.device.create_pipeline_layout(bind_group_layouts=[g0, self._group1_layout(ctx)])
            depth = {"format": depth_fmt, "depth_write_enabled": kind != "main",
                     "depth_compare": "equal" if kind == "main" else "less"}
            if kind == "shadow":
                # leaves are thin and two-sided: a slope bias keeps them from shadowing themselves
                depth.update(depth_bias=60, depth_bias_slope_scale=2.0, depth_bias_clamp=0.0)
            targets = [] if kind == "shadow" else [{"format": "r32float" if kind == "prepass" else "rgba16float"}]
            out = []
            # the instances come from the plant buffer through the lists (foliage.wgsl instance_at)
            for vs, fs, buffers in (("vs_mesh", "fs_mesh", [MESH_LAYOUT]),
                                    ("vs_impostor", "fs_impostor_depth" if written else "fs_impostor", [])):
                if kind == "reflection" and vs == "vs_mesh":
                    out.append(None)
                    continue
                out.append(ctx.device.create_render_pipeline(
                    label=f"vegetation-{kind}-{vs[3:]}", layout=layout,
                    vertex={"module": module, "entry_point": vs, "buffers": buffers},
                    primitive={"topology": "triangle-list", "cull_mode": "none"},
                    depth_stencil=depth,
                    fragment={"module": module, "entry_point": fs, "targets": targets}))
            return tuple(out)

        return ctx.pipeline(key, build)

    def _group0(self, ctx, kind: str):
        """The camera passes' group 0, made again only when its buffer or textures changed (a resize)."""
        used = (ctx.frame_buffer,) + ((ctx.textures["ao"], ctx.textures["shadow_mask"]) if kind == "main" else ())
        kept = self._group0s.get(kind)   # by identity, holding them (an id() could come back)
        if kept is None or len(kept[0]) != len(used) or any(a is not b for a, b in zip(kept[0], used)):
            entries = [{"binding": 0, "resource": {"buffer": ctx.frame_buffer}}]
            if kind == "main":
                entries += [{"binding": 1, "resource": ctx.view("ao")}, {"binding": 2, "resource": ctx.view("shadow_mask")}]
            kept = self._group0s[kind] = (used, ctx.device.create_bind_group(
                layout=self._camera_layout(ctx, kind == "main"), entries=entries))
        return kept[1]

    def draw(self, ctx, rp, view, phase: str) -> None:
        if phase not in ("prepass", "main", "shadow", "reflection"):
            return
        kind = phase
        mesh_pipe, imp_pipe = self._pipelines(ctx, kind)
        if kind in ("shadow", "reflection"):
            group0_args = (view.group0[0], list(view.group0[1]))
        else:
            group0_args = (self._group0(ctx, kind), [])
        if self.gpu_path:
            draws = self._draw_indirect(ctx, rp, view, kind, mesh_pipe, imp_pipe, group0_args)
            tris = 0   # on the GPU: report() reads the counts back
        else:
            draws, tris = self._draw_lists(ctx, rp, view, kind, mesh_pipe, imp_pipe, group0_args)
        ctx.count(draws=draws, triangles=tris)
        d, t = self.drawn.get(ctx.current, (0, 0))
        self.drawn[ctx.current] = (d + draws, t + tris)

    def _bind(self, rp, pipe, group0_args, group1) -> None:
        rp.set_pipeline(pipe)
        rp.set_bind_group(0, *group0_args)
        rp.set_bind_group(1, group1)

    def _draw_indirect(self, ctx, rp, view, kind, mesh_pipe, imp_pipe, group0_args) -> int:
        """The GPU path: a fixed number of indirect draws whatever the plant count (empty lists
        draw nothing). Those commands depend on the view's slot and bound objects only, never on
        where the view looks (the culling writes the arguments on the GPU), so they are recorded
        once into a render bundle per (phase, dynamic offsets, slot) and replayed by one call:
        ~10 commands a view, a frame's 8 or so views, still camera or moving. A light view's
        slot follows the cascades' cull order, so every slot a light view may get is recorded at
        once: a later frame's new slot finds its bundle (nothing is created after the first)."""
        slot = {"prepass": CAMERA, "main": CAMERA, "reflection": REFLECTION}.get(kind)
        if kind == "shadow":
            vp = view.view_proj
            slot = self.light_slots.get(np.asarray(vp, np.float64).tobytes(), CASTERS) if vp is not None else CASTERS
        group1 = self._group1(ctx, self.cull.lists)
        runs = self._record_runs(kind) if mesh_pipe is not None else []
        key = (kind, tuple(group0_args[1]))
        objs = (mesh_pipe, imp_pipe, group0_args[0], group1, self.cull.args, self.vertices, self.indices,
                ctx.formats["depth"], ctx.formats.get("reflection_depth"))
        kept = self._bundles.get(key)
        if kept is None or len(kept[0]) != len(objs) or any(a is not b for a, b in zip(kept[0], objs)):
            slots = (CASTERS, *range(LIGHTS, LIGHTS + LIGHT_SLOTS)) if kind == "shadow" else (slot,)
            kept = self._bundles[key] = (objs, {s: self._record(ctx, kind, s, runs, mesh_pipe, imp_pipe,
                                                                group0_args, group1) for s in slots})
        rp.execute_bundles([kept[1][slot]])
        return sum(count for _, count in runs) + 1

    def _record(self, ctx, kind, slot, runs, mesh_pipe, imp_pipe, group0_args, group1):
        """One view's commands as a render bundle, for the attachments of its phase's passes."""
        color = {"prepass": ["r32float"], "main": ["rgba16float"], "shadow": [], "reflection": ["rgba16float"]}[kind]
        depth = {"shadow": "depth32float", "reflection": ctx.formats.get("reflection_depth")}.get(kind, ctx.formats["depth"])
        read_only = kind == "main"   # the main pass's depth and stencil are read-only (EQUAL test)
        be = ctx.device.create_render_bundle_encoder(label=f"vegetation-{kind}-{slot}", color_formats=color,
                                                     depth_stencil_format=depth, depth_read_only=read_only,
                                                     stencil_read_only=read_only)
        offset = slot * SLOT_BYTES
        if mesh_pipe is not None:
            self._bind(be, mesh_pipe, group0_args, group1)
            be.set_vertex_buffer(0, self.vertices)
            be.set_index_buffer(self.indices, wgpu.IndexFormat.uint32)
            # each species' record; in a light view not grass's (it casts no shadow: its record is
            # empty, and lavapipe leaks host memory on every empty indirect draw). A bundle has no
            # multi-draw: one indirect draw a record, the same draws.
            for first, count in runs:
                for r in range(first, first + count):
                    be.draw_indexed_indirect(self.cull.args, offset + r * RECORD_BYTES)
        self._bind(be, imp_pipe, group0_args, group1)
        be.draw_indirect(self.cull.args, offset + (RECORDS - 1) * RECORD_BYTES)
        return be.finish(label=f"vegetation-{kind}-{slot}")

    @staticmethod
    def _record_runs(kind: str) -> list[tuple[int, int]]:
        """(first record, count) runs of the species drawn in a view kind: all of them, or in a
        light view all but grass."""
        drawn = [s for s, name in enumerate(SPECIES) if kind != "shadow" or name != "grass"]
        runs: list[list[int]] = []
        for s in drawn:
            if runs and runs[-1][0] + runs[-1][1] == s:
                runs[-1][1] += 1
            else:
                runs.append([s, 1])
        return [tuple(r) for r in runs]

    def _draw_lists(self, ctx, rp, view, kind, mesh_pipe, imp_pipe, group0_args) -> tuple[int, int]:
        """The numpy path: the reference's lists, drawn directly."""
        batches = self.batches["reflection" if kind == "reflection" else "camera"]
        if kind == "shadow":
            batches = self.batches["shadow"]
            if view.view_proj is not None:   # the light's view-projection given: cull to it
                batches = self.shadow_batches(view.view_proj)
        group1 = self._group1(ctx, self.list_buf)
        draws = tris = 0
        for batch_kind, s, first, count in batches:
            if batch_kind == "mesh":
                self._bind(rp, mesh_pipe, group0_args, group1)
                rp.set_vertex_buffer(0, self.vertices)
                rp.set_index_buffer(self.indices, wgpu.IndexFormat.uint32)
                f, n, base = self.ranges[s]
                rp.draw_indexed(n, count, f, base, first)
                tris += n // 3 * count
            else:
                self._bind(rp, imp_pipe, group0_args, group1)
                rp.draw(6, count, 0, first)
                tris += 2 * count
            draws += 1
        return draws, tris


def vegetation_for(ctx, params: dict, kept: VegetationDrawable | None) -> VegetationDrawable:
    """The island's vegetation at the density the params ask for: `kept` if it is of this seed,
    density, terrain and per-species scale, else built anew."""
    density, _, _ = preset(params)
    seed = ctx.inputs.settings.seed if ctx.inputs.settings is not None else ctx.inputs.scene.terrain.seed
    spec = getattr(ctx.inputs.scene, "spec", None)
    species = spec.vegetation_scale() if spec is not None else None   # a scene file's density per species
    v = kept
    if (v is None or v.seed != seed or v.density != density or v.terrain is not ctx.inputs.scene.terrain
            or v.species_scale != species):
        v = VegetationDrawable(ctx.device, ctx.inputs.scene.terrain, seed, density, species)
    return v
