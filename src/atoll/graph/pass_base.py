"""What a pass is: one declaration (graph/declare.py) and the technique's encode().

    class VignettePass(Pass):
        name = "vignette"
        purpose = "darkens the corners"
        modifies = (Modify("hdr_color", copy=True),)
        settings = {"amount": Setting(0.0, "0 off, 1 black corners", range=(0, 1))}
        programs = {"main": Fullscreen("vignette.wgsl", ("settings", "hdr_color_before", "lin"),
                                       targets=("hdr_color",))}
        samplers = (Sampler("lin"),)

        def active(self, ctx):
            return self.value(ctx, "amount") > 0

The graph builds the programs (setup), uploads the settings when they change, keeps the bind
groups valid, copies `modifies ... copy` sources, writes an inactive pass's neutral outputs, and
by default encodes the compute programs in order in one compute pass (or the full-screen ones,
each in a render pass over its targets). A pass overrides:
- setup(ctx): what the declaration cannot say (extra pipelines, static uploads); runs at every
  allocation and on shader hot reload, so it must be safe to re-run;
- update(ctx): per-frame CPU work before encoding (write this frame's buffer contents);
- encode(ctx, encoder): when the default order of programs is not the technique's.
"""

from __future__ import annotations

import sys

from .declare import (DEPTH_STENCIL, Buffer, Compute, Fullscreen, Image, Input, Modify, Obj, Program, Sampler,
                      Setting, Tex, Use, write)

__all__ = ["DEPTH_STENCIL", "Pass", "Tex", "Obj", "Input", "Modify", "Buffer", "Image", "Sampler", "Setting",
           "Program", "Compute", "Fullscreen", "Use", "write"]


class Pass:
    name: str = ""
    purpose: str = ""
    inputs: tuple = ()            # names or Input(...)
    outputs: tuple = ()           # Tex / Obj created for later passes
    transients: tuple = ()        # Tex private to this pass (pooled)
    modifies: tuple = ()          # names or Modify(...)
    buffers: tuple = ()           # Buffer
    images: tuple = ()            # Image
    samplers: tuple = ()          # Sampler
    settings: dict = {}           # name -> Setting
    programs: dict = {}           # name -> Program
    required: bool = False        # the frame has no meaning without it (the final resolve)

    # -- the declaration, read by the graph ------------------------------------------------------

    @property
    def reads(self) -> tuple[str, ...]:
        return tuple(i.name if isinstance(i, Input) else i for i in self.inputs)

    @property
    def optional_reads(self) -> dict[str, Input]:
        return {i.name: i for i in self.inputs if isinstance(i, Input) and i.optional}

    @property
    def creates(self) -> tuple[Tex, ...]:
        """Every texture this pass creates: outputs first, then its transients."""
        return tuple(t for t in self.outputs if isinstance(t, Tex)) + tuple(self.transients)

    @property
    def creates_objects(self) -> tuple[Obj, ...]:
        return tuple(o for o in self.outputs if isinstance(o, Obj))

    @property
    def modified(self) -> tuple[str, ...]:
        return tuple(m.name if isinstance(m, Modify) else m for m in self.modifies)

    @property
    def copied(self) -> tuple[str, ...]:
        """The resources the graph copies before this pass runs (Modify(..., copy=True))."""
        return tuple(m.name for m in self.modifies if isinstance(m, Modify) and m.copy)

    def source_file(self) -> str:
        return sys.modules[type(self).__module__].__file__

    def resource_kind(self, name: str) -> str | None:
        """What a name in a program's uses refers to, or None if the pass does not declare it."""
        if name == "frame":
            return "frame"
        if name == "settings" and self.settings:
            return "settings"
        if any(b.name == name for b in self.buffers):
            return "buffer"
        if any(s.name == name for s in self.samplers):
            return "sampler"
        if any(i.name == name for i in self.images):
            return "texture"
        if name.endswith("_before") and name[: -len("_before")] in self.copied:
            return "texture"
        if name in self.reads or name in self.modified or any(t.name == name for t in self.creates):
            return "texture"
        return None

    def buffer_decl(self, name: str) -> Buffer:
        return next(b for b in self.buffers if b.name == name)

    def sampler_decl(self, name: str) -> Sampler:
        return next(s for s in self.samplers if s.name == name)

    def extra_layouts(self, ctx, program: str) -> list:
        """Bind group layouts of groups 1, 2, ... of a program (geometry passes: lights,
        drawables' materials); group 0 is the generated one."""
        return []

    def defaults(self) -> dict:
        return {k: s.default for k, s in self.settings.items()}

    # -- lifecycle -------------------------------------------------------------------------------

    def value(self, ctx, key: str):
        """This frame's value of one of the pass's settings."""
        return ctx.inputs.params[self.name][key]

    def values(self, ctx) -> dict:
        return ctx.inputs.params[self.name]

    def active(self, ctx) -> bool:
        """False: the graph skips encode and leaves the outputs at their neutral values (an
        effect at amount 0 costs nothing)."""
        return True

    def setup(self, ctx) -> None:
        pass

    def neutralised(self, ctx) -> None:
        """The graph has just cleared this pass's outputs to their neutral values (the pass is
        disabled or inactive this frame): whatever it kept in them across frames is gone."""

    def update(self, ctx) -> None:
        pass

    def encode(self, ctx, encoder) -> None:
        """Default: the programs in declaration order; compute ones share one compute pass."""
        progs = [ctx.program(self, n) for n in self.programs]
        cp = None
        for prog in progs:
            if isinstance(prog.program, Compute):
                cp = cp or ctx.compute_pass(encoder)
                prog.dispatch(ctx, cp)
                continue
            if cp is not None:
                cp.end()
                cp = None
            if isinstance(prog.program, Fullscreen):
                rp = ctx.render_pass(encoder, color_attachments=[
                    {"view": ctx.view(t if isinstance(t, str) else t[0]), "load_op": "load", "store_op": "store"}
                    for t in prog.program.targets])
                prog.draw(ctx, rp)
                rp.end()
        if cp is not None:
            cp.end()
