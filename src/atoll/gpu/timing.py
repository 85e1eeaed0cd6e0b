"""GPU timestamps per frame-graph pass, where the adapter offers timestamp queries.

Each GPU pass (render or compute) that a frame-graph pass begins gets a begin/end pair; a pass's
GPU time is the sum over its GPU passes. One resolve and one readback per frame.
"""

from __future__ import annotations

import numpy as np

import wgpu


class GpuTimer:
    def __init__(self, device, capacity: int = 256):
        self.device = device
        self.capacity = capacity
        self.query_set = device.create_query_set(type="timestamp", count=capacity, label="atoll-timestamps")
        self.resolve_buf = device.create_buffer(
            size=capacity * 8, usage=wgpu.BufferUsage.QUERY_RESOLVE | wgpu.BufferUsage.COPY_SRC
        )
        self.owners: list[str] = []  # owner pass name per allocated pair

    def reset(self) -> None:
        self.owners = []

    def writes(self, owner: str) -> dict | None:
        """timestamp_writes for one GPU pass, or None once the query set is full."""
        i = len(self.owners)
        if 2 * i + 2 > self.capacity:
            return None
        self.owners.append(owner)
        return {
            "query_set": self.query_set,
            "beginning_of_pass_write_index": 2 * i,
            "end_of_pass_write_index": 2 * i + 1,
        }

    def resolve(self, encoder) -> None:
        n = 2 * len(self.owners)
        if n:
            encoder.resolve_query_set(self.query_set, 0, n, self.resolve_buf, 0)

    def read_ms(self) -> dict[str, float]:
        """Milliseconds per owner; call after the frame was submitted."""
        n = 2 * len(self.owners)
        if not n:
            return {}
        ticks = np.frombuffer(self.device.queue.read_buffer(self.resolve_buf, 0, n * 8), dtype=np.uint64)
        # Vulkan reports nanoseconds through wgpu; the period is folded in by wgpu-native.
        dur = (ticks[1::2].astype(np.int64) - ticks[0::2].astype(np.int64)).clip(min=0) / 1e6
        out: dict[str, float] = {}
        for owner, ms in zip(self.owners, dur):
            out[owner] = out.get(owner, 0.0) + float(ms)
        return out
