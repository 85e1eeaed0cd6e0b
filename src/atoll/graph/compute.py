"""Full-screen compute passes: the common shape of most post effects.

Binding layout in the pass's WGSL: group 0, binding 0 = Frame uniforms, then one binding per
entry of `bindings` in order (resource names: sampled textures for reads, storage for writes).
One thread per pixel of the first created texture, in 8x8 workgroups.
"""

from __future__ import annotations

import sys

from .pass_base import Pass


class ComputePass(Pass):
    wgsl: str = ""
    bindings: tuple[str, ...] = ()

    def _file(self) -> str:
        return sys.modules[type(self).__module__].__file__

    def setup(self, ctx) -> None:
        self.pipeline = ctx.pipeline(self.name, lambda: ctx.device.create_compute_pipeline(
            label=self.name, layout="auto",
            compute={"module": ctx.shader(self._file(), self.wgsl), "entry_point": "main"}))
        entries = [{"binding": 0, "resource": {"buffer": ctx.frame_buffer}}]
        entries += [{"binding": i, "resource": ctx.view(n)} for i, n in enumerate(self.bindings, 1)]
        self.bind = ctx.device.create_bind_group(layout=self.pipeline.get_bind_group_layout(0), entries=entries)
        self.grid = ctx.groups(*ctx.size_of(self.creates[0].name if self.creates else self.modifies[0]))

    def encode(self, ctx, encoder) -> None:
        cp = ctx.compute_pass(encoder)
        cp.set_pipeline(self.pipeline)
        cp.set_bind_group(0, self.bind)
        cp.dispatch_workgroups(*self.grid)
        cp.end()
