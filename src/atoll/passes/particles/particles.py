"""Soft particles: campfire smoke and shore spray, drawn after the opaque main pass.

Camera-facing sprites (emitters.py: evaluated per frame in numpy from the animation time, sorted
back to front in numpy by depth along the view axis), one instanced draw, premultiplied "over"
blending into hdr_color, destination alpha kept. Each fragment compares its own view depth with
the scene's linear depth (CE5 ApplySoftIntersection, docs/atmosphere-effects.md#particles):
delta = max(min(d_scene - d_particle, d_particle), 0) m, s = 1 - exp(-delta^2 k), alpha *= s.
No hardware depth test: s is 0 behind geometry as well (delta clamps at 0), so the sprites need
no depth attachment. The sprite texture is BC3 (scene/textures.py), decoded on lavapipe.

Choices (unconfirmed in the report): k = 1.5 / m^2 (a puff 1 m from a wall is 78% opaque);
sprites lit by ambient + 35% of the sun times the shadow mask's sun factor at the pixel (the
surface behind the sprite: spray on a shaded beach is shaded like the sand), young smoke glowing
orange from the fire; the pass runs
after the weapon (which writes its own near depth into linear_depth, so no sprite covers it) and
before fog. Known gap: fog then hazes sprite pixels by the depth of the scene behind them.
"""

from __future__ import annotations

import numpy as np

from ...errors import UsageError
from ...graph import Buffer, Image, Input, Pass, Program, Sampler, Setting
from ...scene.objects import place_objects
from ...scene.textures import build_textures, upload
from .emitters import PARTICLE_FLOATS, back_to_front, smoke, spray

PREMULTIPLIED_KEEP_ALPHA = {"color": {"src_factor": "one", "dst_factor": "one-minus-src-alpha", "operation": "add"},
                            "alpha": {"src_factor": "zero", "dst_factor": "one", "operation": "add"}}
MAX_COUNT = 4096                   # smoke_count, spray_count: sprites sorted on the CPU
MAX_SPRITES = 2 * MAX_COUNT        # one campfire's smoke and the spray


def _sprite_texture(p, ctx):
    """The BC3 sprite with its mips (scene/textures.py), decoded to rgba8 where BC is slow or absent."""
    use_bc = ctx.gpu.has("texture-compression-bc") and not ctx.gpu.is_software
    return upload(ctx.device, build_textures().textures["sprite"], use_bc, "particle-sprite")


class SoftParticlesPass(Pass):
    name = "particles"
    purpose = "soft particles: campfire smoke and shore spray, sorted sprites faded against linear depth"
    inputs = ("linear_depth", Input("shadow_mask", optional=True))   # none: lit
    modifies = ("hdr_color",)
    settings = {
        "softness": Setting(1.5, "k of s = 1 - exp(-delta^2 k) (1 / m^2)", range=(0, 1e4)),
        "glow": Setting(3.0, "fire glow brightness (HDR)", range=(0, 1e4)),
        "smoke_count": Setting(28, "campfire smoke sprites", range=(0, MAX_COUNT)),
        "spray_count": Setting(48, "shore spray sprites", range=(0, MAX_COUNT)),
    }
    buffers = (Buffer("particles", "array<Particle>", kind="storage", size=MAX_SPRITES * PARTICLE_FLOATS * 4),)
    images = (Image("sprite", wgsl="texture_2d_array<f32>", texture=_sprite_texture),)
    samplers = (Sampler("sprite_sampler", mipmap="linear"),)
    programs = {"sprites": Program("particles.wgsl", ("frame", "particles", "linear_depth", "shadow_mask", "sprite",
                                                      "sprite_sampler", "settings"))}

    def __init__(self, particles=None):
        self.particles = particles     # callable(ctx) -> rows, instead of the island's emitters (tests)
        self.count = 0

    def setup(self, ctx) -> None:
        prog = ctx.program(self, "sprites")
        self.pipeline = ctx.pipeline(("particles-sprites",) + prog.key, lambda: ctx.device.create_render_pipeline(
            label="particles", layout=prog.pipeline_layout, vertex={"module": prog.module, "entry_point": "vs_main"},
            primitive={"topology": "triangle-list"},
            fragment={"module": prog.module, "entry_point": "fs_main",
                      "targets": [{"format": "rgba16float", "blend": PREMULTIPLIED_KEEP_ALPHA}]}))

    def _rows(self, ctx) -> np.ndarray:
        if self.particles is not None:
            return np.asarray(self.particles(ctx), np.float32).reshape(-1, PARTICLE_FLOATS)
        p = ctx.inputs.params[self.name]
        placed = getattr(ctx.inputs.scene, "placement", None) or place_objects(ctx.inputs.scene.terrain)
        t = float(ctx.inputs.settings.seconds) if ctx.inputs.settings else 0.0
        fire = [] if placed.campfire is None else [smoke(placed.campfire, t, int(p["smoke_count"]))]  # none: no island objects
        rows = np.concatenate(fire + [spray(placed.shore_points, t, int(p["spray_count"]))])
        return rows

    def update(self, ctx) -> None:
        """This frame's sprites, sorted back to front, into the particles buffer."""
        cam = ctx.inputs.camera
        fwd = np.asarray(cam.target, np.float64) - np.asarray(cam.eye, np.float64)
        rows = back_to_front(self._rows(ctx), cam.eye, fwd / np.linalg.norm(fwd))
        if len(rows) > MAX_SPRITES:
            raise UsageError(f"particles: {len(rows)} sprites, more than the {MAX_SPRITES} the pass holds")
        self.count = len(rows)
        if self.count:
            ctx.write_buffer(self, "particles", np.ascontiguousarray(rows, np.float32).tobytes())

    def encode(self, ctx, encoder) -> None:
        rp = ctx.render_pass(encoder, color_attachments=[
            {"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"}])
        if self.count:   # else an empty pass: it keeps the frame's timing of this pass
            rp.set_pipeline(self.pipeline)
            rp.set_bind_group(0, ctx.program(self, "sprites").bind_group(ctx))
            rp.draw(6, self.count)
            ctx.count(draws=1, triangles=2 * self.count)
        rp.end()

    def report(self, ctx) -> dict:
        return {"sprites": self.count}
