"""Full-screen compute passes: the common shape of most post effects.

Binding layout in the pass's WGSL: group 0, binding 0 = Frame uniforms, then one binding per
entry of `bindings` in order (resource names: sampled textures for reads, storage for writes).
One thread per pixel of the first created texture, in 8x8 workgroups.
"""

from __future__ import annotations

import re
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


class Dispatch:
    """One dispatch of a pass that needs several (bloom, luminance, sun shafts): a pipeline from a
    WGSL file beside the pass, a bind group and a grid of 8x8 groups (or `groups` as given).

    `resources` fill bindings 1, 2, ... in order (binding 0 is the Frame uniform, bound when the
    shader uses `frame.`: an "auto" layout holds only the bindings a shader uses): a resource name
    (its view), a GPUBuffer (whole buffer) or anything else wgpu takes as a binding resource (a
    sampler). Several Dispatches can share one compute pass: WebGPU orders them.
    """

    def __init__(self, ctx, pass_file: str, wgsl: str, resources: list, size: tuple[int, int] | str,
                 groups: tuple[int, int, int] | None = None, defines: dict | None = None):
        import wgpu

        module = ctx.shader(pass_file, wgsl, defines)
        key = ("dispatch", pass_file, wgsl, tuple(sorted((defines or {}).items())))
        self.pipeline = ctx.pipeline(key, lambda: ctx.device.create_compute_pipeline(
            label=f"{ctx.current}:{wgsl}", layout="auto", compute={"module": module, "entry_point": "main"}))
        from pathlib import Path

        from ..gpu.wgsl import load_wgsl

        code = re.sub(r"//[^\n]*", "", load_wgsl(Path(pass_file).resolve().parent / wgsl, defines).code)
        uses_frame = re.search(r"\bframe\.", code) is not None
        entries = [{"binding": 0, "resource": {"buffer": ctx.frame_buffer}}] if uses_frame else []
        for i, r in enumerate(resources, 1):
            if isinstance(r, str):
                r = ctx.view(r)
            elif isinstance(r, wgpu.GPUBuffer):
                r = {"buffer": r}
            entries.append({"binding": i, "resource": r})
        self.bind = ctx.device.create_bind_group(layout=self.pipeline.get_bind_group_layout(0), entries=entries)
        if isinstance(size, str):
            size = ctx.size_of(size)
        self.grid = groups or ctx.groups(*size)

    def run(self, cp) -> None:
        cp.set_pipeline(self.pipeline)
        cp.set_bind_group(0, self.bind)
        cp.dispatch_workgroups(*self.grid)


def linear_sampler(ctx, u: str = "clamp-to-edge", v: str = "clamp-to-edge"):
    """A bilinear sampler with the given address modes, shared by the passes (cached on the context)."""
    return ctx.pipeline(("sampler", "linear", u, v), lambda: ctx.device.create_sampler(
        mag_filter="linear", min_filter="linear", address_mode_u=u, address_mode_v=v))


def uniform_buffer(ctx, label: str, data: bytes):
    """A small uniform buffer, created once per label and rewritten with `data` (16-byte multiple)."""
    import wgpu

    buf = ctx.pipeline(("uniform", label, len(data)), lambda: ctx.device.create_buffer(
        label=label, size=len(data), usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST))
    ctx.device.queue.write_buffer(buf, 0, data)
    return buf
