"""Some of the terrain's triangles, drawn from an index buffer of their own (the caustics' wet
triangles, the reflection's above the water).

Why: lavapipe sets up every triangle drawn, and shades its vertices, on one thread. A pass whose
fragments do nothing on part of a patch (the caustics on a dry flat beach, the reflection's
discard under the water) still pays for that part's triangles. The subset keeps the triangles,
vertices and order of the terrain drawable's buffers (terrain_buffers), so a depth-EQUAL pass
still meets the prepass's depth exactly; a view's (first, count) rows of those buffers map onto
the subset's buffer."""

from __future__ import annotations

import numpy as np
import wgpu

from .indirect import RECORD_BYTES, IndirectSlots
from .terrain import range_triangles


class TerrainSubset:
    def __init__(self, device, terrain, ranges, keep, label: str):
        """ranges: the (first, count) draw ranges a view may draw (whole patch LOD ranges);
        keep(z, nz) -> bool per triangle, from its vertices' heights and normal z ((m, 3))."""
        z = np.ascontiguousarray(terrain.vertices["position"][:, 2])
        nz = np.ascontiguousarray(terrain.vertices["normal"][:, 2])
        firsts, parts, masks = [], [], []
        for first, gpu_tri, scene_tri in range_triangles(terrain, set(map(tuple, ranges))):
            k = np.asarray(keep(z[scene_tri], nz[scene_tri]), bool)
            firsts.append(first)
            parts.append(gpu_tri[k])
            masks.append(k)
        self.firsts = np.asarray(firsts, np.int64)
        # per range its first triangle in the concatenated masks; per triangle there the count
        # kept before it: a range's rows [a, b) are [before[a], before[b]) of the subset
        self.start = np.concatenate([[0], np.cumsum([len(m) for m in masks])]).astype(np.int64)
        self.before = np.zeros(int(self.start[-1]) + 1, np.int32)   # 4 bytes a triangle of the ranges
        if masks:
            np.cumsum(np.concatenate(masks), out=self.before[1:])
        data = np.concatenate(parts).astype(np.uint32) if parts else np.zeros((0, 3), np.uint32)
        self.triangles = len(data)
        self.indices = device.create_buffer_with_data(
            label=f"{label}-indices", data=(data if len(data) else np.zeros(3, np.uint32)).tobytes(),
            usage=wgpu.BufferUsage.INDEX)
        self.label = label
        self._slots = None
        self._kept = None

    def records(self, fc: np.ndarray) -> np.ndarray:
        """(first, count) rows of the drawable's buffers (within the subset's ranges) -> indirect
        draw records (n, 5) of the subset, the empty ones left out."""
        fc = np.asarray(fc, np.int64).reshape(-1, 2)
        r = np.searchsorted(self.firsts, fc[:, 0], side="right") - 1
        if len(fc) and (r.min() < 0 or (fc.sum(1) > self.firsts[r] + 3 * np.diff(self.start)[r]).any()):
            raise ValueError(f"{self.label}: a row outside the subset's ranges")
        a = self.start[r] + (fc[:, 0] - self.firsts[r]) // 3
        lo, hi = self.before[a], self.before[a + fc[:, 1] // 3]
        n = hi > lo
        out = np.zeros((int(n.sum()), 5), np.uint32)
        out[:, 0], out[:, 1], out[:, 2] = 3 * (hi - lo)[n], 1, 3 * lo[n]
        return out

    def draw(self, ctx, rp, drawable, draws, key) -> int:
        """Draw a view's patch ranges (`draws`, whole ranges of the drawable) with the skirts the
        drawable would draw for them (the pass has set its pipeline and bind groups). Returns the
        triangles drawn."""
        draws = tuple(draws)
        if self._kept is None or self._kept[0] != draws:   # a still view: the same records
            fc = np.asarray(draws, np.int64).reshape(-1, 2)
            if drawable.skirts is not None and len(fc):
                fc = drawable.skirted(draws)
            records = self.records(fc)
            self._kept = (draws, records, int(records[:, 0].astype(np.int64).sum()) // 3)
        records, tris = self._kept[1], self._kept[2]
        if len(records):
            rp.set_vertex_buffer(0, drawable.terrain.vertices)
            rp.set_index_buffer(self.indices, wgpu.IndexFormat.uint32)
            if self._slots is None or self._slots.slot_bytes < len(records) * RECORD_BYTES:
                self._slots = IndirectSlots(ctx.device, f"{self.label}-indirect", max(len(records), 3 * drawable.patches))
            self._slots.draw(ctx, rp, key, records)
        ctx.count(draws=len(records), triangles=tris)
        return tris
