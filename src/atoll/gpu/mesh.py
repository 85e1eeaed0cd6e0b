"""The scene's geometry on the GPU: indexed vertex buffers (lavapipe reuses shaded vertices only
for indexed draws), and the draw loop every geometry pass shares so their depths match exactly."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import wgpu

from ..scene.terrain import VERTEX_DTYPE

VERTEX_LAYOUT = {
    "array_stride": VERTEX_DTYPE.itemsize,
    "step_mode": "vertex",
    "attributes": [
        {"format": "float32x3", "offset": VERTEX_DTYPE.fields["position"][1], "shader_location": 0},
        {"format": "float32x3", "offset": VERTEX_DTYPE.fields["normal"][1], "shader_location": 1},
        {"format": "unorm8x4", "offset": VERTEX_DTYPE.fields["material"][1], "shader_location": 2},
    ],
}


@dataclass
class Mesh:
    vertices: object
    indices: object
    index_count: int


def upload_mesh(device, vertices: np.ndarray, indices: np.ndarray, label: str) -> Mesh:
    vb = device.create_buffer_with_data(label=f"{label}-vertices", data=vertices.tobytes(),
                                        usage=wgpu.BufferUsage.VERTEX)
    ib = device.create_buffer_with_data(label=f"{label}-indices", data=indices.astype(np.uint32).tobytes(),
                                        usage=wgpu.BufferUsage.INDEX)
    return Mesh(vb, ib, int(len(indices)))


def sea_mesh(extent: float, level: float = 0.0, n: int = 97) -> tuple[np.ndarray, np.ndarray]:
    """A flat grid at sea level (the ocean issue replaces it with its own surface).

    Cells grow quadratically away from the island (about 9 m at the centre, km at the rim): one
    20 km triangle would cost the rasteriser depth precision near the camera."""
    t = np.linspace(-1.0, 1.0, n)
    c = np.sign(t) * t * t * extent
    x, y = np.meshgrid(c, c)
    v = np.zeros(n * n, VERTEX_DTYPE)
    v["position"] = np.stack([x.ravel(), y.ravel(), np.full(n * n, level)], axis=1)
    v["normal"] = (0, 0, 1)
    v["material"] = (0, 0, 0, 255)
    jj, ii = np.mgrid[0:n - 1, 0:n - 1]
    a = (jj * n + ii).ravel()
    b, d = a + 1, a + n
    idx = np.stack([a, b, d + 1, a, d + 1, d], axis=1).ravel().astype(np.uint32)
    return v, idx


@dataclass
class SceneGpu:
    terrain: Mesh
    sea: Mesh

    def draw(self, ctx, rp) -> None:
        """Draw terrain patches chosen for this frame, then the sea (pipeline already set)."""
        rp.set_vertex_buffer(0, self.terrain.vertices)
        rp.set_index_buffer(self.terrain.indices, wgpu.IndexFormat.uint32)
        tris = 0
        for first, count in ctx.terrain_draws:
            rp.draw_indexed(count, 1, first, 0, 0)
            tris += count // 3
        rp.set_vertex_buffer(0, self.sea.vertices)
        rp.set_index_buffer(self.sea.indices, wgpu.IndexFormat.uint32)
        rp.draw_indexed(self.sea.index_count, 1, 0, 0, 0)
        ctx.count(draws=len(ctx.terrain_draws) + 1, triangles=tris + self.sea.index_count // 3)


def geometry_pipeline(ctx, module, label: str, color_format: str, depth_write: bool, depth_compare: str):
    """A render pipeline over the scene's vertex layout (shared by prepass, main pass, ...)."""
    depth_fmt = ctx.formats["depth"]
    return ctx.pipeline((label, depth_fmt), lambda: ctx.device.create_render_pipeline(
        label=label, layout="auto",
        vertex={"module": module, "entry_point": "vs_main", "buffers": [VERTEX_LAYOUT]},
        primitive={"topology": "triangle-list", "cull_mode": "back", "front_face": "ccw"},
        depth_stencil={"format": depth_fmt, "depth_write_enabled": depth_write, "depth_compare": depth_compare},
        fragment={"module": module, "entry_point": "fs_main", "targets": [{"format": color_format}]},
    ))


def frame_bind_group(ctx, pipeline):
    return ctx.device.create_bind_group(
        layout=pipeline.get_bind_group_layout(0),
        entries=[{"binding": 0, "resource": {"buffer": ctx.frame_buffer}}])
