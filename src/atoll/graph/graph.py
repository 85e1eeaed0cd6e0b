"""The frame graph: validates the pass list, allocates resources, runs a frame, captures, times."""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import wgpu

from ..errors import AtollError, UsageError
from ..gpu.textures import is_depth, read_depth, read_texture, readable, texel_bytes
from ..gpu.timing import GpuTimer
from .context import FrameContext
from .pass_base import DEPTH_STENCIL, Pass, Tex


class GraphError(AtollError):
    """The pass list is inconsistent (a read with no earlier writer, two creators, ...)."""


class PassError(AtollError):
    """A GPU error raised while a pass set up or encoded: names the pass and the first cause line."""

    def __init__(self, pass_name: str, error: Exception, stage: str = "encode"):
        super().__init__(f"pass {pass_name} ({stage}): {self.first_cause(error)}")
        self.pass_name = pass_name

    @staticmethod
    def first_cause(error: Exception) -> str:
        """The line of wgpu's multi-line report that says what is wrong."""
        lines = [l.strip() for l in str(error).splitlines() if l.strip()]
        return next((l for l in reversed(lines) if not l.startswith(("In ", "Caused by", "Validation Error"))),
                    type(error).__name__)


@dataclass
class PassStats:
    name: str
    enabled: bool
    cpu_ms: float
    gpu_ms: float | None
    draws: int
    triangles: int
    sync_ms: float | None = None   # wall ms of the pass submitted alone and waited for (sync runs)

    def to_dict(self) -> dict:
        d = {"enabled": self.enabled, "cpu_ms": round(self.cpu_ms, 4),
             "gpu_ms": None if self.gpu_ms is None else round(self.gpu_ms, 4),
             "draw_calls": self.draws, "triangles": self.triangles}
        if self.sync_ms is not None:
            d["sync_ms"] = round(self.sync_ms, 4)
        return d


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
        # {pass: (resource, ...)}: copy those resources right after that pass runs, so a capture
        # can show a resource between its writers (the frame report); empty = no cost
        self.snapshot_after: dict[str, tuple[str, ...]] = {}
        self.snapshots: dict[tuple[str, str], object] = {}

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

    def _sized(self, ctx: FrameContext, width: int, height: int, overrides: dict | None):
        """(resource, format, w, h) of every resource at this output size, preset overrides applied."""
        for t in self.resources.values():
            if overrides and t.name in overrides:
                t = replace(t, **overrides[t.name])
            fmt = ctx.gpu.depth_format if t.format == DEPTH_STENCIL else t.format
            yield (t, fmt, *t.size(width, height))

    def texture_bytes(self, ctx: FrameContext, width: int, height: int, overrides: dict | None = None) -> int:
        """What allocate() would create, in bytes: checked against the adapter before allocating."""
        return sum(w * h * t.layers * texel_bytes(fmt) for t, fmt, w, h in self._sized(ctx, width, height, overrides))

    def allocate(self, ctx: FrameContext, width: int, height: int, overrides: dict | None = None) -> None:
        """(Re)create every resource for an output size and let each pass build its bindings.

        overrides: {resource: {"scale": s} or {"fixed": (w, h)}} from the quality preset."""
        ctx.width, ctx.height = width, height
        for tex in ctx.textures.values():
            tex.destroy()
        ctx.textures, ctx.formats = {}, {}
        for t, fmt, w, h in self._sized(ctx, width, height, overrides):
            usage = wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.COPY_DST
            if readable(fmt):
                usage |= wgpu.TextureUsage.COPY_SRC
            if t.storage:
                usage |= wgpu.TextureUsage.STORAGE_BINDING
            try:
                ctx.textures[t.name] = ctx.device.create_texture(
                    label=t.name, size=(w, h, t.layers), format=fmt, usage=usage)
            except Exception as e:  # out of memory or past a limit: one line naming the resource
                raise AtollError(f"cannot allocate {t.name} ({w}x{h}x{t.layers} {fmt}) at {width}x{height}: "
                                 f"{PassError.first_cause(e)}") from None
            ctx.formats[t.name] = fmt
        if ctx.timer is None and ctx.gpu.has("timestamp-query"):
            ctx.timer = GpuTimer(ctx.device)
        self.ctx = ctx
        for p in self.passes:
            if p.name not in self.disabled:
                ctx.current = p.name
                try:
                    p.setup(ctx)
                except AtollError:
                    raise
                except Exception as e:
                    raise PassError(p.name, e, "setup") from e
        ctx.current = ""

    def reload_pass(self, name: str) -> None:
        """Rebuild one pass's pipelines from its current WGSL (shader hot reload): drop what the
        pass cached through ctx.pipeline()/ctx.shader() and run its setup() again. If that fails
        (a compile error, a bad pipeline), the old cache entries come back and setup() runs on
        them, so the last good pipeline keeps running; the error is then raised to the caller."""
        ctx = self.ctx
        p = next((q for q in self.passes if q.name == name), None)
        if p is None:
            raise UsageError(f"no pass named {name!r}")
        if name in self.disabled or ctx is None:
            return
        old = ctx.forget(name)
        ctx.current = name
        try:
            p.setup(ctx)
        except Exception as e:
            ctx.restore(old, name)
            p.setup(ctx)
            raise e if isinstance(e, AtollError) else PassError(name, e, "setup") from e
        finally:
            ctx.current = ""

    # -- a frame --------------------------------------------------------------------------------

    def _clear_neutral(self, ctx: FrameContext, encoder, p: Pass) -> None:
        """A disabled pass leaves its created resources at their neutral value."""
        for t, layer in ((t, k) for t in p.creates for k in range(t.layers)):
            view = ctx.view(t.name, layer)
            if is_depth(ctx.formats[t.name]):
                att = {"view": view, "depth_clear_value": 1.0, "depth_load_op": "clear", "depth_store_op": "store"}
                if "stencil" in ctx.formats[t.name]:  # stencil ops on a depth-only format are an error
                    att.update(stencil_clear_value=0, stencil_load_op="clear", stencil_store_op="store")
                ctx.render_pass(encoder, color_attachments=[], depth_stencil_attachment=att).end()
            else:
                col = {"view": view, "clear_value": tuple(t.neutral), "load_op": "clear", "store_op": "store"}
                ctx.render_pass(encoder, color_attachments=[col]).end()

    def run(self, ctx: FrameContext, sync: bool = False) -> list[PassStats]:
        """Encode and submit one frame; returns per-pass statistics (waits for the GPU).

        sync=True submits every pass alone and waits for it: slower, but each pass's wall time
        (sync_ms) is then its own. On lavapipe, timestamps of compute passes can land in a later
        pass's window; sync_ms does not depend on them."""
        ctx.draws, ctx.triangles = {}, {}
        if ctx.timer:
            ctx.timer.reset()
        wall: dict[str, float] = {}
        try:
            buffers, cpu = self._encode(ctx, per_pass=sync, wall=wall if sync else None)
        except PassError:
            raise
        except Exception:
            # wgpu reports most validation errors only when an encoder is finished. Encode the
            # frame again with one encoder per pass, so that the error can name its pass. (One
            # encoder for the whole frame in the normal case: lavapipe's timestamps are only
            # trustworthy within one command buffer.)
            ctx.draws, ctx.triangles = {}, {}
            if ctx.timer:
                ctx.timer.reset()
            self._encode(ctx, per_pass=True)
            raise
        ctx.device.queue.submit(buffers)
        gpu = ctx.timer.read_ms() if ctx.timer else {}  # reading back waits for the frame
        ctx.last_gpu_ms = gpu  # the UI's timing overlay shows the previous frame's
        return [PassStats(p.name, p.name not in self.disabled, cpu[p.name],
                          gpu.get(p.name, 0.0) if ctx.timer else None,
                          ctx.draws.get(p.name, 0), ctx.triangles.get(p.name, 0), wall.get(p.name))
                for p in self.passes]

    def _snapshot(self, ctx: FrameContext, encoder, pass_name: str) -> None:
        for name in self.snapshot_after[pass_name]:
            src = ctx.textures[name]
            key = (pass_name, name)
            dst = self.snapshots.get(key)
            if dst is None or tuple(dst.size) != tuple(src.size):
                dst = ctx.device.create_texture(label=f"{name}@{pass_name}", size=src.size, format=src.format,
                                                usage=wgpu.TextureUsage.COPY_DST | wgpu.TextureUsage.COPY_SRC)
                self.snapshots[key] = dst
            encoder.copy_texture_to_texture({"texture": src}, {"texture": dst}, src.size)

    def _wait(self, ctx: FrameContext) -> None:
        """Block until the queue has finished everything submitted so far."""
        if getattr(self, "_fence", None) is None:
            self._fence = ctx.device.create_buffer(size=4, usage=wgpu.BufferUsage.COPY_SRC)
        ctx.device.queue.read_buffer(self._fence, 0, 4)

    def _encode(self, ctx: FrameContext, per_pass: bool, wall: dict | None = None):
        cpu: dict[str, float] = {}
        buffers = []
        encoder = None
        for p in self.passes:
            ctx.current = p.name
            t0 = time.perf_counter()
            try:
                if encoder is None:
                    encoder = ctx.device.create_command_encoder(label=p.name if per_pass else "frame")
                if p.name in self.disabled:
                    self._clear_neutral(ctx, encoder, p)
                else:
                    p.encode(ctx, encoder)
                if p.name in self.snapshot_after:
                    self._snapshot(ctx, encoder, p.name)
                if per_pass:
                    buffers.append(encoder.finish())
                    encoder = None
                if wall is not None:
                    t1 = time.perf_counter()
                    ctx.device.queue.submit(buffers)
                    buffers = []
                    self._wait(ctx)
                    wall[p.name] = (time.perf_counter() - t1) * 1e3
            except AtollError:
                raise
            except Exception as e:  # wgpu raises validation errors at the call or at finish()
                raise PassError(p.name, e) from e
            cpu[p.name] = (time.perf_counter() - t0) * 1e3
        ctx.current = ""
        if encoder is None:
            encoder = ctx.device.create_command_encoder(label="timestamps")
        if ctx.timer:
            ctx.timer.resolve(encoder)
        buffers.append(encoder.finish())
        return buffers, cpu

    def capture(self, name: str, layer: int = 0, after: str | None = None):
        """The resource's contents after the frame (its last writer) as a numpy array; one array
        layer of a layered resource. after=PASS: its snapshot right after that pass (snapshot_after)."""
        ctx = self.ctx
        if name not in ctx.textures:
            raise UsageError(f"no resource named {name!r} (resources: {', '.join(ctx.textures)})")
        if after is not None:
            if (after, name) not in self.snapshots:
                raise UsageError(f"no snapshot of {name!r} after pass {after!r}")
            return read_texture(ctx.device, self.snapshots[(after, name)], layer)
        if is_depth(ctx.formats[name]):
            return read_depth(ctx.device, ctx.textures[name], layer)
        if not readable(ctx.formats[name]):
            raise UsageError(f"resource {name!r} ({ctx.formats[name]}) cannot be read back")
        return read_texture(ctx.device, ctx.textures[name], layer)
