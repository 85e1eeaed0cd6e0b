"""The objects as a drawable: one vertex and one index buffer for every mesh (the placed kinds
and the --clutter boulders), every object's model matrix and tint in one storage buffer uploaded
once, the material texture arrays (BC on GPUs, decoded rgba8 on the software adapter) and the
Cook-Torrance lookup textures.

`ObjectsDrawable.draw(ctx, rp, view, phase)` (draw/__init__.py) sets its own pipeline (the pass
re-sets nothing afterwards, so it comes last), culls every object's bounding sphere against the
view in numpy, writes the survivors' draw records (consecutive objects of one mesh merged into
one instanced draw; `first_instance` picks their rows of the storage buffer) into the pass's slot
of an indirect buffer, and issues ONE multi-draw-indirect: Python's cost per pass does not grow
with the number of objects beyond the vectorised cull. Phases:
- "prepass": depth + linear depth (zprepass), "main": materials (main pass, depth EQUAL),
- "shadow": depth from a sun cascade, "point_shadow": distance / radius into a cube face,
- "reflection": the mirrored camera (passes/reflection).
Light views bring their group 0 (Frame + LightView at a dynamic offset) and view-projection.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import wgpu

from ..scene import brdf
from ..scene.lights import pack_lights
from ..scene.clutter import Clutter
from ..scene.objects import OBJECT_VERTEX, Placement
from ..scene.textures import MATERIALS, METAL, add_albedo_layers, build_textures, upload
from .indirect import IndirectSlots, view_key
from .terrain import light_view_layout

OBJECT_VERTEX_LAYOUT = {
    "array_stride": OBJECT_VERTEX.itemsize,
    "step_mode": "vertex",
    "attributes": [
        {"format": "float32x3", "offset": OBJECT_VERTEX.fields["position"][1], "shader_location": 0},
        {"format": "float32x3", "offset": OBJECT_VERTEX.fields["normal"][1], "shader_location": 1},
        {"format": "float32x4", "offset": OBJECT_VERTEX.fields["tangent"][1], "shader_location": 2},
        {"format": "float32x2", "offset": OBJECT_VERTEX.fields["uv"][1], "shader_location": 3},
        {"format": "float32", "offset": OBJECT_VERTEX.fields["material"][1], "shader_location": 4},
    ],
}
INSTANCE_FLOATS = 24   # mat4 + tint + emissive (rgb, w: 1 = unlit; shaders/objects_geometry.wgsl)


def material_defines(instance_group: int, instance_binding: int) -> dict:
    return {"INSTANCE_GROUP": str(instance_group), "INSTANCE_BINDING": str(instance_binding),
            "MATERIAL_COUNT": str(len(MATERIALS)),
            "METAL_FLAGS": ", ".join("1.0" if m in METAL else "0.0" for m in MATERIALS)}


@dataclass
class MaterialTextures:
    albedo: object
    specular: object
    normal: object
    sprite: object
    d_lut: object
    f_lut: object
    sampler: object
    lut_sampler: object
    compressed: bool
    stats: dict = field(default_factory=dict)


def material_textures(gpu, albedo_layers=()) -> MaterialTextures:
    """Encode (cached per process) and upload: BC blocks where the adapter has BC and is a real
    GPU, else the decoded texels (lavapipe samples BC 3.6-4.5x slower than rgba8). albedo_layers:
    the scene's extra albedo images (glTF base-colour textures) after the materials' layers."""
    device = gpu.device
    ts = build_textures()
    use_bc = gpu.has("texture-compression-bc") and not gpu.is_software
    t0 = time.perf_counter()
    encoded = dict(ts.textures, albedo=add_albedo_layers(ts.textures["albedo"], list(albedo_layers)))
    tex = {k: upload(device, v, use_bc, f"objects-{k}") for k, v in encoded.items()}
    d, f = brdf.upload_luts(device)
    sampler = device.create_sampler(label="objects-material", address_mode_u="repeat", address_mode_v="repeat",
                                    mag_filter="linear", min_filter="linear", mipmap_filter="linear",
                                    max_anisotropy=4)
    lut_sampler = device.create_sampler(label="objects-lut", mag_filter="linear", min_filter="linear")
    stats = {"compressed_upload": use_bc, "generate_ms": ts.generate_ms, "encode_ms": ts.encode_ms,
             "upload_ms": (time.perf_counter() - t0) * 1e3, **ts.memory()}
    return MaterialTextures(tex["albedo"], tex["specular"], tex["normal"], tex["sprite"], d, f, sampler,
                            lut_sampler, use_bc, stats)


def material_layout(ctx):
    """The layout of material_entries (group 2 of objects_shading.wgsl), for pipelines with
    explicit layouts (the weapon)."""
    f = wgpu.ShaderStage.FRAGMENT
    arr = {"sample_type": "float", "view_dimension": "2d-array"}
    return ctx.pipeline("objects-material-layout", lambda: ctx.device.create_bind_group_layout(entries=[
        {"binding": 1, "visibility": f, "texture": arr}, {"binding": 2, "visibility": f, "texture": arr},
        {"binding": 3, "visibility": f, "texture": arr}, {"binding": 4, "visibility": f, "sampler": {"type": "filtering"}},
        {"binding": 5, "visibility": f, "texture": {"sample_type": "float"}},
        {"binding": 6, "visibility": f, "texture": {"sample_type": "float"}},
        {"binding": 7, "visibility": f, "sampler": {"type": "filtering"}}]))


def material_entries(mt: MaterialTextures) -> list:
    """Group 2 bindings 1-7 of objects_shading.wgsl."""
    arr = {"dimension": "2d-array"}
    return [{"binding": 1, "resource": mt.albedo.create_view(**arr)},
            {"binding": 2, "resource": mt.specular.create_view(**arr)},
            {"binding": 3, "resource": mt.normal.create_view(**arr)},
            {"binding": 4, "resource": mt.sampler},
            {"binding": 5, "resource": mt.d_lut.create_view()},
            {"binding": 6, "resource": mt.f_lut.create_view()},
            {"binding": 7, "resource": mt.lut_sampler}]


def instance_data(placement: Placement, clutter: Clutter | None = None, index_base: int = 0,
                  vertex_base: int = 0) -> DrawTable:
    """Every placed object as one storage-buffer row (model column-major, tint) and one indexed
    draw record of its own, with its world bounding sphere for culling. The clutter's objects
    follow the placement's, their vertices from `vertex_base` and their shared index template
    from `index_base` in the merged buffers."""
    mats, tints, recs, local_r, glow = [], [], [], [], []
    meshes = placement.meshes
    for kind, m in placement.instances.items():
        if not len(m):
            continue
        fi, ic, bv = meshes.kinds[kind]
        used = np.unique(meshes.indices[fi:fi + ic]) + bv
        mats.append(m)
        tints.append(placement.tints[kind])
        glow.append(getattr(placement, "emissive", {}).get(kind, np.zeros((len(m), 4), np.float32)))
        recs.append(np.tile(np.array([ic, 1, fi, bv], np.int64), (len(m), 1)))
        local_r.append(np.full(len(m), np.linalg.norm(meshes.vertices["position"][used], axis=1).max()))
    if clutter is not None and clutter.count:
        mats.append(clutter.matrices)
        tints.append(clutter.tints)
        glow.append(np.zeros((clutter.count, 4), np.float32))
        bv = vertex_base + clutter.vertex_count * np.arange(clutter.count)
        recs.append(np.column_stack([np.full(clutter.count, len(clutter.indices)), np.ones(clutter.count),
                                     np.full(clutter.count, index_base), bv]))
        local_r.append(clutter.radii)
    if not mats:   # a scene without objects still binds one (unused) row: storage buffers cannot be empty
        return DrawTable(np.zeros((1, INSTANCE_FLOATS), np.float32), np.zeros((0, 5), np.uint32), np.zeros((0, 4)))
    mats = np.concatenate(mats).astype(np.float32)
    n = len(mats)
    rows = np.zeros((n, INSTANCE_FLOATS), np.float32)
    rows[:, :16] = mats.transpose(0, 2, 1).reshape(n, 16)   # WGSL mat4x4f is column-major
    rows[:, 16:20] = np.concatenate(tints)
    rows[:, 20:24] = np.concatenate(glow)
    rec = np.concatenate(recs)
    records = np.column_stack([rec, np.arange(n)]).astype(np.uint32)   # first_instance = the object's row
    scale = np.linalg.norm(mats[:, :3, :3], axis=1).max(axis=1)       # the largest column: max axis scale
    spheres = np.column_stack([mats[:, :3, 3], np.concatenate(local_r) * scale]).astype(np.float64)
    return DrawTable(rows, records, spheres)


@dataclass
class DrawTable:
    """Per object: its row of the instance buffer, its draw record (index_count, instance_count,
    first_index, base_vertex, first_instance: the layout of an indexed indirect draw) and its
    world bounding sphere (x, y, z, r)."""
    rows: np.ndarray
    records: np.ndarray
    spheres: np.ndarray

    def __post_init__(self):
        # Planes x centres as a (6, N) product: about 35 us for 2000 objects (row-major (N, 3) @
        # (3, 6) and an axis-1 reduction take 4x longer).
        self._centres = np.ascontiguousarray(self.spheres[:, :3].T)
        self._radii = np.ascontiguousarray(self.spheres[:, 3])
        self._seen: dict = {}   # (planes, among) bytes -> records: the views of a still camera and sun

    def near(self, centre, radius: float) -> np.ndarray:
        """Indices of the objects whose spheres touch a sphere: a lamp's reach, culled once for
        its six cube faces."""
        d = np.linalg.norm(self._centres.T - np.asarray(centre, np.float64), axis=1)
        return np.flatnonzero(d <= radius + self._radii)

    def visible(self, planes: np.ndarray, among: np.ndarray | None = None) -> np.ndarray:
        """The draw records of the objects (of `among`, indices in order, if given) whose spheres
        touch the frustum (planes: (6, 4), inside >= 0), with runs of consecutive rows of one mesh
        merged into one instanced draw. Views seen lately (the same planes) get their last answer."""
        key = (planes.tobytes(), None if among is None else among.tobytes())
        out = self._seen.get(key)
        if out is None:
            if len(self._seen) >= 64:   # about a frame's views; a moving camera starts over
                self._seen.clear()
            out = self._seen[key] = self._visible(planes, among)
        return out

    def _visible(self, planes: np.ndarray, among: np.ndarray | None) -> np.ndarray:
        centres, radii, records = ((self._centres, self._radii, self.records) if among is None else
                                   (self._centres[:, among], self._radii[among], self.records[among]))
        d = planes[:, :3] @ centres
        d += planes[:, 3:4]
        d += radii
        rec = records[(d >= 0).all(axis=0)]
        if len(rec) < 2:
            return rec
        # A run continues while the mesh (first_index, base_vertex) stays and the rows follow on.
        same = (rec[1:, 2] == rec[:-1, 2]) & (rec[1:, 3] == rec[:-1, 3]) & (rec[1:, 4] == rec[:-1, 4] + 1)
        start = np.flatnonzero(np.concatenate([[True], ~same]))
        out = rec[start].copy()
        out[:, 1] = np.diff(np.append(start, len(rec)))
        return out


class ObjectsDrawable:
    """The placed objects (and the clutter, if any) in merged buffers. Each geometry pass culls the
    objects against its own view in numpy and draws the survivors with ONE multi-draw-indirect
    call: Python's cost per pass is a cull, a small upload into that pass's slot of the indirect
    buffer and one call, whatever the number of objects."""

    def __init__(self, gpu, placement: Placement, clutter: Clutter | None = None):
        device = gpu.device
        self.placement = placement
        self.clutter = clutter
        m = placement.meshes
        vertices, indices = m.vertices, m.indices
        if clutter is not None and clutter.count:
            vertices = np.concatenate([vertices, clutter.vertices])
            indices = np.concatenate([indices, clutter.indices])
        self.table = instance_data(placement, clutter, len(m.indices), len(m.vertices))
        self.vertices = device.create_buffer_with_data(label="objects-vertices", data=vertices.tobytes(),
                                                       usage=wgpu.BufferUsage.VERTEX)
        self.indices = device.create_buffer_with_data(label="objects-indices", data=indices.tobytes(),
                                                      usage=wgpu.BufferUsage.INDEX)
        self.instances = device.create_buffer_with_data(label="objects-instances", data=self.table.rows.tobytes(),
                                                        usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_DST)
        self.materials = material_textures(gpu, placement.albedo_layers)
        self.lights = device.create_buffer(label="objects-point-lights", size=len(pack_lights([])),
                                           usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST)
        self._binds: dict = {}
        self.indirect_first_instance = gpu.has("indirect-first-instance")
        self._near = (None, None)     # (light sphere, object indices within it)
        self._sums: dict = {}         # id(records) -> (records, triangles, instances)
        self._lights_written = None   # the lamps' uniform bytes last uploaded
        self._indirect = IndirectSlots(device, "objects-indirect", len(self.table.records))
        self.encode_ms: dict[str, float] = {}   # Python time in draw() per pass, since the last reset
        self.drawn: dict[str, tuple] = {}       # per pass: (draws, objects, triangles), since the last reset

    @property
    def count(self) -> int:
        return len(self.table.records)

    # ------------------------------------------------------------ pipelines (cached in ctx)
    def _module(self, ctx, name: str, group: int, binding: int):
        return ctx.shader(__file__, name, defines=material_defines(group, binding))

    # Modules are compiled inside the factories: a cached pipeline costs one dict lookup per draw.
    def _camera_pipeline(self, ctx, kind: str):
        depth_fmt = ctx.formats["depth"]

        def create():
            if kind == "prepass":
                module = self._module(ctx, "objects_prepass.wgsl", 0, 1)
                target, write, compare = "r32float", True, "less"
            else:
                module = self._module(ctx, "objects_main.wgsl", 2, 0)
                target, write, compare = "rgba16float", False, "equal"
            return ctx.device.create_render_pipeline(
                label=f"objects-{kind}", layout="auto",
                vertex={"module": module, "entry_point": "vs_main", "buffers": [OBJECT_VERTEX_LAYOUT]},
                primitive={"topology": "triangle-list", "cull_mode": "back", "front_face": "ccw"},
                depth_stencil={"format": depth_fmt, "depth_write_enabled": write, "depth_compare": compare},
                fragment={"module": module, "entry_point": "fs_main", "targets": [{"format": target}]})
        return ctx.pipeline(("objects", kind, depth_fmt), create)

    def _instance_layout(self, ctx):
        return ctx.pipeline("objects-instance-layout", lambda: ctx.device.create_bind_group_layout(entries=[
            {"binding": 0, "visibility": wgpu.ShaderStage.VERTEX, "buffer": {"type": "read-only-storage"}}]))

    def _light_pipeline(self, ctx, kind: str, depth_format: str):
        p = ctx.inputs.params.get(ctx.current, {})
        bias, slope = int(p.get("depth_bias", 0)), float(p.get("slope_bias", 0.0))

        def create():
            module = self._module(ctx, "objects_light.wgsl", 1, 0)
            layout = ctx.pipeline("objects-light-layout", lambda: ctx.device.create_pipeline_layout(
                bind_group_layouts=[light_view_layout(ctx), self._instance_layout(ctx)]))
            desc = dict(
                label=f"objects-{kind}", layout=layout,
                vertex={"module": module, "entry_point": "vs_main", "buffers": [OBJECT_VERTEX_LAYOUT]},
                # Closed meshes: like the terrain, store the faces turned away from the light (no acne).
                primitive={"topology": "triangle-list", "cull_mode": "front", "front_face": "ccw"},
                depth_stencil={"format": depth_format, "depth_write_enabled": True, "depth_compare": "less",
                               "depth_bias": bias, "depth_bias_slope_scale": slope, "depth_bias_clamp": 0.0})
            if kind == "point_shadow":
                desc["fragment"] = {"module": module, "entry_point": "fs_point", "targets": []}
            if kind == "reflection":   # mirrored: the winding flips, so culling front keeps the near side
                desc["vertex"]["entry_point"] = "vs_reflection"
                desc["depth_stencil"].update(depth_bias=0, depth_bias_slope_scale=0.0)
                desc["fragment"] = {"module": module, "entry_point": "fs_reflection",
                                    "targets": [{"format": "rgba16float"}]}
            return ctx.device.create_render_pipeline(**desc)
        return ctx.pipeline(("objects", kind, depth_format, bias, slope), create)

    def _bind(self, ctx, pipeline, kind: str):
        """Bind groups per geometry pass, rebuilt when its pipeline or the frame's textures change.
        Compared by identity with the objects kept here, never by id(): a destroyed texture's id
        can come back for its successor, and a bind group on a destroyed texture aborts the submit."""
        uses = (pipeline, ctx.textures["ao"], ctx.textures["shadow_mask"]) if kind == "main" else (pipeline,)
        cached = self._binds.get(kind)
        if cached is None or len(cached[0]) != len(uses) or any(a is not b for a, b in zip(cached[0], uses)):
            dev = ctx.device
            inst = {"binding": 0, "resource": {"buffer": self.instances}}
            if kind == "prepass":
                groups = [dev.create_bind_group(layout=pipeline.get_bind_group_layout(0), entries=[
                    {"binding": 0, "resource": {"buffer": ctx.frame_buffer}},
                    {"binding": 1, "resource": {"buffer": self.instances}}])]
            elif kind == "main":
                groups = [dev.create_bind_group(layout=pipeline.get_bind_group_layout(0), entries=[
                    {"binding": 0, "resource": {"buffer": ctx.frame_buffer}},
                    {"binding": 1, "resource": ctx.view("ao")},
                    {"binding": 2, "resource": ctx.view("shadow_mask")}]),
                    dev.create_bind_group(layout=pipeline.get_bind_group_layout(1), entries=[
                        {"binding": 0, "resource": {"buffer": self.lights}}]),
                    dev.create_bind_group(layout=pipeline.get_bind_group_layout(2),
                                          entries=[inst] + material_entries(self.materials))]
            else:
                groups = [None, dev.create_bind_group(layout=self._instance_layout(ctx), entries=[inst])]
            self._binds[kind] = (uses, groups)
        return self._binds[kind][1]

    # ------------------------------------------------------------ the draw every geometry pass calls
    def draw(self, ctx, rp, view, phase: str) -> None:
        """The objects in the view (draw/__init__.py View): the camera's, or a light view's, whose
        group 0 bind group this sets; a lamp's reach pre-culls once for all its faces."""
        t0 = time.perf_counter()
        if phase in ("prepass", "main"):
            pipeline = self._camera_pipeline(ctx, phase)
            if phase == "main":
                lights = pack_lights(ctx.inputs.scene.lights)
                if lights != self._lights_written:   # the lamps stand still: nothing to upload
                    ctx.device.queue.write_buffer(self.lights, 0, lights)
                    self._lights_written = lights
        elif phase in ("shadow", "point_shadow"):
            pipeline = self._light_pipeline(ctx, phase, "depth32float")
        elif phase == "reflection":
            pipeline = self._light_pipeline(ctx, phase, ctx.formats["reflection_depth"])
        else:
            return
        among = None
        if view.reach is not None:   # a bounding sphere of the light's reach: one pre-cull per light
            key = tuple(np.asarray(view.reach, np.float64).ravel())
            if self._near[0] != key:
                self._near = (key, self.table.near(key[:3], key[3]))
            among = self._near[1]
        records = self.table.visible(view.planes, among)
        if len(records):
            rp.set_pipeline(pipeline)
            for g, bg in enumerate(self._bind(ctx, pipeline, phase)):
                if bg is not None:
                    rp.set_bind_group(g, bg)
            if view.group0 is not None:   # the light pass's group 0 (Frame + LightView) at its dynamic offsets
                rp.set_bind_group(0, view.group0[0], list(view.group0[1]))
            rp.set_vertex_buffer(0, self.vertices)
            rp.set_index_buffer(self.indices, wgpu.IndexFormat.uint32)
            if self.indirect_first_instance:
                self._indirect.draw(ctx, rp, view_key(ctx, phase, view), records)
            else:   # an adapter without the feature ignores first_instance in indirect draws
                for count, n, first, base, row in records.tolist():
                    rp.draw_indexed(count, n, first, base, row)
        sums = self._sums.get(id(records))
        if sums is None or sums[0] is not records:   # visible() hands back the same arrays for the same views
            if len(self._sums) >= 64:
                self._sums.clear()
            sums = self._sums[id(records)] = (records, int(records[:, 0].astype(np.int64) @ records[:, 1]) // 3,
                                              int(records[:, 1].sum()))
        _, tris, instances = sums
        ctx.count(draws=len(records), triangles=tris)
        d, n, t = self.drawn.get(ctx.current, (0, 0, 0))
        self.drawn[ctx.current] = (d + len(records), n + instances, t + tris)
        self.encode_ms[ctx.current] = self.encode_ms.get(ctx.current, 0.0) + (time.perf_counter() - t0) * 1e3

    def material_group(self, ctx):
        """The materials as a bind group over material_layout (group 2 of objects_shading.wgsl)
        for a pass's own pipeline (the weapon)."""
        if getattr(self, "_material_group", None) is None:
            self._material_group = ctx.device.create_bind_group(layout=material_layout(ctx),
                                                                entries=material_entries(self.materials))
        return self._material_group

    def report(self) -> dict:
        return {"objects": self.count, "clutter": self.clutter.count if self.clutter is not None else 0,
                "kinds": len(self.placement.instances), "python_encode_ms": dict(self.encode_ms),
                "drawn": {k: dict(zip(("draws", "objects", "triangles"), v)) for k, v in self.drawn.items()},
                "textures": self.materials.stats}

