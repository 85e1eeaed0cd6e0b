"""The frame graph: validates the pass list, allocates resources, runs a frame, captures, times."""

from __future__ import annotations

import time
from dataclasses import dataclass

import wgpu

from ..errors import AtollError, UsageError
from ..gpu.textures import is_depth, read_depth, read_texture, readable
from ..gpu.timing import GpuTimer
from .context import FrameContext
from .pass_base import DEPTH_STENCIL, Pass, Tex


class GraphError(AtollError):
    """The pass list is inconsistent (a read with no earlier writer, two creators, ...)."""


@dataclass
class PassStats:
    name: str
    enabled: bool
    cpu_ms: float
    gpu_ms: float | None
    draws: int
    triangles: int

    def to_dict(self) -> dict:
        return {"enabled": self.enabled, "cpu_ms": round(self.cpu_ms, 4),
                "gpu_ms": None if self.gpu_ms is None else round(self.gpu_ms, 4),
                "draw_calls": self.draws, "triangles": self.triangles}


class FrameGraph:
    def __init__(self, passes: list[Pass], disabled: set[str] | frozenset = frozenset()):
        self.passes = list(passes)
        names = [p.name for p in self.passes]
        unknown = sorted(set(disabled) - set(names))
        if unknown:
            raise UsageError(f"--disable: unknown pass {unknown[0]!r} (passes: {', '.join(names)})")
        for p in self.passes:
            if p.required and p.name in disabled:
                raise UsageError(f"--disable: pass {p.name!r} produces the output and cannot be disabled")
        self.disabled = frozenset(disabled)
        self.resources: dict[str, Tex] = {}
        self.writers: dict[str, list[str]] = {}
        self._validate()
        self.ctx: FrameContext | None = None

    def _validate(self) -> None:
        for p in self.passes:
            for r in p.reads + p.modifies:
                if r not in self.resources:
                    raise GraphError(f"pass {p.name!r} reads {r!r}, which no earlier pass writes")
            for t in p.creates:
                if t.name in self.resources:
                    raise GraphError(f"pass {p.name!r} creates {t.name!r}, already created by "
                                     f"{self.writers[t.name][0]!r}")
                self.resources[t.name] = t
                self.writers[t.name] = [p.name]
            for r in p.modifies:
                self.writers[r].append(p.name)

    def describe(self) -> list[dict]:
        return [{"name": p.name, "purpose": p.purpose, "reads": list(p.reads),
                 "writes": [t.name for t in p.creates] + list(p.modifies),
                 "enabled": p.name not in self.disabled} for p in self.passes]

    # -- allocation ---------------------------------------------------------------------------

    def allocate(self, ctx: FrameContext, width: int, height: int) -> None:
        """(Re)create every resource for an output size and let each pass build its bindings."""
        ctx.width, ctx.height = width, height
        for tex in ctx.textures.values():
            tex.destroy()
        ctx.textures, ctx.formats = {}, {}
        for t in self.resources.values():
            fmt = ctx.gpu.depth_format if t.format == DEPTH_STENCIL else t.format
            usage = wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.COPY_DST
            if readable(fmt):
                usage |= wgpu.TextureUsage.COPY_SRC
            if t.storage:
                usage |= wgpu.TextureUsage.STORAGE_BINDING
            w, h = t.size(width, height)
            ctx.textures[t.name] = ctx.device.create_texture(
                label=t.name, size=(w, h, 1), format=fmt, usage=usage)
            ctx.formats[t.name] = fmt
        if ctx.timer is None and ctx.gpu.has("timestamp-query"):
            ctx.timer = GpuTimer(ctx.device)
        self.ctx = ctx
        for p in self.passes:
            if p.name not in self.disabled:
                ctx.current = p.name
                p.setup(ctx)
        ctx.current = ""

    # -- a frame --------------------------------------------------------------------------------

    def _clear_neutral(self, ctx: FrameContext, encoder, p: Pass) -> None:
        """A disabled pass leaves its created resources at their neutral value."""
        for t in p.creates:
            view = ctx.view(t.name)
            if is_depth(ctx.formats[t.name]):
                att = {"view": view, "depth_clear_value": 1.0, "depth_load_op": "clear", "depth_store_op": "store",
                       "stencil_clear_value": 0, "stencil_load_op": "clear", "stencil_store_op": "store"}
                ctx.render_pass(encoder, color_attachments=[], depth_stencil_attachment=att).end()
            else:
                col = {"view": view, "clear_value": tuple(t.neutral), "load_op": "clear", "store_op": "store"}
                ctx.render_pass(encoder, color_attachments=[col]).end()

    def run(self, ctx: FrameContext) -> list[PassStats]:
        """Encode and submit one frame; returns per-pass statistics (waits for the GPU)."""
        ctx.draws, ctx.triangles = {}, {}
        if ctx.timer:
            ctx.timer.reset()
        encoder = ctx.device.create_command_encoder(label="frame")
        cpu: dict[str, float] = {}
        for p in self.passes:
            ctx.current = p.name
            t0 = time.perf_counter()
            if p.name in self.disabled:
                self._clear_neutral(ctx, encoder, p)
            else:
                p.encode(ctx, encoder)
            cpu[p.name] = (time.perf_counter() - t0) * 1e3
        ctx.current = ""
        if ctx.timer:
            ctx.timer.resolve(encoder)
        ctx.device.queue.submit([encoder.finish()])
        gpu = ctx.timer.read_ms() if ctx.timer else {}  # reading back waits for the frame
        return [PassStats(p.name, p.name not in self.disabled, cpu[p.name],
                          gpu.get(p.name, 0.0) if ctx.timer else None,
                          ctx.draws.get(p.name, 0), ctx.triangles.get(p.name, 0)) for p in self.passes]

    def capture(self, name: str):
        """The resource's contents after the frame (its last writer) as a numpy array."""
        ctx = self.ctx
        if name not in ctx.textures:
            raise UsageError(f"no resource named {name!r} (resources: {', '.join(ctx.textures)})")
        if is_depth(ctx.formats[name]):
            return read_depth(ctx.device, ctx.textures[name])
        if not readable(ctx.formats[name]):
            raise UsageError(f"resource {name!r} ({ctx.formats[name]}) cannot be read back")
        return read_texture(ctx.device, ctx.textures[name])
