"""The objects on the GPU: one vertex and one index buffer for every mesh kind, every placed
object's model matrix and tint in one storage buffer, the material texture arrays (BC on GPUs,
decoded rgba8 on the software adapter) and the Cook-Torrance lookup textures.

`ObjectsGpu.draw(ctx, rp, geometry_pass)` is the one line each geometry pass adds: it sets its
own pipeline (the pass re-sets nothing afterwards, so call it last) and draws each mesh kind ONCE,
instanced (`first_instance` picks the kind's rows of the storage buffer): the Python cost is one
draw per kind and pass, whatever the number of objects. Geometry passes:
- "prepass": depth + linear depth (zprepass), "main": materials (main pass, depth EQUAL),
- "sun_shadow": depth from a sun cascade, "point_shadow": distance / radius into a cube face.
Light views pass their group 0 (Frame + LightView at a dynamic offset) as light=(bind, offsets).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import wgpu

from ..scene import brdf
from ..scene.lights import pack_lights
from ..scene.objects import OBJECT_VERTEX, Placement
from ..scene.textures import MATERIALS, METAL, build_textures, upload
from ..graph.context import unchanged
from .mesh import light_view_layout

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
INSTANCE_FLOATS = 20   # mat4 + tint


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


def material_textures(gpu) -> MaterialTextures:
    """Encode (cached per process) and upload: BC blocks where the adapter has BC and is a real
    GPU, else the decoded texels (lavapipe samples BC 3.6-4.5x slower than rgba8)."""
    device = gpu.device
    ts = build_textures()
    use_bc = gpu.has("texture-compression-bc") and not gpu.is_software
    t0 = time.perf_counter()
    tex = {k: upload(device, v, use_bc, f"objects-{k}") for k, v in ts.textures.items()}
    d, f = brdf.upload_luts(device)
    sampler = device.create_sampler(label="objects-material", address_mode_u="repeat", address_mode_v="repeat",
                                    mag_filter="linear", min_filter="linear", mipmap_filter="linear",
                                    max_anisotropy=4)
    lut_sampler = device.create_sampler(label="objects-lut", mag_filter="linear", min_filter="linear")
    stats = {"compressed_upload": use_bc, "generate_ms": ts.generate_ms, "encode_ms": ts.encode_ms,
             "upload_ms": (time.perf_counter() - t0) * 1e3, **ts.memory()}
    return MaterialTextures(tex["albedo"], tex["specular"], tex["normal"], tex["sprite"], d, f, sampler,
                            lut_sampler, use_bc, stats)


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


def instance_data(placement: Placement) -> tuple[np.ndarray, list]:
    """(rows, draws): all instances as float32 rows (model column-major, tint), and per kind
    (first_index, index_count, base_vertex, first_instance, instance_count)."""
    rows, draws, first = [], [], 0
    for kind, mats in placement.instances.items():
        if not len(mats):
            continue
        r = np.zeros((len(mats), INSTANCE_FLOATS), np.float32)
        r[:, :16] = mats.transpose(0, 2, 1).reshape(len(mats), 16)   # WGSL mat4x4f is column-major
        r[:, 16:] = placement.tints[kind]
        rows.append(r)
        fi, ic, bv = placement.meshes.kinds[kind]
        draws.append((fi, ic, bv, first, len(mats)))
        first += len(mats)
    return np.concatenate(rows), draws


class ObjectsGpu:
    def __init__(self, gpu, placement: Placement):
        device = gpu.device
        self.placement = placement
        m = placement.meshes
        self.vertices = device.create_buffer_with_data(label="objects-vertices", data=m.vertices.tobytes(),
                                                       usage=wgpu.BufferUsage.VERTEX)
        self.indices = device.create_buffer_with_data(label="objects-indices", data=m.indices.tobytes(),
                                                      usage=wgpu.BufferUsage.INDEX)
        rows, self.draws = instance_data(placement)
        self.instances = device.create_buffer_with_data(label="objects-instances", data=rows.tobytes(),
                                                        usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_DST)
        self.materials = material_textures(gpu)
        self.lights = device.create_buffer(label="objects-point-lights", size=len(pack_lights([])),
                                           usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST)
        self._binds: dict = {}

    # ------------------------------------------------------------ pipelines (cached in ctx)
    def _module(self, ctx, name: str, group: int, binding: int):
        return ctx.shader(__file__, name, defines=material_defines(group, binding))

    def _camera_pipeline(self, ctx, kind: str):
        depth_fmt = ctx.formats["depth"]
        if kind == "prepass":
            module = self._module(ctx, "objects_prepass.wgsl", 0, 1)
            target, write, compare = "r32float", True, "less"
        else:
            module = self._module(ctx, "objects_main.wgsl", 2, 0)
            target, write, compare = "rgba16float", False, "equal"
        return ctx.pipeline(("objects", kind, depth_fmt), lambda: ctx.device.create_render_pipeline(
            label=f"objects-{kind}", layout="auto",
            vertex={"module": module, "entry_point": "vs_main", "buffers": [OBJECT_VERTEX_LAYOUT]},
            primitive={"topology": "triangle-list", "cull_mode": "back", "front_face": "ccw"},
            depth_stencil={"format": depth_fmt, "depth_write_enabled": write, "depth_compare": compare},
            fragment={"module": module, "entry_point": "fs_main", "targets": [{"format": target}]}))

    def _instance_layout(self, ctx):
        return ctx.pipeline("objects-instance-layout", lambda: ctx.device.create_bind_group_layout(entries=[
            {"binding": 0, "visibility": wgpu.ShaderStage.VERTEX, "buffer": {"type": "read-only-storage"}}]))

    def _light_pipeline(self, ctx, kind: str, depth_format: str):
        p = ctx.params.get(ctx.current, {})
        bias, slope = int(p.get("depth_bias", 0)), float(p.get("slope_bias", 0.0))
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
            desc["fragment"] = {"module": module, "entry_point": "fs_reflection", "targets": [{"format": "rgba16float"}]}
        return ctx.pipeline(("objects", kind, depth_format, bias, slope), lambda: ctx.device.create_render_pipeline(**desc))

    def _bind(self, ctx, pipeline, kind: str):
        """Bind groups per geometry pass, rebuilt when its pipeline or the frame's textures change.
        Compared by identity with the objects kept here, never by id(): a destroyed texture's id
        can come back for its successor, and a bind group on a destroyed texture aborts the submit."""
        uses = (pipeline, ctx.textures["ao"], ctx.textures["shadow_mask"]) if kind == "main" else (pipeline,)
        cached = self._binds.get(kind)
        if not unchanged(cached and cached[0], uses):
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
    def draw(self, ctx, rp, geometry_pass: str, light=None) -> None:
        if geometry_pass in ("prepass", "main"):
            pipeline = self._camera_pipeline(ctx, geometry_pass)
            if geometry_pass == "main":
                ctx.device.queue.write_buffer(self.lights, 0, pack_lights(ctx.scene.lights))
        elif geometry_pass in ("sun_shadow", "point_shadow"):
            pipeline = self._light_pipeline(ctx, geometry_pass, "depth32float")
        elif geometry_pass == "reflection":
            pipeline = self._light_pipeline(ctx, geometry_pass, ctx.formats["reflection_depth"])
        else:
            raise ValueError(f"unknown geometry pass {geometry_pass!r}")
        rp.set_pipeline(pipeline)
        for g, bg in enumerate(self._bind(ctx, pipeline, geometry_pass)):
            if bg is not None:
                rp.set_bind_group(g, bg)
        if light is not None:   # the light pass's group 0 (Frame + LightView) at its dynamic offsets
            rp.set_bind_group(0, light[0], list(light[1]))
        rp.set_vertex_buffer(0, self.vertices)
        rp.set_index_buffer(self.indices, wgpu.IndexFormat.uint32)
        tris = 0
        for first_index, count, base_vertex, first_instance, n in self.draws:
            rp.draw_indexed(count, n, first_index, base_vertex, first_instance)
            tris += n * count // 3
        ctx.count(draws=len(self.draws), triangles=tris)

    def report(self) -> dict:
        return {"instances": int(sum(d[4] for d in self.draws)), "kinds": len(self.draws),
                "textures": self.materials.stats}


def draw_objects(ctx, rp, geometry_pass: str, light=None) -> None:
    """The geometry passes' one line: draw the objects if this frame has any (crafted-scene pass
    tests have none)."""
    objects = getattr(ctx, "objects_gpu", None)
    if objects is not None:
        objects.draw(ctx, rp, geometry_pass, light)
