"""GPU timestamps per frame-graph pass, where the adapter offers timestamp queries.

Each GPU pass (render or compute) that a frame-graph pass begins gets a begin/end pair; a pass's
GPU time is the sum over its GPU passes. One resolve and one readback per frame.
"""

from __future__ import annotations

import numpy as np

import wgpu


class GpuTimer:
    """Timestamp pairs per frame in a ring of `ring` slots (query set + readback buffer each).

    A frame's queries are resolved at its end into its slot's buffer. read_ms(wait=True) maps
    that slot right after the submit (waits for the frame: single renders, benchmarks);
    wait=False reads the slot about to be reused instead, the frame submitted ring - 1 frames
    ago, which a GPU has long finished: nothing inside a frame waits (the viewer, throughput)."""

    def __init__(self, device, capacity: int = 256, ring: int = 3):
        self.device = device
        self.capacity = capacity
        self.ring = ring
        self.query_sets = [device.create_query_set(type="timestamp", count=capacity, label=f"atoll-timestamps-{i}")
                           for i in range(ring)]
        self.resolve_buf = device.create_buffer(
            size=capacity * 8, usage=wgpu.BufferUsage.QUERY_RESOLVE | wgpu.BufferUsage.COPY_SRC)
        self.readback = [device.create_buffer(size=capacity * 8, label=f"atoll-timestamps-read-{i}",
                                              usage=wgpu.BufferUsage.MAP_READ | wgpu.BufferUsage.COPY_DST)
                         for i in range(ring)]
        self.slot = 0
        self.owners: list[str] = []               # owner pass name per allocated pair, this frame
        self.pending: dict[int, list[str]] = {}   # slot -> owners of the frame resolved into it
        self.waits = 0                            # read_ms calls that mapped the current frame's slot

    def reset(self) -> None:
        self.owners = []

    def writes(self, owner: str) -> dict | None:
        """timestamp_writes for one GPU pass, or None once the query set is full."""
        i = len(self.owners)
        if 2 * i + 2 > self.capacity:
            return None
        self.owners.append(owner)
        return {
            "query_set": self.query_sets[self.slot],
            "beginning_of_pass_write_index": 2 * i,
            "end_of_pass_write_index": 2 * i + 1,
        }

    def resolve(self, encoder) -> None:
        n = 2 * len(self.owners)
        if n:
            encoder.resolve_query_set(self.query_sets[self.slot], 0, n, self.resolve_buf, 0)
            encoder.copy_buffer_to_buffer(self.resolve_buf, 0, self.readback[self.slot], 0, n * 8)
        self.pending[self.slot] = list(self.owners)

    def read_ms(self, wait: bool = True) -> dict[str, float]:
        """Milliseconds per owner, after the frame was submitted: this frame's (wait=True) or
        the oldest frame in the ring's (wait=False; {} while the ring fills). Then the next
        frame takes the next slot."""
        slot = self.slot if wait else (self.slot + 1) % self.ring
        self.waits += int(wait)
        self.slot = (self.slot + 1) % self.ring
        owners = self.pending.pop(slot, None)
        if not owners:
            return {}
        buf = self.readback[slot]
        buf.map_sync(wgpu.MapMode.READ, 0, len(owners) * 16)
        ticks = np.frombuffer(buf.read_mapped(0, len(owners) * 16), dtype=np.uint64).copy()
        buf.unmap()
        # Vulkan reports nanoseconds through wgpu; the period is folded in by wgpu-native.
        dur = (ticks[1::2].astype(np.int64) - ticks[0::2].astype(np.int64)).clip(min=0) / 1e6
        out: dict[str, float] = {}
        for owner, ms in zip(self.owners, dur):
            out[owner] = out.get(owner, 0.0) + float(ms)
        return out
