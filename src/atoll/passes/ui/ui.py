"""The UI (crysis-techniques.md section 27): the HUD drawn letter by letter from a font atlas,
alpha-blended onto the LDR image after the sun shafts, last in the frame.

The atlas is rasterised once per font size at start-up (font.py: Pillow's bundled FreeType
font, 1/36 of the screen height); the layout (hud.py) makes one textured quad per letter and per
rectangle, all in one vertex buffer rewritten each frame. As the report describes (~100 draw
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

import numpy as np

from ...graph import Pass
from .font import build_atlas
from .hud import hud_quads, timing_quads

FLOATS = 12  # per quad: rect, atlas rect, colour


class UiPass(Pass):
    name = "ui"
    purpose = "HUD: glyph quads from a font atlas, alpha-blended on the LDR image; timing overlay"
    modifies = ("ldr_color",)
    params = {"hud": 0, "timings": 0, "batch": 0}

    def __init__(self, layout=None):
        self.layout = layout
        self.quads = 0

    def setup(self, ctx) -> None:
        import wgpu

        size = max(10, round(ctx.height / 36))
        self.atlas = ctx.pipeline(("ui", "atlas", size), lambda: build_atlas(size))

        def upload():
            a = self.atlas.pixels
            tex = ctx.device.create_texture(label="font-atlas", size=(a.shape[1], a.shape[0], 1), format="r8unorm",
                                            usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST)
            ctx.device.queue.write_texture({"texture": tex, "mip_level": 0, "origin": (0, 0, 0)}, a.tobytes(),
                                           {"offset": 0, "bytes_per_row": a.shape[1], "rows_per_image": a.shape[0]},
                                           (a.shape[1], a.shape[0], 1))
            return tex

        tex = ctx.pipeline(("ui", "atlas-texture", size), upload)
        module = ctx.shader(__file__, "ui.wgsl")
        over = {"src_factor": "src-alpha", "dst_factor": "one-minus-src-alpha", "operation": "add"}
        keep = {"src_factor": "zero", "dst_factor": "one", "operation": "add"}
        self.pipeline = ctx.pipeline(self.name, lambda: ctx.device.create_render_pipeline(
            label=self.name, layout="auto",
            vertex={"module": module, "entry_point": "vs_main", "buffers": [{
                "array_stride": 8 * 4, "step_mode": "vertex", "attributes": [
                    {"format": "float32x2", "offset": 0, "shader_location": 0},
                    {"format": "float32x2", "offset": 8, "shader_location": 1},
                    {"format": "float32x4", "offset": 16, "shader_location": 2}]}]},
            primitive={"topology": "triangle-list"},
            fragment={"module": module, "entry_point": "fs_main",
                      "targets": [{"format": ctx.formats["ldr_color"], "blend": {"color": over, "alpha": keep}}]}))
        self.bind = ctx.device.create_bind_group(layout=self.pipeline.get_bind_group_layout(0), entries=[
            {"binding": 0, "resource": {"buffer": ctx.frame_buffer}},
            {"binding": 1, "resource": tex.create_view()}])
        self.vbuf = None

    def _quads(self, ctx) -> np.ndarray:
        p = ctx.inputs.params[self.name]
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

    def encode(self, ctx, encoder) -> None:
        import wgpu

        quads = self._quads(ctx)
        self.quads = len(quads)
        if not len(quads):
            return
        verts = quad_vertices(quads)
        if self.vbuf is None or self.vbuf.size < verts.nbytes:
            self.vbuf = ctx.device.create_buffer(label="ui-quads", size=max(verts.nbytes, 4096) * 2,
                                                 usage=wgpu.BufferUsage.VERTEX | wgpu.BufferUsage.COPY_DST)
        ctx.device.queue.write_buffer(self.vbuf, 0, verts.tobytes())
        rp = ctx.render_pass(encoder, color_attachments=[{"view": ctx.view("ldr_color"), "load_op": "load",
                                                          "store_op": "store"}])
        rp.set_pipeline(self.pipeline)
        rp.set_bind_group(0, self.bind)
        rp.set_vertex_buffer(0, self.vbuf)
        if ctx.inputs.params[self.name]["batch"]:
            rp.draw(6 * len(quads))
            ctx.count(1, 2 * len(quads))
        else:  # letter by letter, as the report counted them
            for i in range(len(quads)):
                rp.draw(6, 1, 6 * i)
            ctx.count(len(quads), 2 * len(quads))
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
