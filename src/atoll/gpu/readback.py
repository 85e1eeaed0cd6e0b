"""Images read back without waiting: a ring of mappable buffers, each filled by a copy submitted
right after its frame, its map requested at once and completed by wgpu's poll thread, so that the
caller can encode and submit the next frame before it collects this one (two frames in flight).
Rows are padded to 256 bytes, as copies into buffers require."""

from __future__ import annotations

import numpy as np
import wgpu

from .textures import READABLE


class ReadbackRing:
    def __init__(self, device, slots: int = 2):
        self.device = device
        self.slots = slots
        self._buffers: list = [None] * slots   # (buffer, size) per slot
        self._next = 0

    def start(self, texture) -> "PendingImage":
        """Copy the texture (as the queue has it after everything submitted so far) into the
        next slot's buffer and request its map. The slot must have been collected since its
        last use (at most `slots` pending images at a time)."""
        fmt = str(texture.format)
        dtype, channels = READABLE[fmt]
        w, h = texture.size[0], texture.size[1]
        texel = np.dtype(dtype).itemsize * channels
        row = (w * texel + 255) // 256 * 256
        k = self._next
        self._next = (k + 1) % self.slots
        kept = self._buffers[k]
        if kept is None or kept[1] != row * h:
            buf = self.device.create_buffer(label=f"atoll-readback-{k}", size=row * h,
                                            usage=wgpu.BufferUsage.MAP_READ | wgpu.BufferUsage.COPY_DST)
            self._buffers[k] = kept = (buf, row * h)
        buf = kept[0]
        enc = self.device.create_command_encoder(label="atoll-readback")
        enc.copy_texture_to_buffer({"texture": texture, "mip_level": 0, "origin": (0, 0, 0)},
                                   {"buffer": buf, "offset": 0, "bytes_per_row": row, "rows_per_image": h}, (w, h, 1))
        self.device.queue.submit([enc.finish()])
        return PendingImage(buf, buf.map_async(wgpu.MapMode.READ, 0, row * h), (h, w, channels), dtype, row, texel)


class PendingImage:
    def __init__(self, buffer, promise, shape, dtype, row: int, texel: int):
        self.buffer, self.promise = buffer, promise
        self.shape, self.dtype, self.row, self.texel = shape, dtype, row, texel

    def result(self) -> np.ndarray:
        """Wait for the copy (if the GPU has not finished it yet) and return the (H, W, C) array."""
        self.promise.sync_wait()
        h, w, c = self.shape
        data = np.frombuffer(self.buffer.read_mapped(0, self.row * h), np.uint8).reshape(h, self.row)
        out = np.ascontiguousarray(data[:, :w * self.texel]).view(self.dtype).reshape(h, w, c).copy()
        self.buffer.unmap()
        return out
