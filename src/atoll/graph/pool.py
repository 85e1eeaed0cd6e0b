"""Pooling of transient textures: a pass's scratch lives only while that pass encodes, so the
scratch of different passes with the same (format, size, layers, usage) can share one texture.
Within one pass each transient gets its own texture; the pool holds, per key, as many textures
as the pass that needs the most of them.

The pool also remembers which transient wrote each texture last, so a capture after the frame
can tell whether a transient's contents are still there (FrameGraph.capture).
"""

from __future__ import annotations

from ..gpu.textures import texel_bytes


class TexturePool:
    def __init__(self):
        self._textures: dict[tuple, list] = {}      # key -> [texture, ...]
        self._slots: dict[str, tuple] = {}          # transient -> (key, index)
        self._by_pass: dict[str, list[str]] = {}    # pass -> its transients
        self._next: dict[tuple[str, tuple], int] = {}
        self._holder: dict[tuple, str] = {}         # (key, index) -> transient written last

    def assign(self, pass_name: str, name: str, key: tuple) -> tuple:
        i = self._next.get((pass_name, key), 0)
        self._next[(pass_name, key)] = i + 1
        self._slots[name] = (key, i)
        self._by_pass.setdefault(pass_name, []).append(name)
        return key, i

    def take(self, ctx, pass_name: str, name: str, key: tuple, create):
        """The texture for a pass's transient, creating pool textures as needed."""
        key, i = self.assign(pass_name, name, key)
        textures = self._textures.setdefault(key, [])
        while len(textures) <= i:
            textures.append(create(ctx, f"pool:{key[0]}:{key[1]}x{key[2]}#{len(textures)}", key))
        return textures[i]

    def written(self, pass_name: str) -> None:
        for name in self._by_pass.get(pass_name, ()):
            self._holder[self._slots[name]] = name

    def holds(self, name: str) -> bool:
        """Whether a capture of `name` now reads its own contents (not pooled, or written last)."""
        slot = self._slots.get(name)
        return slot is None or self._holder.get(slot) == name

    def shares(self, a: str, b: str) -> bool:
        return a in self._slots and self._slots.get(a) == self._slots.get(b)

    def bytes(self) -> int:
        """Memory the pool holds (or would hold, for a pool only assigned)."""
        count: dict[tuple, int] = {}
        for key, i in self._slots.values():
            count[key] = max(count.get(key, 0), i + 1)
        return sum(n * w * h * layers * texel_bytes(fmt) for (fmt, w, h, layers, _), n in count.items())
