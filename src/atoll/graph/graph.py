"""The frame graph: validates the pass list, allocates resources, runs a frame, captures, times."""

from __future__ import annotations

import time
from dataclasses import dataclass

import wgpu

from ..errors import AtollError, UsageError
from ..gpu.textures import is_depth, read_depth, read_texture, readable, texel_bytes
from ..gpu.timing import GpuTimer
from .bindings import BoundProgram
from .context import FrameContext
from .pass_base import DEPTH_STENCIL, Pass, Tex
from .pool import TexturePool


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
    sync_cpu_ms: float | None = None   # the same run's process CPU ms (all threads: lavapipe's too)

    def to_dict(self) -> dict:
        d = {"enabled": self.enabled, "cpu_ms": round(self.cpu_ms, 4),
             "gpu_ms": None if self.gpu_ms is None else round(self.gpu_ms, 4),
             "draw_calls": self.draws, "triangles": self.triangles}
        if self.sync_ms is not None:
            d["sync_ms"] = round(self.sync_ms, 4)
        if self.sync_cpu_ms is not None:
            d["sync_cpu_ms"] = round(self.sync_cpu_ms, 4)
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
        self.objects: dict[str, object] = {}          # Obj resources by name
        self.writers: dict[str, list[str]] = {}
        self.owner: dict[str, Pass] = {}              # resource -> the pass that creates it
        self.transient: set[str] = set()              # resources private to their pass (pooled)
        self._validate()
        self.ctx: FrameContext | None = None
        self.programs: dict[tuple[str, str], BoundProgram] = {}
        # Keep every transient in a texture of its own (no pooling), so each can be captured
        # after the frame: `atoll capture`, the frame report and tests that look at scratch.
        self.keep_transients = False
        self.pool: TexturePool | None = None
        self._copies: dict[str, object] = {}          # resource -> its pre-pass copy (Modify copy=True)
        self._size_key = None
        # {pass: (resource, ...)}: copy those resources right after that pass runs, so a capture
        # can show a resource between its writers (the frame report); empty = no cost
        self.snapshot_after: dict[str, tuple[str, ...]] = {}
        self.snapshots: dict[tuple[str, str], object] = {}
        self._neutral: dict[str, tuple] = {}          # inactive pass -> ids of the textures it cleared
        self._neutral_held: dict[str, tuple] = {}
        self._variant_lists: dict[str, tuple] = {}    # pass -> its bound programs with variants

    def _validate(self) -> None:
        for p in self.passes:
            optional = p.optional_reads
            for r in p.reads + p.modified:
                if r not in self.resources and r not in self.objects and r not in optional:
                    raise GraphError(f"pass {p.name!r} reads {r!r}, which no earlier pass writes")
            for t in tuple(p.creates) + tuple(p.creates_objects):
                if t.name in self.writers:
                    raise GraphError(f"pass {p.name!r} creates {t.name!r}, already created by "
                                     f"{self.writers[t.name][0]!r}")
                (self.resources if isinstance(t, Tex) else self.objects)[t.name] = t
                self.writers[t.name] = [p.name]
                self.owner[t.name] = p
            self.transient.update(t.name for t in getattr(p, "transients", ()))
            for r in p.modified:
                self.writers[r].append(p.name)
        later = {t.name: p.name for p in self.passes for t in tuple(p.creates) + tuple(p.creates_objects)}
        for i, p in enumerate(self.passes):
            for r in p.optional_reads:
                writer = later.get(r)
                if writer is not None and writer != p.name and writer not in [q.name for q in self.passes[:i]]:
                    raise GraphError(f"pass {p.name!r} reads {r!r}, which pass {writer!r} creates only after it")
        read_elsewhere = {r for p in self.passes for r in p.reads + p.modified if p is not self.owner.get(r)}
        shared = sorted(self.transient & read_elsewhere)
        if shared:
            raise GraphError(f"transient {shared[0]!r} of pass {self.owner[shared[0]].name!r} is read by another "
                             f"pass: declare it as an output")

    def describe(self) -> list[dict]:
        return [{"name": p.name, "purpose": p.purpose, "reads": list(p.reads),
                 "writes": [t.name for t in p.creates] + [o.name for o in p.creates_objects] + list(p.modified),
                 "enabled": p.name not in self.disabled} for p in self.passes]

    # -- allocation ---------------------------------------------------------------------------

    def _sized(self, ctx: FrameContext, width: int, height: int):
        """(resource, format, w, h) of every resource at this output size, with the settings in force."""
        for t in self.resources.values():
            fmt = ctx.gpu.depth_format if t.format == DEPTH_STENCIL else t.format
            yield (t, fmt, *t.size(width, height, ctx.inputs.params.get(self.owner[t.name].name, {})))

    def size_of(self, name: str, width: int, height: int) -> tuple[int, int]:
        """A texture resource's size at an output size, with its creator's settings in force."""
        return self.resources[name].size(width, height, self.ctx.inputs.params.get(self.owner[name].name, {}))

    def _pooled(self, t: Tex) -> bool:
        return t.name in self.transient and not self.keep_transients and self.owner[t.name].name not in self.disabled

    def texture_bytes(self, ctx: FrameContext, width: int, height: int) -> int:
        """What allocate() would create, in bytes (pooled transients counted once per pool
        texture, copies of modified resources included): checked against the adapter first."""
        sized = list(self._sized(ctx, width, height))
        own = sum(w * h * t.layers * texel_bytes(fmt) for t, fmt, w, h in sized if not self._pooled(t))
        pool = TexturePool()
        for t, fmt, w, h in sized:
            if self._pooled(t):
                pool.assign(self.owner[t.name].name, t.name, (fmt, w, h, t.layers, t.storage))
        copies = {self._copy_key(r, sized) for r in self._copied()}
        return own + pool.bytes() + sum(w * h * n * texel_bytes(f) for f, w, h, n in copies)

    def _copied(self) -> list[str]:
        return sorted({r for p in self.passes if p.name not in self.disabled for r in p.copied})

    @staticmethod
    def _copy_key(name: str, sized) -> tuple:
        t, fmt, w, h = next(x for x in sized if x[0].name == name)
        return fmt, w, h, t.layers

    def allocate(self, ctx: FrameContext, width: int, height: int) -> None:
        """(Re)create every resource for an output size and let each pass build its bindings."""
        ctx.width, ctx.height = width, height
        ctx.graph = self
        destroyed = set()
        for tex in list(ctx.textures.values()) + list(self._copies.values()):
            if id(tex) not in destroyed:
                destroyed.add(id(tex))
                tex.destroy()
        ctx.textures, ctx.formats, self._copies = {}, {}, {}
        ctx.pass_descriptors.clear()   # descriptors over the old textures' views
        sized = list(self._sized(ctx, width, height))
        self.pool = TexturePool()
        for t, fmt, w, h in sized:
            storage = t.storage
            if self._pooled(t):
                ctx.textures[t.name] = self.pool.take(ctx, self.owner[t.name].name, t.name,
                                                      (fmt, w, h, t.layers, storage), self._create)
            else:
                ctx.textures[t.name] = self._create(ctx, t.name, (fmt, w, h, t.layers, storage))
            ctx.formats[t.name] = fmt
        for r in self._copied():
            fmt, w, h, layers = self._copy_key(r, sized)
            self._copies[r] = self._create(ctx, f"{r}_before", (fmt, w, h, layers, False))
        self._size_key = self.size_key(ctx, width, height)
        if ctx.timer is None and ctx.gpu.has("timestamp-query"):
            ctx.timer = GpuTimer(ctx.device)
        self.ctx = ctx
        for p in self.passes:
            if p.name not in self.disabled:
                self._setup(ctx, p)
        ctx.current = ""

    def size_key(self, ctx: FrameContext, width: int, height: int) -> tuple:
        """What the allocation depends on: a change (a new size, a setting that scales a
        texture, capture mode) means allocate() again."""
        return (width, height, self.keep_transients,
                tuple((t.name, fmt, w, h) for t, fmt, w, h in self._sized(ctx, width, height)))

    def needs_allocation(self, ctx: FrameContext, width: int, height: int) -> bool:
        # the sizes follow the settings in force: the same params object (api.py keeps it while
        # nothing changed) at the same size needs no new look
        quick = (width, height, self.keep_transients, ctx.inputs.params)
        kept = getattr(self, "_quick", None)
        if self.ctx is ctx and kept is not None and kept[:3] == quick[:3] and kept[3] is quick[3]:
            return False
        stale = self.ctx is not ctx or self._size_key != self.size_key(ctx, width, height)
        self._quick = None if stale else quick
        return stale

    @staticmethod
    def _create(ctx: FrameContext, label: str, key: tuple):
        fmt, w, h, layers, storage = key
        usage = wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.COPY_DST
        if readable(fmt) or not is_depth(fmt):
            usage |= wgpu.TextureUsage.COPY_SRC
        if storage:
            usage |= wgpu.TextureUsage.STORAGE_BINDING
        try:
            return ctx.device.create_texture(label=label, size=(w, h, layers), format=fmt, usage=usage)
        except Exception as e:  # out of memory or past a limit: one line naming the resource
            raise AtollError(f"cannot allocate {label} ({w}x{h}x{layers} {fmt}) at {ctx.width}x{ctx.height}: "
                             f"{PassError.first_cause(e)}") from None

    def copy_texture(self, ctx: FrameContext, name: str):
        """The texture holding `name` as it was before the pass that modifies it with copy=True."""
        return self._copies[name]

    def _setup(self, ctx: FrameContext, p: Pass) -> None:
        ctx.current = p.name
        self._variant_lists.pop(p.name, None)
        try:
            for prog_name, program in p.programs.items():
                bound = BoundProgram(p, prog_name, program)
                bound.build(ctx)
                self.programs[(p.name, prog_name)] = bound
            p.setup(ctx)
        except AtollError:
            raise
        except Exception as e:
            raise PassError(p.name, e, "setup") from e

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
        old = ctx.cache.forget(name)
        try:
            self._setup(ctx, p)
        except Exception as e:
            ctx.cache.restore(old, name)
            self._setup(ctx, p)
            raise e if isinstance(e, AtollError) else PassError(name, e, "setup") from e
        finally:
            ctx.current = ""

    # -- a frame --------------------------------------------------------------------------------

    def _clear_neutral(self, ctx: FrameContext, encoder, p: Pass) -> None:
        """A disabled or inactive pass leaves its created resources at their neutral value (its
        pooled scratch holds nothing anyone reads, and is left as it is)."""
        p.neutralised(ctx)
        for o in p.creates_objects:
            ctx.put(o.name, o.neutral())
        own = tuple(ctx.textures[t.name] for t in p.creates if not self._pooled(t))
        # Cleared on an earlier frame, the same textures, and no other pass writes them: they
        # still hold their neutral values (a pass off frame after frame clears once).
        if own and self._neutral.get(p.name) == tuple(map(id, own)) and all(
                self.writers[t.name] == [p.name] for t in p.creates if not self._pooled(t)):
            return
        self._neutral[p.name] = tuple(map(id, own))
        self._neutral_held[p.name] = own   # held, so that the ids stay theirs
        for t, layer in ((t, k) for t in p.creates if not self._pooled(t) for k in range(t.layers)):
            view = ctx.view(t.name, layer)
            if is_depth(ctx.formats[t.name]):
                att = {"view": view, "depth_clear_value": 1.0, "depth_load_op": "clear", "depth_store_op": "store"}
                if "stencil" in ctx.formats[t.name]:  # stencil ops on a depth-only format are an error
                    att.update(stencil_clear_value=0, stencil_load_op="clear", stencil_store_op="store")
                ctx.render_pass(encoder, color_attachments=[], depth_stencil_attachment=att).end()
            else:
                col = {"view": view, "clear_value": tuple(t.neutral), "load_op": "clear", "store_op": "store"}
                ctx.render_pass(encoder, color_attachments=[col]).end()

    def run(self, ctx: FrameContext, sync: bool = False, wait: bool = True) -> list[PassStats]:
        """Encode and submit one frame; returns per-pass statistics.

        wait=True reads this frame's GPU timestamps (waits for the GPU); wait=False does not wait:
        the stats' gpu_ms are then None and ctx.last_gpu_ms holds an earlier frame's (gpu/timing.py).

        sync=True submits every pass alone and waits for it: slower, but each pass's wall time
        (sync_ms) is then its own. On lavapipe, timestamps of compute passes can land in a later
        pass's window; sync_ms does not depend on them."""
        ctx.draws, ctx.triangles = {}, {}
        ctx.frame += 1
        if ctx.timer:
            ctx.timer.reset()
        wall: dict[str, tuple[float, float]] = {}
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
        wait = wait or sync
        if ctx.timer:
            ctx.timer.submitted()
        gpu = ctx.timer.read_ms(wait) if ctx.timer else {}
        if gpu or wait:
            ctx.last_gpu_ms = gpu  # the UI's timing overlay shows the previous frame's
        return [PassStats(p.name, p.name not in self.disabled, cpu[p.name],
                          gpu.get(p.name, 0.0) if ctx.timer and wait else None,
                          ctx.draws.get(p.name, 0), ctx.triangles.get(p.name, 0), *wall.get(p.name, (None, None)))
                for p in self.passes]

    def _variants(self, p: Pass) -> tuple:
        """The pass's programs whose defines follow settings (the only ones that can go stale),
        listed at its setup (the one place programs are bound)."""
        kept = self._variant_lists.get(p.name)
        if kept is None:
            kept = self._variant_lists[p.name] = tuple(
                b for b in (self.programs[(p.name, n)] for n in p.programs) if callable(b.program.defines))
        return kept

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

    def wait(self, ctx: FrameContext) -> None:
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
                    for bound in self._variants(p):
                        if bound.stale(ctx):      # a setting that selects a shader variant changed
                            bound.build(ctx)
                    p.update(ctx)
                    if not p.active(ctx):
                        self._clear_neutral(ctx, encoder, p)
                    else:
                        for r in p.copied:
                            src = ctx.textures[r]
                            ctx.pass_descriptors.copy_texture(encoder, src, self._copies[r], src.size)
                        p.encode(ctx, encoder)
                        self._neutral.pop(p.name, None)
                        if self.pool is not None:
                            self.pool.written(p.name)
                if p.name in self.snapshot_after:
                    self._snapshot(ctx, encoder, p.name)
                if per_pass:
                    buffers.append(encoder.finish())
                    encoder = None
                if wall is not None:
                    t1, c1 = time.perf_counter(), time.process_time()
                    ctx.device.queue.submit(buffers)
                    buffers = []
                    self.wait(ctx)
                    wall[p.name] = ((time.perf_counter() - t1) * 1e3, (time.process_time() - c1) * 1e3)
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
        if after is None and self.pool is not None and not self.pool.holds(name):
            raise UsageError(f"{name!r} is scratch of pass {self.owner[name].name!r}, pooled with other passes' "
                             f"scratch and overwritten since: capture it with Renderer(keep_transients=True) "
                             f"(atoll capture does)")
        if after is not None:
            if (after, name) not in self.snapshots:
                raise UsageError(f"no snapshot of {name!r} after pass {after!r}")
            return read_texture(ctx.device, self.snapshots[(after, name)], layer)
        if is_depth(ctx.formats[name]):
            return read_depth(ctx.device, ctx.textures[name], layer)
        if not readable(ctx.formats[name]):
            raise UsageError(f"resource {name!r} ({ctx.formats[name]}) cannot be read back")
        return read_texture(ctx.device, ctx.textures[name], layer)
