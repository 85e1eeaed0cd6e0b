"""Soft particles: campfire smoke and shore spray, drawn after the opaque main pass.

Camera-facing sprites (emitters.py: evaluated per frame in numpy from the animation time, sorted
back to front in numpy by depth along the view axis), one instanced draw, premultiplied "over"
blending into hdr_color, destination alpha kept. Each fragment compares its own view depth with
the scene's linear depth (CE5 ApplySoftIntersection, techniques section 15):
delta = max(min(d_scene - d_particle, d_particle), 0) m, s = 1 - exp(-delta^2 k), alpha *= s.
No hardware depth test: s is 0 behind geometry as well (delta clamps at 0), so the sprites need
no depth attachment. The sprite texture is BC3 (scene/textures.py), decoded on lavapipe.

Choices (unconfirmed in the report): k = 1.5 / m^2 (a puff 1 m from a wall is 78% opaque);
sprites lit by ambient + 35% of the sun, young smoke glowing orange from the fire; the pass runs
after the weapon (which writes its own near depth into linear_depth, so no sprite covers it) and
before fog. Known gap: fog then hazes sprite pixels by the depth of the scene behind them.
"""

from __future__ import annotations

import numpy as np
import wgpu

from ...graph import Pass
from ...graph.context import unchanged
from ...scene.objects import place_objects
from ...scene.textures import build_textures, upload
from .emitters import PARTICLE_FLOATS, back_to_front, smoke, spray

PREMULTIPLIED_KEEP_ALPHA = {"color": {"src_factor": "one", "dst_factor": "one-minus-src-alpha", "operation": "add"},
                            "alpha": {"src_factor": "zero", "dst_factor": "one", "operation": "add"}}


class SoftParticlesPass(Pass):
    name = "particles"
    purpose = "soft particles: campfire smoke and shore spray, sorted sprites faded against linear depth"
    reads = ("linear_depth",)
    modifies = ("hdr_color",)
    params = {"softness": 1.5, "glow": 3.0, "smoke_count": 28, "spray_count": 48}
    limits = {"smoke_count": (0, 4096), "spray_count": (0, 4096)}  # sprites sorted on the CPU

    def __init__(self, particles=None):
        self.particles = particles     # callable(ctx) -> rows, instead of the island's emitters (tests)
        self.count = 0

    def setup(self, ctx) -> None:
        module = ctx.shader(__file__, "particles.wgsl")
        self.pipeline = ctx.pipeline(("particles", "sprites"), lambda: ctx.device.create_render_pipeline(
            label="particles", layout="auto", vertex={"module": module, "entry_point": "vs_main"},
            primitive={"topology": "triangle-list"},
            fragment={"module": module, "entry_point": "fs_main",
                      "targets": [{"format": "rgba16float", "blend": PREMULTIPLIED_KEEP_ALPHA}]}))
        use_bc = ctx.gpu.has("texture-compression-bc") and not ctx.gpu.is_software
        self.sprite = ctx.pipeline(("particles", "sprite-texture", use_bc), lambda: upload(
            ctx.device, build_textures().textures["sprite"], use_bc, "particle-sprite"))
        self.sampler = ctx.pipeline(("sampler", "particles"), lambda: ctx.device.create_sampler(
            mag_filter="linear", min_filter="linear", mipmap_filter="linear"))
        self.buffer = None
        self._bind = None

    def _rows(self, ctx) -> np.ndarray:
        if self.particles is not None:
            return np.asarray(self.particles(ctx), np.float32).reshape(-1, PARTICLE_FLOATS)
        p = ctx.inputs.params[self.name]
        placed = getattr(ctx.inputs.scene, "placement", None) or place_objects(ctx.inputs.scene.terrain)
        t = float(ctx.inputs.settings.seconds) if ctx.inputs.settings else 0.0
        fire = [] if placed.campfire is None else [smoke(placed.campfire, t, int(p["smoke_count"]))]  # none: no island objects
        rows = np.concatenate(fire + [spray(placed.shore_points, t, int(p["spray_count"]))])
        return rows

    def encode(self, ctx, encoder) -> None:
        cam = ctx.inputs.camera
        fwd = np.asarray(cam.target, np.float64) - np.asarray(cam.eye, np.float64)
        rows = back_to_front(self._rows(ctx), cam.eye, fwd / np.linalg.norm(fwd))
        self.count = len(rows)
        rp = ctx.render_pass(encoder, color_attachments=[
            {"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"}])
        if self.count:
            size = max(256, rows.nbytes)
            if self.buffer is None or self.buffer.size < size:
                self.buffer = ctx.device.create_buffer(label="particles", size=size * 2,
                                                       usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_DST)
                self._bind = None
            ctx.device.queue.write_buffer(self.buffer, 0, rows.tobytes())
            params = ctx.params_buffer()   # refreshed every frame
            key = (self.buffer, ctx.textures["linear_depth"], params)
            if not unchanged(self._bind and self._bind[0], key):
                self._bind = (key, ctx.device.create_bind_group(layout=self.pipeline.get_bind_group_layout(0), entries=[
                    {"binding": 0, "resource": {"buffer": ctx.frame_buffer}},
                    {"binding": 1, "resource": {"buffer": self.buffer}},
                    {"binding": 2, "resource": ctx.view("linear_depth")},
                    {"binding": 3, "resource": self.sprite.create_view(dimension="2d-array")},
                    {"binding": 4, "resource": self.sampler},
                    {"binding": 5, "resource": {"buffer": params}}]))
            rp.set_pipeline(self.pipeline)
            rp.set_bind_group(0, self._bind[1])
            rp.draw(6, self.count)
            ctx.count(draws=1, triangles=2 * self.count)
        rp.end()

    def report(self, ctx) -> dict:
        return {"sprites": self.count}
