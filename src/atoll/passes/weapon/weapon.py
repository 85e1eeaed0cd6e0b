"""The first-person weapon, drawn with its own near depth range (docs/geometry.md#weapon).

A rifle mesh (scene/objects.py weapon_mesh, in the objects' shared vertex buffer) is placed in
view space (params x, y, z: the grip's offset from the eye) and projected with its own
perspective (fov_deg, near, far) into its own depth buffer `weapon_depth`, cleared every frame:
the world's depth never takes part, so terrain cannot clip into it however close it comes. It is
not drawn into any shadow map, so it never shadows the world; it receives the sun's shadow from
the first sun cascade (the one holding the eye: the mask at its pixels belongs to the scene
behind it), each fragment's world position looked up with a wide rotated kernel
(`shadow_radius` texels), and the lamps' light (unshadowed).
It writes over hdr_color, puts its own linear depth (view z / far) into linear_depth, so fog
stays off it and sprites behind it are hidden by their soft-depth test, and writes
`weapon_mask` (r8unorm, 1 on weapon pixels): camera effects (motion blur) keep it sharp.

Off (`--weapon off`, the default, or disabled): the pass is inactive, the mask stays at its
neutral 0 and nothing else is touched.
Choices (unconfirmed): a 50 degree vertical FOV, 0.02-3 m depth range, placed after the low
clouds and before the particles and the fog.
"""

from __future__ import annotations

import math

import numpy as np
import wgpu

from ...draw.objects import OBJECT_VERTEX_LAYOUT, material_defines, material_layout
from ...graph import Buffer, Input, Pass, Program, Sampler, Setting, Tex, Use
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
    inputs = (Input("sun_shadow_maps", optional=True), Input("sun_cascades", optional=True))   # none: lit
    # weapon_depth is read by no other pass, but an output rather than pooled scratch: while the
    # weapon is off (the pass inactive) the graph clears it, and captures show it so
    outputs = (
        Tex("weapon_mask", "r8unorm", neutral=(0.0, 0, 0, 0), display="unit",
            about="1 where the first-person weapon covers the pixel (camera effects keep it sharp)"),
        Tex("weapon_depth", "depth32float", neutral=(1.0,), display="unit",
            about="the weapon's own depth buffer (its own near/far range), cleared every frame"),
    )
    settings = {
        "fov_deg": Setting(50.0, "the weapon's own vertical field of view, degrees", range=(1, 179)),
        "near": Setting(0.02, "its near plane, metres", range=(0.001, 10)),
        "far": Setting(3.0, "its far plane, metres", range=(0.01, 100)),
        "x": Setting(0.17, "the grip's offset from the eye, view x (right), metres", range=(-10, 10)),
        "y": Setting(-0.16, "view y (up), metres", range=(-10, 10)),
        "z": Setting(-0.30, "view z (backward), metres", range=(-10, 10)),
        "shadow_radius": Setting(4.0, "the sun's shadow on it: kernel radius in texels of the first cascade",
                                 range=(0, 64)),
        "shadow_bias": Setting(2.0, "... and its depth bias in texels", range=(0, 64)),
    }
    buffers = (Buffer("weapon", "Weapon", size=128),
               Buffer("point_lights", "PointLights", size=len(pack_lights([]))))
    samplers = (Sampler("shadow_cmp", "linear", compare="less-equal"),)
    programs = {"weapon": Program("weapon.wgsl", (
        "frame", "weapon", "point_lights", Use("sun_shadow_maps", "sun_maps", wgsl="texture_depth_2d_array"),
        "sun_cascades", "shadow_cmp", "settings"), defines=material_defines(2, 0))}

    def extra_layouts(self, ctx, program: str) -> list:
        """Group 1 unused (empty), group 2 the objects' materials (shaders/objects_shading.wgsl)."""
        empty = ctx.pipeline("empty-layout", lambda: ctx.device.create_bind_group_layout(entries=[]))
        return [empty, material_layout(ctx)]

    def setup(self, ctx) -> None:
        prog = ctx.program(self, "weapon")
        self.pipeline = ctx.pipeline(("weapon", "pipeline"), lambda: ctx.device.create_render_pipeline(
            label="weapon", layout=prog.pipeline_layout,
            vertex={"module": prog.module, "entry_point": "vs_main", "buffers": [OBJECT_VERTEX_LAYOUT]},
            primitive={"topology": "triangle-list", "cull_mode": "back", "front_face": "ccw"},
            depth_stencil={"format": "depth32float", "depth_write_enabled": True, "depth_compare": "less"},
            fragment={"module": prog.module, "entry_point": "fs_main", "targets": [
                {"format": "rgba16float"}, {"format": "r32float"}, {"format": "r8unorm"}]}))
        self.empty = ctx.device.create_bind_group(layout=self.extra_layouts(ctx, "weapon")[0], entries=[])

    def active(self, ctx) -> bool:
        return bool(getattr(ctx.inputs.settings, "weapon", False)) and ctx.inputs.drawables.objects is not None

    def update(self, ctx) -> None:
        if self.active(ctx):
            p = self.values(ctx)
            proj = perspective(p["fov_deg"], ctx.width / ctx.height, p["near"], p["far"])
            mv = weapon_model_view(p["x"], p["y"], p["z"])
            ctx.write_buffer(self, "weapon", np.concatenate([proj.T.ravel(), mv.T.ravel()]).astype(np.float32).tobytes())
            ctx.write_buffer(self, "point_lights", pack_lights(ctx.inputs.scene.lights))

    def encode(self, ctx, encoder) -> None:
        rp = ctx.render_pass(
            encoder, color_attachments=[
                {"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"},
                {"view": ctx.view("linear_depth"), "load_op": "load", "store_op": "store"},
                {"view": ctx.view("weapon_mask"), "clear_value": (0, 0, 0, 0), "load_op": "clear", "store_op": "store"}],
            depth_stencil_attachment={"view": ctx.view("weapon_depth"), "depth_clear_value": 1.0,
                                      "depth_load_op": "clear", "depth_store_op": "store"})
        objects = ctx.inputs.drawables.objects
        rp.set_pipeline(self.pipeline)
        rp.set_bind_group(0, ctx.program(self, "weapon").bind_group(ctx))
        rp.set_bind_group(1, self.empty)
        rp.set_bind_group(2, objects.material_group(ctx))
        first, count, base = objects.placement.meshes.kinds["weapon"]
        rp.set_vertex_buffer(0, objects.vertices)
        rp.set_index_buffer(objects.indices, wgpu.IndexFormat.uint32)
        rp.draw_indexed(count, 1, first, base, 0)
        ctx.count(draws=1, triangles=count // 3)
        rp.end()
