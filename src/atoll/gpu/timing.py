"""GPU timestamps per frame-graph pass, where the adapter offers timestamp queries.

Each GPU pass (render or compute) that a frame-graph pass begins gets a begin/end pair; a pass's
GPU time is the sum over its GPU passes. One resolve and one readback per frame.
"""

from __future__ import annotations

import numpy as np

import wgpu


def _map_read(buf, size: int):
    """buf.map_async for reading, without the empty command buffer wgpu-py (0.32) encodes and
    submits before every read map (its workaround for a map requested before the copy into the
    buffer was submitted; ~0.5 ms of Python and wgpu-native a frame here). Our map is requested
    right after the frame that copies into the buffer was submitted, which is what it waits for.
    wgpu-py's own mode name for that; a version without it takes the plain mode from then on."""
    global _NOSYNC
    if _NOSYNC:
        try:
            return buf.map_async("READ_NOSYNC", 0, size)
        except (KeyError, ValueError, TypeError, AttributeError):
            _NOSYNC = False
    return buf.map_async(wgpu.MapMode.READ, 0, size)


_NOSYNC = True


class GpuTimer:
    """Timestamp pairs per frame in a ring of `ring` slots (query set + readback buffer each).

    A frame's queries are resolved at its end into its slot's buffer, and the slot's map is
    requested right after the frame is submitted (`submitted`): wgpu's poll thread completes it
    once the GPU has finished that frame. read_ms(wait=True) waits for that map (the frame just
    submitted: single renders, benchmarks). wait=False reads the slot about to be reused instead,
    the frame submitted ring - 1 frames ago, whose map was requested back then: nothing waits
    unless the GPU is more than ring - 1 frames behind (`throttled` counts those waits, the ring
    being also how many frames may be in flight: the viewer, throughput, sequences). Mapping at
    read time would wait for the whole queue, this frame included (wgpu polls for the newest
    submission), which is why the request goes out a frame early."""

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
        self.maps: dict[int, object] = {}         # slot -> its readback's map promise (requested at submit)
        self.waits = 0                            # read_ms calls that waited for the current frame's slot
        self.throttled = 0                        # wait=False reads whose map had not completed yet
        self.frames = 0                           # frames submitted
        self.read_age = None                      # frames between the last read slot's map request and its read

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
        stale = self.maps.pop(self.slot, None)
        if stale is not None:   # a frame whose timings nobody read (waited-for frames in between): drop them
            stale[0].sync_wait()
            self.readback[self.slot].unmap()
        n = 2 * len(self.owners)
        if n:
            encoder.resolve_query_set(self.query_sets[self.slot], 0, n, self.resolve_buf, 0)
            encoder.copy_buffer_to_buffer(self.resolve_buf, 0, self.readback[self.slot], 0, n * 8)
        self.pending[self.slot] = list(self.owners)

    def submitted(self) -> None:
        """The frame's command buffers are submitted: request its slot's map now, so that it
        completes as the GPU finishes the frame, without anyone waiting for it."""
        self.frames += 1
        owners = self.pending.get(self.slot)
        if owners:
            promise = _map_read(self.readback[self.slot], len(owners) * 16)
            self.maps[self.slot] = (promise, self.frames)

    def read_ms(self, wait: bool = True) -> dict[str, float]:
        """Milliseconds per owner, after the frame was submitted: this frame's (wait=True) or
        the oldest frame in the ring's (wait=False; {} while the ring fills). Then the next
        frame takes the next slot."""
        slot = self.slot if wait else (self.slot + 1) % self.ring
        self.waits += int(wait)
        self.slot = (self.slot + 1) % self.ring
        owners = self.pending.pop(slot, None)
        promise, requested = self.maps.pop(slot, (None, None))
        if not owners or promise is None:
            return {}
        self.read_age = self.frames - requested
        if not wait and promise._state == "pending":   # the GPU is ring - 1 frames behind: throttle
            self.throttled += 1
        promise.sync_wait()
        buf = self.readback[slot]
        ticks = np.frombuffer(buf.read_mapped(0, len(owners) * 16), dtype=np.uint64).copy()
        buf.unmap()
        # Vulkan reports nanoseconds through wgpu; the period is folded in by wgpu-native.
        dur = (ticks[1::2].astype(np.int64) - ticks[0::2].astype(np.int64)).clip(min=0) / 1e6
        out: dict[str, float] = {}
        for owner, ms in zip(owners, dur):
            out[owner] = out.get(owner, 0.0) + float(ms)
        return out
