"""A pass's declared programs made real: shader modules with their generated binding blocks,
bind group layouts, pipelines, and bind groups that are rebuilt only when an object they refer
to changes (a resized texture, a new buffer), never per frame otherwise."""

from __future__ import annotations

from pathlib import Path

import wgpu

from ..gpu.wgsl import BINDINGS_LINE, compile_source, load_wgsl, wgsl_files
from .declare import (STAGES, Compute, DeclarationError, Fullscreen, Program, Slot, _STORAGE_KIND,
                      _BUFFER_TYPE, check_no_hand_bindings, check_shader, generate_block, layout_entry,
                      sample_type, texture_wgsl)


_PLAN_CODES = {"frame": 0, "settings": 1, "buffer": 2, "sampler": 3}   # else a texture: 4 a copy, 5 by name


def _same(kept: tuple | None, now: tuple) -> bool:
    """By identity: an id() can come back for a new object once the old one is freed. The GPU
    objects define no __eq__, so the tuples' own comparison (in C) is by identity."""
    return kept is not None and kept == now


class BoundProgram:
    """One program of one pass on the device."""

    def __init__(self, owner, name: str, program: Program):
        self.owner, self.name, self.program = owner, name, program
        self.path = Path(owner.source_file()).resolve().parent / program.wgsl
        self.stage = "compute" if isinstance(program, Compute) else "render"
        self.slots: list[Slot] = []
        self.module = self.layout = self.pipeline_layout = self.pipeline = None
        self._bind = None
        self._bind_key: tuple | None = None
        self._plan: tuple | None = None   # _objects' per-slot lookups, made once per build
        self._defines_key = None
        self.key: tuple = ()   # what the module and layouts were built from: part of the cache key of
                               # pipelines a pass builds from them (geometry, several entry points)

    # -- resolution ------------------------------------------------------------------------------

    def resolve(self, ctx) -> list[Slot]:
        p, vis = self.owner, STAGES[self.stage]
        filterable = ctx.gpu.has("float32-filterable")
        slots, n = [], 1
        for use in self.program.use_list():
            name = use.name
            kind = p.resource_kind(name)
            if kind is None:
                raise DeclarationError(f"pass {p.name}: {self.program.wgsl} uses {name!r}, which the pass does "
                                       f"not declare (inputs, outputs, transients, modifies, buffers, samplers)")
            if kind == "frame":
                slots.append(Slot(use, "frame", 0, "", layout_entry(0, vis, "buffer", type="uniform")))
                continue
            b, n = n, n + 1
            decl = f"@group(0) @binding({b}) var"
            if kind == "settings":
                slots.append(Slot(use, kind, b, f"{decl}<uniform> {use.var}: Settings;",
                                  layout_entry(b, vis, "buffer", type="uniform")))
            elif kind == "buffer":
                buf = p.buffer_decl(name)
                # read-only storage is visible to vertex stages too (instance tables); read-write
                # storage only to fragment stages, as WebGPU allows
                v = vis if buf.kind != "storage_rw" or self.stage == "compute" else wgpu.ShaderStage.FRAGMENT
                extra = {"has_dynamic_offset": True} if buf.dynamic else {}
                slots.append(Slot(use, kind, b, f"{decl}<{_STORAGE_KIND[buf.kind]}> {use.var}: {buf.wgsl};",
                                  layout_entry(b, v, "buffer", type=_BUFFER_TYPE[buf.kind], **extra)))
            elif kind == "sampler":
                s = p.sampler_decl(name)
                stype = "comparison" if s.compare else ("filtering" if s.filter == "linear" else "non-filtering")
                slots.append(Slot(use, kind, b, f"{decl} {use.var}: {'sampler_comparison' if s.compare else 'sampler'};",
                                  layout_entry(b, vis, "sampler", type=stype)))
            else:  # a texture
                fmt, layers = ctx.texture_format(p, name), ctx.texture_layers(p, name)
                dim = "2d-array" if layers > 1 else "2d"
                if use.write:
                    arr = "_array" if layers > 1 else ""
                    slots.append(Slot(use, "storage", b,
                                      f"{decl} {use.var}: texture_storage_2d{arr}<{fmt}, write>;",
                                      layout_entry(b, STAGES[self.stage] & ~wgpu.ShaderStage.VERTEX,
                                                   "storage_texture", access="write-only", format=fmt,
                                                   view_dimension=dim)))
                else:
                    image = next((i for i in p.images if i.name == name), None)
                    wgsl = texture_wgsl(fmt, layers, use.wgsl or (image.wgsl if image else ""))
                    if "_array" in wgsl:   # an array type bound over a one-layer texture
                        dim = "2d-array"
                    slots.append(Slot(use, "texture", b, f"{decl} {use.var}: {wgsl};",
                                      layout_entry(b, vis, "texture", sample_type=sample_type(fmt, wgsl, filterable),
                                                   view_dimension=dim, multisampled=False)))
        return slots

    # -- building --------------------------------------------------------------------------------

    def defines(self, ctx) -> dict:
        d = self.program.defines
        return dict(d(self.owner, ctx) if callable(d) else (d or {}))

    def build(self, ctx) -> None:
        """Resolve, generate, check and compile; cached on the device by everything it depends on."""
        p = self.owner
        defines = self.defines(ctx)
        self.slots = self.resolve(ctx)
        sig = tuple((s.wgsl, repr(s.layout)) for s in self.slots)
        key = ("program", p.name, self.name, str(self.path), tuple(sorted(defines.items())), sig)
        self._defines_key = tuple(sorted(defines.items()))
        self.key = key
        uses_frame = any(s.kind == "frame" for s in self.slots)

        def compile_module():
            template = load_wgsl(self.path)
            if not any(line.strip() == BINDINGS_LINE for line in template.code.splitlines()):
                raise DeclarationError(f"pass {p.name}: {self.path.name} has no '{BINDINGS_LINE}' line for "
                                       f"its generated bindings")
            check_no_hand_bindings(p.name, template, uses_frame)
            check_shader(p.name, self.path, template.code, self.slots)
            block = generate_block(p.name, self.name, self.slots, p.settings)
            return compile_source(ctx.device, load_wgsl(self.path, defines, block), label=f"{p.name}:{self.path.name}")

        self.module = ctx.pipeline(("module",) + key, compile_module)
        ctx.watch(wgsl_files(self.path))
        self.layout = ctx.pipeline(("bgl",) + key, lambda: ctx.device.create_bind_group_layout(
            label=f"{p.name}:{self.name}", entries=[s.layout for s in self.slots]))
        extra = p.extra_layouts(ctx, self.name)
        self.pipeline_layout = ctx.pipeline(("layout",) + key + tuple(id(x) for x in extra),
                                            lambda: ctx.device.create_pipeline_layout(
                                                bind_group_layouts=[self.layout, *extra]))
        if isinstance(self.program, Compute):
            self.pipeline = ctx.pipeline(("compute",) + key, lambda: ctx.device.create_compute_pipeline(
                label=f"{p.name}:{self.name}", layout=self.pipeline_layout,
                compute={"module": self.module, "entry_point": self.program.entry}))
        elif isinstance(self.program, Fullscreen):
            targets = []
            for t in self.program.targets:
                name, blend = (t, None) if isinstance(t, str) else t
                targets.append({"format": ctx.formats[name], **({"blend": blend} if blend else {})})
            far, near = (bool(f(p, ctx) if callable(f) else f)
                         for f in (self.program.far_only, self.program.near_only))
            if far and near:
                raise DeclarationError(f"pass {p.name}: program {self.name} is both far_only and near_only")
            depth = {"depth_stencil": {"format": ctx.formats["depth"], "depth_write_enabled": False,
                                       "depth_compare": "equal" if far else "greater"}} if far or near else {}
            far = far or near     # both draw the triangle at the far plane
            fkey = ("fullscreen",) + key + (repr(targets), repr(depth))
            self.pipeline = ctx.pipeline(fkey, lambda: ctx.device.create_render_pipeline(
                label=f"{p.name}:{self.name}", layout=self.pipeline_layout,
                vertex={"module": self.module, "entry_point": "vs_fullscreen_far" if far else "vs_fullscreen"},
                primitive={"topology": "triangle-list"}, **depth,
                fragment={"module": self.module, "entry_point": "fs_main", "targets": targets}))
        # samplers are immutable and their declarations static: looked up once per build
        self._samplers = {s.use.name: ctx.sampler(p.sampler_decl(s.use.name)) for s in self.slots if s.kind == "sampler"}
        self._bind, self._bind_key = None, None
        self._plan = None

    def stale(self, ctx) -> bool:
        """The defines follow settings: a changed value needs a rebuild."""
        return callable(self.program.defines) and tuple(sorted(self.defines(ctx).items())) != self._defines_key

    # -- binding ---------------------------------------------------------------------------------

    def _objects(self, ctx) -> tuple:
        # ~36 programs a frame ask: the slots' kinds resolved once per build into a plan of
        # (kind code, name) with a frame texture looked up straight from ctx.textures
        plan = self._plan
        if plan is None:
            plan = self._plan = tuple(
                (_PLAN_CODES.get(s.kind, 4 if s.use.name.endswith("_before") else 5), s.use.name) for s in self.slots)
        textures, owner, out = ctx.textures, self.owner, []
        for code, name in plan:
            if code == 5:
                t = textures.get(name)
                out.append(t if t is not None else ctx.texture_of(owner, name))
            elif code == 0:
                out.append(ctx.frame_buffer)
            elif code == 1:
                out.append(ctx.settings_buffer(owner))
            elif code == 2:
                out.append(ctx.pass_buffer(owner, name))
            elif code == 3:
                out.append(self._samplers[name])
            else:
                out.append(ctx.texture_of(owner, name))
        return tuple(out)

    def bind_group(self, ctx):
        objects = self._objects(ctx)
        if not _same(self._bind_key, objects):
            entries = []
            for s, obj in zip(self.slots, objects):
                if s.kind == "buffer" and self.owner.buffer_decl(s.use.name).dynamic:
                    res = {"buffer": obj, "offset": 0, "size": self.owner.buffer_decl(s.use.name).dynamic}
                elif s.kind in ("frame", "settings", "buffer"):
                    res = {"buffer": obj}
                elif s.kind == "sampler":
                    res = obj
                else:
                    dim = (s.layout.get("texture") or s.layout.get("storage_texture"))["view_dimension"]
                    res = obj.create_view(dimension=dim)
                entries.append({"binding": s.binding, "resource": res})
            self._bind = ctx.device.create_bind_group(label=f"{self.owner.name}:{self.name}",
                                                      layout=self.layout, entries=entries)
            self._bind_key = objects
        return self._bind

    # -- running ---------------------------------------------------------------------------------

    def grid(self, ctx) -> tuple[int, int, int]:
        g = self.program.grid
        if callable(g):
            return g(self.owner, ctx)
        return ctx.groups(*ctx.size_of(g))

    def dispatch(self, ctx, cp, groups: tuple[int, int, int] | None = None) -> None:
        cp.set_pipeline(self.pipeline)
        cp.set_bind_group(0, self.bind_group(ctx))
        cp.dispatch_workgroups(*(groups or self.grid(ctx)))

    def draw(self, ctx, rp) -> None:
        rp.set_pipeline(self.pipeline)
        rp.set_bind_group(0, self.bind_group(ctx))
        rp.draw(3)
