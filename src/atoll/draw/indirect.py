"""Indexed draws replayed from an indirect buffer: each view of a frame (a pass, and its light
view's dynamic offsets) owns a slot of one INDIRECT buffer holding its draw records
(index_count, instance_count, first_index, base_vertex, first_instance), drawn with ONE
multi_draw_indexed_indirect call. A slot is rewritten only when its records change, so a still
camera uploads nothing; Python's cost per view is one comparison and one call, whatever the
number of draws."""

from __future__ import annotations

import numpy as np
import wgpu
from wgpu.backends.wgpu_native.extras import multi_draw_indexed_indirect

RECORD_BYTES = 20      # one indexed indirect draw: 5 x u32


class IndirectSlots:
    SLOTS = 32   # views per frame (camera passes, 5 cascades, cube faces, reflection); grows if needed

    def __init__(self, device, label: str, max_records: int):
        self.label = label
        self.slot_bytes = max(1, int(max_records)) * RECORD_BYTES
        self.buffer = None
        self._retired: list = []
        self._grow(device, self.SLOTS)

    def _grow(self, device, slots: int) -> None:
        # An older buffer may still be referenced by commands being recorded: keep it alive.
        self._retired = [self.buffer] if self.buffer is not None else []
        self.capacity = slots
        self.buffer = device.create_buffer(label=self.label, size=slots * self.slot_bytes,
                                           usage=wgpu.BufferUsage.INDIRECT | wgpu.BufferUsage.COPY_DST)
        self._slots: dict = {}       # (key, use within the frame) -> slot index
        self._written: dict = {}     # slot index -> the records' bytes last written there
        self._frame, self._uses = None, {}

    def draw(self, ctx, rp, key, records: np.ndarray) -> None:
        """Draw `records` ((n, 5) uint32, n >= 1, at most max_records) from the key's slot. A key
        drawn again in the same frame gets a slot of its own: queued buffer writes all land
        before the frame's commands run, so one slot cannot serve two record lists in a frame."""
        device = ctx.device
        if self._frame != ctx.frame:
            self._frame, self._uses = ctx.frame, {}
        n = self._uses.get(key, 0)
        self._uses[key] = n + 1
        key = (key, n)
        if key not in self._slots:
            if len(self._slots) == self.capacity:
                self._grow(device, 2 * self.capacity)
            self._slots[key] = len(self._slots)
        slot = self._slots[key]
        data = records.tobytes()
        offset = slot * self.slot_bytes
        if self._written.get(slot) != data:
            device.queue.write_buffer(self.buffer, offset, data)
            self._written[slot] = data
        multi_draw_indexed_indirect(rp, self.buffer, offset=offset, count=len(records))


def view_key(ctx, phase: str, view) -> tuple:
    """A view's slot key: the pass, the phase and its light view's dynamic offsets (cascades and
    cube faces share a pass)."""
    return (ctx.current, phase, tuple(view.group0[1]) if view.group0 is not None else ())
