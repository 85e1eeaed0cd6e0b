"""Vegetation as a drawable: plant meshes, leaf textures, the impostor atlas and the per-frame
instance batches the geometry passes draw.

Batching (the report: near vegetation in small detailed batches, far vegetation as screen-aligned
quads in huge batches): every frame the CPU (numpy, no per-instance Python) splits the instances
by distance into, per species, one instanced mesh draw for the near ones and, for all species
together, one instanced impostor draw for the far ones; the sun's shadow maps get their own
(not camera-culled) lists. A pass therefore issues at most 5 draws for vegetation whatever the
instance count. Near and far overlap over a band around each species' switch distance, where
the two cross-fade by complementary dithering (foliage.wgsl).

The impostor atlas is rendered at start-up from the real meshes: VIEWS directions around each
species (our choice: 8, the technique does not give the count), albedo x baked AO with coverage,
and the visible side's normal with translucency, so impostors are lit like the meshes.

The vegetation pass (passes/vegetation) prepares the frame's batches before any geometry pass
runs; those then call `draw(ctx, rp, view, phase)` (draw/__init__.py) in the phases "prepass",
"main" and "shadow" (the sun's cascades); other phases draw no vegetation.
"""

from __future__ import annotations

import numpy as np
import wgpu

from ..scene import vegetation as veg_cpu
from ..scene.vegetation import INSTANCE_DTYPE, SPECIES, VERTEX_DTYPE
from pathlib import Path

from ..gpu.textures import read_texture
from ..gpu.wgsl import compile_wgsl

HERE = __file__
VIEWS = 8            # impostor views per species around it (the atlas has one more: from above)
COLUMNS = VIEWS + 1  # atlas tiles per species row: the side views, then the top view
TILE = 128           # atlas texels per view
IMPOSTOR_MARGIN = 1.05
SHADOW_RANGE_M = 500.0  # the sun cascades reach ~486 m (passes/sun_shadows)
SHADOW_VIEWS = 5     # light views per frame the shadow instance buffer has room for (sun cascades)
FAR_M = {"palm": 1800.0, "bush": 450.0, "fern": 260.0, "tree": 1800.0}   # impostors fade out beyond (our choice)
SWITCH_RATIO = {"palm": 1.0, "bush": 0.55, "fern": 0.45, "tree": 1.0}   # of the switch distance
BEND = {"palm": 0.12, "bush": 0.25, "fern": 0.35, "grass": 0.6, "tree": 0.06}  # main bending per plant height
IMPOSTOR_SPECIES = ("palm", "bush", "fern", "tree")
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
INSTANCE_LAYOUT = {
    "array_stride": INSTANCE_DTYPE.itemsize, "step_mode": "instance",
    "attributes": [{"format": "float32x4", "offset": 0, "shader_location": 4},
                   {"format": "float32x4", "offset": 16, "shader_location": 5}],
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


def _in_planes(centre: np.ndarray, radius: np.ndarray, planes: np.ndarray) -> np.ndarray:
    """Spheres inside (or cutting) every plane. Plane by plane: a (N, 3) @ (3, 6) matmul goes
    through BLAS threads that fight lavapipe's for the cores (50 ms for 55k spheres, here ~1 ms)."""
    keep = np.ones(len(centre), bool)
    for a, b, c, w in planes:
        keep &= centre[:, 0] * a + centre[:, 1] * b + centre[:, 2] * c + w >= -radius
    return keep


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
        self.species = self.instances["yaw_phase"][:, 2].astype(np.int64)
        self.pos = self.instances["pos_scale"][:, :3].astype(np.float64)
        self.scale = self.instances["pos_scale"][:, 3].astype(np.float64)
        self.uniform = device.create_buffer(label="vegetation-uniform", size=UNIFORM_FLOATS * 4,
                                            usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST)
        self.instance_buf = None
        self.bake_ms = 0.0
        self._bake_impostors()
        self.batches = {"camera": [], "shadow": []}

    # -- impostor atlas -------------------------------------------------------------------------

    def extents(self, name: str) -> tuple[float, float]:
        m = self.meshes[SPECIES.index(name)]
        return m.radius * IMPOSTOR_MARGIN, m.height * IMPOSTOR_MARGIN

    def _bake_impostors(self) -> None:
        import time

        t0 = time.perf_counter()
        dev = self.device
        rows = len(IMPOSTOR_SPECIES)
        w, h = COLUMNS * TILE, rows * TILE
        usage = wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.COPY_SRC
        albedo = dev.create_texture(size=(w, h, 1), format="rgba8unorm", usage=usage)
        normal = dev.create_texture(size=(w, h, 1), format="rgba8unorm", usage=usage)
        depth = dev.create_texture(size=(w, h, 1), format="depth32float", usage=wgpu.TextureUsage.RENDER_ATTACHMENT)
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
                      "targets": [{"format": "rgba8unorm"}, {"format": "rgba8unorm"}]})
        slots = np.zeros((rows * COLUMNS, 64), np.float32)
        for r, name in enumerate(IMPOSTOR_SPECIES):
            rx, hz = self.extents(name)
            for k in range(VIEWS):
                a = 2 * np.pi * k / VIEWS
                slots[r * COLUMNS + k, :8] = (np.cos(a), np.sin(a), 0, 0, rx, hz, 0, 0)
            slots[r * COLUMNS + VIEWS, :8] = (0, 0, 1, 0, rx, hz, 0, 0)   # from above: dir z = 1
        ubuf = dev.create_buffer_with_data(data=slots.tobytes(), usage=wgpu.BufferUsage.UNIFORM)
        bind = dev.create_bind_group(layout=layout, entries=[
            {"binding": 0, "resource": {"buffer": ubuf, "offset": 0, "size": 32}},
            {"binding": 1, "resource": self.leaf_tex.create_view(dimension="2d-array")},
            {"binding": 2, "resource": self.sampler}])
        enc = dev.create_command_encoder()
        rp = enc.begin_render_pass(
            color_attachments=[{"view": t.create_view(), "clear_value": (0, 0, 0, 0), "load_op": "clear",
                                "store_op": "store"} for t in (albedo, normal)],
            depth_stencil_attachment={"view": depth.create_view(), "depth_clear_value": 1.0,
                                      "depth_load_op": "clear", "depth_store_op": "store"})
        rp.set_pipeline(pipe)
        rp.set_vertex_buffer(0, self.vertices)
        rp.set_index_buffer(self.indices, wgpu.IndexFormat.uint32)
        for r, name in enumerate(IMPOSTOR_SPECIES):
            first, count, base = self.ranges[SPECIES.index(name)]
            for k in range(COLUMNS):
                rp.set_viewport(k * TILE, r * TILE, TILE, TILE, 0.0, 1.0)
                rp.set_bind_group(0, bind, [(r * COLUMNS + k) * 256])
                rp.draw_indexed(count, 1, first, base, 0)
        rp.end()
        dev.queue.submit([enc.finish()])
        a, n = read_texture(dev, albedo), read_texture(dev, normal)
        for t in (albedo, normal, depth):
            t.destroy()
        self.atlas_images = (a, n)   # kept for tests and captures
        levels = 6
        self.atlas_albedo = _texture_with_mips(dev, veg_cpu.mip_chain(a, levels), "impostor-albedo")
        self.atlas_normal = _texture_with_mips(dev, _weighted_mips(n, a[..., 3], levels), "impostor-normal")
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
            u[8 + 4 * (ns + s):12 + 4 * (ns + s)] = (BEND[name] / m.height, float(name != "grass"), float(imp), row)
        u[-4:] = (VIEWS, len(IMPOSTOR_SPECIES), COLUMNS, 0)
        return u.tobytes()

    def prepare(self, ctx, params: dict) -> None:
        """Choose this frame's batches (numpy over all instances) and upload them."""
        _, switch_m, grass_m = preset(params)
        band = float(params["fade_band_m"])
        cam = ctx.inputs.camera
        d = np.linalg.norm(self.pos - np.asarray(cam.eye, np.float64), axis=1)
        heights = np.array([m.height for m in self.meshes])[self.species] * self.scale
        radii = np.maximum(np.array([m.radius for m in self.meshes])[self.species] * self.scale, heights * 0.5)
        centre = self.pos.copy()
        centre[:, 2] += heights * 0.5
        planes = cam.frustum_planes()
        visible = _in_planes(centre, radii, planes)
        # shadow casters: the plant and its shadow on the ground must reach into the view (a sphere
        # around both, the shadow heights / tan(sun elevation) long, capped for a low sun)
        sun = np.asarray(ctx.inputs.scene.sun.direction(), np.float64)
        length = heights / max(sun[2], 0.15)
        flat = -sun[:2] / max(np.linalg.norm(sun[:2]), 1e-6)
        mid = centre.copy()
        mid[:, :2] += flat * (0.5 * length[:, None])
        mid[:, 2] -= heights * 0.5
        casts = _in_planes(mid, radii + 0.5 * length, planes)
        parts, batches, first = [], {"camera": [], "shadow": []}, 0

        def add(set_name, kind, species, mask, sort=False):
            nonlocal first
            idx = np.flatnonzero(mask)
            if set_name == "shadow":   # culled again per cascade at draw time (draw_shadow)
                if len(idx):
                    self.shadow_sets.append((kind, species, idx, sphere[0][idx], sphere[1][idx]))
            if sort and len(idx):
                idx = idx[np.argsort(d[idx], kind="stable")]   # near to far: early depth rejects more
            if len(idx):
                parts.append(self.instances[idx])
                batches[set_name].append((kind, species, first, len(idx)))
                first += len(idx)

        self.shadow_sets, self.shadow_cursor, self.shadow_view_counts = [], 0, []
        sphere = (centre, radii)
        for shadow in (False, True):
            set_name = "shadow" if shadow else "camera"
            reach = SHADOW_RANGE_M if shadow else np.inf
            cull = casts if shadow else visible
            far_mask = np.zeros_like(visible)
            for s, name in enumerate(SPECIES):
                mine = self.species == s
                if name in IMPOSTOR_SPECIES:
                    sw = switch_m * SWITCH_RATIO[name]
                    near = mine & (d < min(sw + band, reach))
                    far_mask |= mine & (d > sw - band) & (d < min(FAR_M[name], reach))
                else:
                    near = mine & (d < grass_m) & (not shadow)   # grass casts no shadow (cheap, hardly visible)
                add(set_name, "mesh", s, near & cull, sort=not shadow)
            add(set_name, "impostor", -1, far_mask & cull)
        data = np.concatenate(parts) if parts else np.zeros(1, INSTANCE_DTYPE)
        self.instance_buf = self._fit_buffer(self.instance_buf, data.nbytes, "vegetation-instances")
        self.device.queue.write_buffer(self.instance_buf, 0, data.tobytes())
        shadow_bytes = sum(len(x[2]) for x in self.shadow_sets) * INSTANCE_DTYPE.itemsize * SHADOW_VIEWS
        self.shadow_buf = self._fit_buffer(getattr(self, "shadow_buf", None), shadow_bytes, "vegetation-shadow-instances")
        self.device.queue.write_buffer(self.uniform, 0, self.pack_uniform(params, switch_m, grass_m))
        self.batches = batches
        self.drawn = {}          # pass -> (vegetation draw calls, triangles) this frame

    def _fit_buffer(self, buf, nbytes: int, label: str):
        if buf is not None and buf.size >= nbytes:
            return buf
        if buf is not None:
            buf.destroy()
        return self.device.create_buffer(label=label, size=max(int(nbytes * 1.25) // 32 * 32 + 32, 1 << 16),
                                         usage=wgpu.BufferUsage.VERTEX | wgpu.BufferUsage.COPY_DST)

    def shadow_batches(self, view_proj) -> list:
        """The shadow candidates inside one light view, written to their own part of the shadow
        instance buffer (queue writes land before the frame's submit; each view has its own range)."""
        from ..scene.light_space import frustum_planes

        planes = frustum_planes(np.asarray(view_proj, np.float64))
        out, parts, first = [], [], self.shadow_cursor
        for kind, s, idx, centre, radius in self.shadow_sets:
            keep = idx[_in_planes(centre, radius, planes)]
            if len(keep):
                parts.append(self.instances[keep])
                out.append((kind, s, first, len(keep)))
                first += len(keep)
        self.shadow_view_counts.append(first - self.shadow_cursor)
        if parts:
            data = np.concatenate(parts)
            if first * INSTANCE_DTYPE.itemsize <= self.shadow_buf.size:
                self.device.queue.write_buffer(self.shadow_buf, self.shadow_cursor * INSTANCE_DTYPE.itemsize,
                                               data.tobytes())
                self.shadow_cursor = first
            else:   # more light views than planned for: draw this one uncull'd from the frame list
                return self.batches["shadow"]
        return out

    def report(self) -> dict:
        def count(set_name):
            out = {}
            for kind, s, _, n in self.batches[set_name]:
                out[f"{SPECIES[s]}_mesh" if kind == "mesh" else "impostors"] = n
            return out
        return {"instances": int(len(self.instances)),
                "by_species": {n: int((self.species == s).sum()) for s, n in enumerate(SPECIES)},
                "camera_batches": count("camera"), "shadow_candidates": count("shadow"),
                "shadow_instances_per_view": list(getattr(self, "shadow_view_counts", [])),
                "draw_calls": {k: v[0] for k, v in getattr(self, "drawn", {}).items()},
                "triangles": {k: v[1] for k, v in getattr(self, "drawn", {}).items()},
                "triangles_per_plant": {m.name: int(len(m.indices) // 3) for m in self.meshes},
                "impostor_atlas": [COLUMNS * TILE, len(IMPOSTOR_SPECIES) * TILE], "impostor_views": COLUMNS,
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
            {"binding": 4, "visibility": frag, "texture": {"sample_type": "float"}}]))

    def _group1(self, ctx):
        # kept on self, not in ctx's cache: a rebuilt VegetationDrawable (new density) must not find
        # the old one's bind group under a recycled id()
        if getattr(self, "_bind1", None) is None:
            self._bind1 = self._make_group1(ctx)
        return self._bind1

    def _make_group1(self, ctx):
        return ctx.device.create_bind_group(layout=self._group1_layout(ctx), entries=[
            {"binding": 0, "resource": {"buffer": self.uniform}},
            {"binding": 1, "resource": self.leaf_tex.create_view(dimension="2d-array")},
            {"binding": 2, "resource": self.sampler},
            {"binding": 3, "resource": self.atlas_albedo.create_view()},
            {"binding": 4, "resource": self.atlas_normal.create_view()}])

    def _camera_layout(self, ctx, main: bool):
        vis = wgpu.ShaderStage.VERTEX | wgpu.ShaderStage.FRAGMENT
        entries = [{"binding": 0, "visibility": vis, "buffer": {"type": "uniform"}}]
        if main:
            entries += [{"binding": b, "visibility": wgpu.ShaderStage.FRAGMENT,
                         "texture": {"sample_type": "unfilterable-float"}} for b in (1, 2)]
        return ctx.pipeline(("vegetation-group0", main), lambda: ctx.device.create_bind_group_layout(entries=entries))

    def _pipelines(self, ctx, kind: str):
        """(mesh pipeline, impostor pipeline) for a geometry pass kind."""
        from .terrain import light_view_layout

        depth_fmt = "depth32float" if kind == "shadow" else ctx.formats["depth"]
        key = ("vegetation-pipelines", kind, depth_fmt)

        def build():
            file = {"prepass": "vegetation_prepass.wgsl", "main": "vegetation_main.wgsl",
                    "shadow": "vegetation_shadow.wgsl"}[kind]
            module = compile_wgsl(ctx.device, Path(__file__).with_name(file), label=f"vegetation-{kind}")
            g0 = light_view_layout(ctx) if kind == "shadow" else self._camera_layout(ctx, kind == "main")
            layout = ctx.device.create_pipeline_layout(bind_group_layouts=[g0, self._group1_layout(ctx)])
            depth = {"format": depth_fmt, "depth_write_enabled": kind != "main",
                     "depth_compare": "equal" if kind == "main" else "less"}
            if kind == "shadow":
                # leaves are thin and two-sided: a slope bias keeps them from shadowing themselves
                depth.update(depth_bias=60, depth_bias_slope_scale=2.0, depth_bias_clamp=0.0)
            targets = [] if kind == "shadow" else [{"format": "rgba16float" if kind == "main" else "r32float"}]
            out = []
            for vs, fs, buffers in (("vs_mesh", "fs_mesh", [MESH_LAYOUT, INSTANCE_LAYOUT]),
                                    ("vs_impostor", "fs_impostor", [INSTANCE_LAYOUT])):
                if vs == "vs_impostor":
                    buffers = [dict(INSTANCE_LAYOUT)]
                out.append(ctx.device.create_render_pipeline(
                    label=f"vegetation-{kind}-{vs[3:]}", layout=layout,
                    vertex={"module": module, "entry_point": vs, "buffers": buffers},
                    primitive={"topology": "triangle-list", "cull_mode": "none"},
                    depth_stencil=depth,
                    fragment={"module": module, "entry_point": fs, "targets": targets}))
            return tuple(out)

        return ctx.pipeline(key, build)

    def draw(self, ctx, rp, view, phase: str) -> None:
        if phase not in ("prepass", "main", "shadow"):
            return
        kind = phase
        mesh_pipe, imp_pipe = self._pipelines(ctx, kind)
        if kind == "shadow":
            group0_args = (view.group0[0], list(view.group0[1]))
        else:
            entries = [{"binding": 0, "resource": {"buffer": ctx.frame_buffer}}]
            if kind == "main":
                entries += [{"binding": 1, "resource": ctx.view("ao")}, {"binding": 2, "resource": ctx.view("shadow_mask")}]
            group0_args = (ctx.device.create_bind_group(layout=self._camera_layout(ctx, kind == "main"), entries=entries), [])
        group1 = self._group1(ctx)
        draws = tris = 0
        batches, inst_buf = self.batches["camera"], self.instance_buf
        if kind == "shadow":
            batches = self.batches["shadow"]
            if view.view_proj is not None:   # the light's view-projection given: cull to it
                batches = self.shadow_batches(view.view_proj)
                if batches is not self.batches["shadow"]:
                    inst_buf = self.shadow_buf
        for batch_kind, s, first, count in batches:
            if batch_kind == "mesh":
                rp.set_pipeline(mesh_pipe)
                rp.set_bind_group(0, *group0_args)
                rp.set_bind_group(1, group1)
                rp.set_vertex_buffer(0, self.vertices)
                rp.set_vertex_buffer(1, inst_buf)
                rp.set_index_buffer(self.indices, wgpu.IndexFormat.uint32)
                f, n, base = self.ranges[s]
                rp.draw_indexed(n, count, f, base, first)
                tris += n // 3 * count
            else:
                rp.set_pipeline(imp_pipe)
                rp.set_bind_group(0, *group0_args)
                rp.set_bind_group(1, group1)
                rp.set_vertex_buffer(0, inst_buf)
                rp.draw(6, count, 0, first)
                tris += 2 * count
            draws += 1
        ctx.count(draws=draws, triangles=tris)
        d, t = self.drawn.get(ctx.current, (0, 0))
        self.drawn[ctx.current] = (d + draws, t + tris)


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
