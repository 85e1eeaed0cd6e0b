"""The first-person weapon, drawn with its own near depth range (techniques: first-person weapons).

A rifle mesh (scene/objects.py weapon_mesh, in the objects' shared vertex buffer) is placed in
view space (params x, y, z: the grip's offset from the eye) and projected with its own
perspective (fov_deg, near, far) into its own depth buffer `weapon_depth`, cleared every frame:
the world's depth never takes part, so terrain cannot clip into it however close it comes. It is
not drawn into any shadow map, so it never shadows the world (and it takes no world shadow).
It writes over hdr_color, puts its own linear depth (view z / far) into linear_depth, so fog
stays off it and sprites behind it are hidden by their soft-depth test, and writes
`weapon_mask` (r8unorm, 1 on weapon pixels): camera effects (motion blur) keep it sharp.

Off (`--weapon off`, the default, or disabled): the mask stays 0 and nothing else is touched.
Choices (unconfirmed): a 50 degree vertical FOV, 0.02-3 m depth range, placed after the low
clouds and before the particles and the fog.
"""

from __future__ import annotations

import math

import numpy as np
import wgpu

from ...draw.objects import OBJECT_VERTEX_LAYOUT, material_defines, material_entries
from ...graph import Pass, Tex
from ...scene.lights import pack_lights


def perspective(fov_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    """Right-handed, clip z 0..1 (WebGPU)."""
    f = 1.0 / math.tan(math.radians(fov_deg) / 2)
    m = np.zeros((4, 4))
    m[0, 0], m[1, 1] = f / aspect, f
    m[2, 2], m[2, 3] = far / (near - far), near * far / (near - far)
    m[3, 2] = -1.0
    return m


def weapon_model_view(x: float, y: float, z: float, yaw_deg: float = 4.0, pitch_deg: float = 2.0) -> np.ndarray:
    cy, sy = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    cp, sp = math.cos(math.radians(pitch_deg)), math.sin(math.radians(pitch_deg))
    yaw = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    pitch = np.array([[1, 0, 0], [0, cp, -sp], [0, sp, cp]])
    m = np.eye(4)
    m[:3, :3] = yaw @ pitch
    m[:3, 3] = (x, y, z)
    return m


class WeaponPass(Pass):
    name = "weapon"
    purpose = "first-person weapon: own projection and depth range, over the scene; writes weapon_mask"
    modifies = ("hdr_color", "linear_depth")
    creates = (
        Tex("weapon_mask", "r8unorm", neutral=(0.0, 0, 0, 0), display="unit",
            about="1 where the first-person weapon covers the pixel (camera effects keep it sharp)"),
        Tex("weapon_depth", "depth32float", neutral=(1.0,), display="unit",
            about="the weapon's own depth buffer (its own near/far range), cleared every frame"),
    )
    params = {"fov_deg": 50.0, "near": 0.02, "far": 3.0, "x": 0.17, "y": -0.16, "z": -0.30}

    def setup(self, ctx) -> None:
        module = ctx.shader(__file__, "weapon.wgsl", defines=material_defines(2, 0))
        self.pipeline = ctx.pipeline(("weapon", "pipeline"), lambda: ctx.device.create_render_pipeline(
            label="weapon", layout="auto",
            vertex={"module": module, "entry_point": "vs_main", "buffers": [OBJECT_VERTEX_LAYOUT]},
            primitive={"topology": "triangle-list", "cull_mode": "back", "front_face": "ccw"},
            depth_stencil={"format": "depth32float", "depth_write_enabled": True, "depth_compare": "less"},
            fragment={"module": module, "entry_point": "fs_main", "targets": [
                {"format": "rgba16float"}, {"format": "r32float"}, {"format": "r8unorm"}]}))
        self.uniform = ctx.device.create_buffer(label="weapon", size=128,
                                                usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST)
        self.lights = ctx.device.create_buffer(label="weapon-point-lights", size=len(pack_lights([])),
                                               usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST)
        self._binds = None

    def _groups(self, ctx, objects):
        if self._binds is None or self._binds[0] is not objects:
            dev, layout = ctx.device, self.pipeline.get_bind_group_layout
            self._binds = (objects, [
                dev.create_bind_group(layout=layout(0), entries=[
                    {"binding": 0, "resource": {"buffer": ctx.frame_buffer}},
                    {"binding": 1, "resource": {"buffer": self.uniform}}]),
                dev.create_bind_group(layout=layout(1), entries=[{"binding": 0, "resource": {"buffer": self.lights}}]),
                dev.create_bind_group(layout=layout(2), entries=material_entries(objects.materials))])
        return self._binds[1]

    def visible(self, ctx) -> bool:
        return bool(getattr(ctx.inputs.settings, "weapon", False)) and ctx.inputs.drawables.objects is not None

    def encode(self, ctx, encoder) -> None:
        on = self.visible(ctx)
        mask = {"view": ctx.view("weapon_mask"), "clear_value": (0, 0, 0, 0), "load_op": "clear", "store_op": "store"}
        # Off: a pass that only clears the mask (hdr_color and linear_depth are not attached).
        targets = [{"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"},
                   {"view": ctx.view("linear_depth"), "load_op": "load", "store_op": "store"}, mask] if on else [mask]
        rp = ctx.render_pass(
            encoder, color_attachments=targets,
            depth_stencil_attachment={"view": ctx.view("weapon_depth"), "depth_clear_value": 1.0,
                                      "depth_load_op": "clear", "depth_store_op": "store"})
        if on:
            p = ctx.inputs.params[self.name]
            objects = ctx.inputs.drawables.objects
            proj = perspective(p["fov_deg"], ctx.width / ctx.height, p["near"], p["far"])
            mv = weapon_model_view(p["x"], p["y"], p["z"])
            ctx.device.queue.write_buffer(self.uniform, 0, np.concatenate(
                [proj.T.ravel(), mv.T.ravel()]).astype(np.float32).tobytes())
            ctx.device.queue.write_buffer(self.lights, 0, pack_lights(ctx.inputs.scene.lights))
            rp.set_pipeline(self.pipeline)
            for g, bg in enumerate(self._groups(ctx, objects)):
                rp.set_bind_group(g, bg)
            first, count, base = objects.placement.meshes.kinds["weapon"]
            rp.set_vertex_buffer(0, objects.vertices)
            rp.set_index_buffer(objects.indices, wgpu.IndexFormat.uint32)
            rp.draw_indexed(count, 1, first, base, 0)
            ctx.count(draws=1, triangles=count // 3)
        rp.end()
