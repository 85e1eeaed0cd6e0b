"""The UI (docs/ui.md#ui): the HUD drawn letter by letter from a font atlas,
alpha-blended onto the LDR image after the sun shafts, last in the frame.

The atlas is rasterised once per font size (font.py: Pillow's bundled FreeType font, 1/36 of the
screen height), the pass's `atlas` image keyed by that size; the layout (hud.py) makes one textured
quad per letter and per rectangle, all in one vertex buffer (`quads`, declared, room for MAX_QUADS;
more are dropped) rewritten each frame in update(). As the report describes (~100 draw
calls, element by element, letter by letter), each quad is its own draw call by default;
`--set ui.batch=1` draws them all in one. Texels are fetched with textureLoad at whole-pixel
quad positions, so a glyph lands exactly where its metrics put it. The blend works on the
display-encoded LDR values (as a 2D overlay does) and keeps the destination alpha.

Off by default (hud 0: the frame's images stay those of the scene); `atoll render --hud`, and
`--timings` for the overlay of each pass's GPU ms from the previous frame (a single render has
none, so the overlay lists this renderer's last frame). A `layout` callable (atlas, width,
height, ctx) -> quads replaces the HUD (tests draw one string).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ...graph import Buffer, Image, Pass, Program, Setting
from .font import build_atlas
from .hud import hud_quads, timing_quads

FLOATS = 12      # per quad: rect, atlas rect, colour
VERTEX = 8 * 4   # bytes per vertex: x, y, u, v, r, g, b, a
MAX_QUADS = 4096  # the HUD with the timing overlay draws under 1000


def font_size(height: int) -> int:
    return max(10, round(height / 36))


@lru_cache(maxsize=8)
def atlas_of(size: int):
    """The font atlas at a size (rasterised once per process and size)."""
    return build_atlas(size)


class UiPass(Pass):
    name = "ui"
    purpose = "HUD: glyph quads from a font atlas, alpha-blended on the LDR image; timing overlay"
    modifies = ("ldr_color",)
    settings = {
        "hud": Setting(0, "1: draw the HUD (compass, bars, ammo, a line of text)", choices=(0, 1)),
        "timings": Setting(0, "1: overlay each pass's GPU ms of the previous frame", choices=(0, 1)),
        "batch": Setting(0, "1: all quads in one draw call, 0: one per letter and rectangle", choices=(0, 1)),
    }
    images = (Image("atlas", "r8unorm", make=lambda p, size: atlas_of(size).pixels[..., None],
                    key=lambda p, ctx: font_size(ctx.height)),)
    buffers = (Buffer("quads", "", kind="vertex", size=MAX_QUADS * 6 * VERTEX),)
    programs = {"ui": Program("ui.wgsl", ("frame", "atlas"))}

    def __init__(self, layout=None):
        self.layout = layout
        self.quads = 0

    def setup(self, ctx) -> None:
        self.atlas = atlas_of(font_size(ctx.height))
        prog = ctx.program(self, "ui")
        over = {"src_factor": "src-alpha", "dst_factor": "one-minus-src-alpha", "operation": "add"}
        keep = {"src_factor": "zero", "dst_factor": "one", "operation": "add"}
        fmt = ctx.formats["ldr_color"]
        key = ("ui", "pipeline", id(prog.module), fmt)
        self.pipeline = ctx.pipeline(key, lambda: ctx.device.create_render_pipeline(
            label=self.name, layout=prog.pipeline_layout,
            vertex={"module": prog.module, "entry_point": "vs_main", "buffers": [{
                "array_stride": VERTEX, "step_mode": "vertex", "attributes": [
                    {"format": "float32x2", "offset": 0, "shader_location": 0},
                    {"format": "float32x2", "offset": 8, "shader_location": 1},
                    {"format": "float32x4", "offset": 16, "shader_location": 2}]}]},
            primitive={"topology": "triangle-list"},
            fragment={"module": prog.module, "entry_point": "fs_main",
                      "targets": [{"format": fmt, "blend": {"color": over, "alpha": keep}}]}))

    def _quads(self, ctx) -> np.ndarray:
        p = self.values(ctx)
        if self.layout is not None:
            return np.asarray(self.layout(self.atlas, ctx.width, ctx.height, ctx), np.float32).reshape(-1, FLOATS)
        if not p["hud"] and not p["timings"]:
            return np.zeros((0, FLOATS), np.float32)
        timings = None
        if p["timings"]:
            last = getattr(ctx, "last_gpu_ms", None) or {}
            timings = {k: v for k, v in last.items() if v is not None}
        if not p["hud"]:
            return timing_quads(self.atlas, ctx.height, timings)
        return hud_quads(self.atlas, ctx.width, ctx.height, ctx.inputs.camera, timings)

    def update(self, ctx) -> None:
        quads = self._quads(ctx)[:MAX_QUADS]
        self.quads = len(quads)
        if self.quads:
            ctx.write_buffer(self, "quads", quad_vertices(quads).tobytes())

    def active(self, ctx) -> bool:
        """No quads (the default: no HUD, no timings): ldr_color is left as it is."""
        return self.quads > 0

    def encode(self, ctx, encoder) -> None:
        n = self.quads
        rp = ctx.render_pass(encoder, color_attachments=[{"view": ctx.view("ldr_color"), "load_op": "load",
                                                          "store_op": "store"}])
        rp.set_pipeline(self.pipeline)
        rp.set_bind_group(0, ctx.program(self, "ui").bind_group(ctx))
        rp.set_vertex_buffer(0, ctx.pass_buffer(self, "quads"))
        if self.value(ctx, "batch"):
            rp.draw(6 * n)
            ctx.count(1, 2 * n)
        else:  # letter by letter, as the report counted them
            for i in range(n):
                rp.draw(6, 1, 6 * i)
            ctx.count(n, 2 * n)
        rp.end()

    def report(self, ctx) -> dict:
        return {"quads": self.quads}


def quad_vertices(quads: np.ndarray) -> np.ndarray:
    """(N, 12) quads -> (6N, 8) vertices (x, y, u, v, r, g, b, a): two triangles each."""
    corners = np.array([[0, 1], [2, 1], [0, 3], [0, 3], [2, 1], [2, 3]])  # (x index, y index)
    pos = np.stack([quads[:, corners[:, 0]], quads[:, corners[:, 1]]], -1)            # (N, 6, 2)
    uv = np.stack([quads[:, 4 + corners[:, 0]], quads[:, 4 + corners[:, 1]]], -1)
    col = np.broadcast_to(quads[:, None, 8:12], (len(quads), 6, 4))
    return np.ascontiguousarray(np.concatenate([pos, uv, col], -1).reshape(-1, 8), np.float32)
