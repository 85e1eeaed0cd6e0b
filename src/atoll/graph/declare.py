"""What a pass declares, and everything generated from it.

A pass lists its resources once, as data:

    inputs      textures (or object resources) earlier passes wrote: "linear_depth", or
                Input("weapon_mask", optional=True) which binds a neutral 1x1 when nothing writes it
    outputs     Tex / Obj resources it creates for later passes
    transients  Tex scratch private to the pass, pooled with other passes' scratch (graph/pool.py)
    modifies    resources it changes in place; Modify("hdr_color", copy=True) also gives the
                shader the resource as it was before the pass (`hdr_color_before`, one pooled copy)
    buffers     Buffer: GPU buffers the pass owns (a kernel, a per-frame table), with their WGSL type
    images      Image: static textures the pass owns (noise, a font atlas), made once per device
    samplers    Sampler: filtering and addressing
    settings    {name: Setting}: typed, bounded, documented, per-preset values
    programs    {name: Compute / Fullscreen / Program}: a WGSL file and the names it binds

From a program's `uses` the graph generates the bind group layout, the bind group (rebuilt only
when an object it refers to changes) and the WGSL block that replaces the file's `#bindings`
line: one `var` per use and the `Settings` struct. A name used but never declared, a declared
use the shader never mentions, or an `@binding` the shader writes by hand, is an error naming
the pass and the file (binding 0 is the Frame uniform of shaders/frame.wgsl: use "frame").
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import wgpu

from ..errors import AtollError

DEPTH_STENCIL = "depth-stencil"  # stands for the device's depth-stencil format (see gpu/device.py)


class DeclarationError(AtollError):
    """A pass's declaration and its WGSL disagree (or the declaration is inconsistent)."""


# -- resources --------------------------------------------------------------------------------


@dataclass(frozen=True)
class Tex:
    """A texture resource of the frame, declared by the pass that creates it.

    scale: size relative to the output, a number or the name of one of the pass's settings
    (or (setting, factor)); fixed: an absolute (w, h), each a number or a setting's name."""

    name: str
    format: str
    scale: float | str | tuple = 1.0
    fixed: tuple | None = None
    neutral: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)  # its value when the creating pass is inactive
    storage: bool = False              # written by a compute shader
    about: str = ""                    # one line for `atoll passes` and the frame report
    display: str = "auto"              # how captures show it: auto, unit (0..1 as is), depth, hdr
    layers: int = 1                    # array layers (e.g. shadow cascades); bound as 2d-array

    def size(self, width: int, height: int, values: dict | None = None) -> tuple[int, int]:
        """The texture's size at an output size, with the creating pass's setting values."""
        def number(x):
            if isinstance(x, tuple):
                return float(values[x[0]]) * x[1]
            return float(values[x]) if isinstance(x, str) else x

        if self.fixed:
            return int(number(self.fixed[0])), int(number(self.fixed[1]))
        s = number(self.scale)
        return max(1, round(width * s)), max(1, round(height * s))


@dataclass(frozen=True)
class Obj:
    """A resource that is a Python object rather than a texture (e.g. this frame's vegetation
    batches): the writer puts it with ctx.put(name, obj), readers take it with ctx.get(name).
    `neutral()` stands in when the writer is inactive or disabled."""

    name: str
    neutral: Callable[[], object] = lambda: None
    about: str = ""


@dataclass(frozen=True)
class Input:
    """A read of another pass's resource. optional=True: when no pass writes it, a 1x1 texture
    of `neutral` is bound instead (so a pass can read e.g. the weapon mask when it exists)."""

    name: str
    optional: bool = False
    neutral: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)
    format: str = "rgba8unorm"   # of the neutral stand-in


@dataclass(frozen=True)
class Modify:
    """An in-place change of a resource; copy=True: the graph copies it first into one pooled
    texture that the shader reads as `<name>_before`."""

    name: str
    copy: bool = False


@dataclass(frozen=True)
class Buffer:
    """A GPU buffer the pass owns. kind: uniform, storage (read-only in WGSL), storage_rw, or
    vertex (never bound: the pass sets it with set_vertex_buffer, e.g. the HUD's quads).
    data(pass, ctx) -> bytes is uploaded once at setup; else the pass writes it with
    ctx.write_buffer(name, bytes) (size then required)."""

    name: str
    wgsl: str                                  # the WGSL type, e.g. "Kernel" or "array<vec4f>"
    kind: str = "uniform"
    data: Callable | None = None
    size: int = 0
    usage: int = 0                             # extra usages (e.g. INDIRECT, COPY_SRC)
    dynamic: int = 0                           # > 0: bound at a dynamic offset, this many bytes a view


@dataclass(frozen=True)
class Image:
    """A static texture the pass owns (a noise tile, a font atlas, a normal map): make(pass) ->
    an (H, W, C) or (layers, H, W, C) array in `format`, uploaded once per device. With `key`,
    key(pass, ctx) says what else the image depends on (the HUD font's size follows the output
    height): make(pass, key) then builds it, once per device and key value. For what one upload
    of mip 0 cannot say (a mip chain, a block-compressed format chosen per adapter),
    texture(pass, ctx) -> the GPUTexture itself, made once per device (format: the texture's)."""

    name: str
    format: str = ""
    make: Callable | None = None
    wgsl: str = ""                             # override the generated type (texture_2d_array<f32>: a
                                               # one-layer texture bound as an array)
    key: Callable | None = None
    texture: Callable | None = None


@dataclass(frozen=True)
class Sampler:
    name: str
    filter: str = "linear"                     # linear | nearest
    address: tuple[str, str] = ("clamp-to-edge", "clamp-to-edge")
    compare: str | None = None                 # a comparison sampler (shadow maps)
    mipmap: str = "nearest"                    # between mip levels: nearest | linear


# -- settings ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class Setting:
    """A tunable value of a pass: the one source for --set, scene files' [passes.*], the quality
    presets, the viewer's panel, frame.json and `atoll passes`.

    The type is the default's (bool, int or float); `range` bounds it (values that set an
    allocation or a loop count must have one); `choices` lists the allowed values instead;
    `presets` gives per-quality-preset values ({"low": 8}) over the default; `flag` makes it a
    command-line shorthand (`--dof 0.5` for `--set dof.amount=0.5`). In WGSL every setting is an
    f32 field of `Settings`, in declaration order."""

    default: float | int | bool
    doc: str = ""
    range: tuple[float, float] | None = None
    choices: tuple | None = None
    presets: dict = field(default_factory=dict)
    flag: str = ""                 # --FLAG VALUE on the command line
    metavar: str = "AMOUNT"

    @property
    def type(self) -> type:
        return type(self.default)

    def describe(self) -> str:
        if self.choices:
            return "one of " + ", ".join(f"{c:g}" for c in self.choices)
        if self.range:
            return f"{self.range[0]:g}..{self.range[1]:g}"
        return self.type.__name__


# -- programs ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class Use:
    """A binding of a program: the resource `name`, optionally under another WGSL name `as_`,
    `write=True` for a storage texture written by a compute shader, and `wgsl` to override the
    generated type (e.g. "texture_depth_2d")."""

    name: str
    as_: str = ""
    write: bool = False
    wgsl: str = ""

    @property
    def var(self) -> str:
        return self.as_ or self.name


def write(name: str, as_: str = "") -> Use:
    return Use(name, as_, write=True)


def _use(u) -> Use:
    return u if isinstance(u, Use) else Use(u)


@dataclass(frozen=True)
class Program:
    """A WGSL file beside the pass and the names it binds (group 0, in order; "frame" is always
    binding 0). `defines` replace {{NAME}} tokens: a dict, or a function of (pass, ctx) for
    values that follow the settings (the pipeline is rebuilt when they change). The pass builds
    its own pipeline from ctx.program(...).module / .layout (geometry passes)."""

    wgsl: str
    uses: tuple = ()
    defines: dict | Callable | None = None

    def use_list(self) -> list[Use]:
        return [_use(u) for u in self.uses]


@dataclass(frozen=True)
class Compute(Program):
    """A compute program, dispatched by the graph in 8x8 groups over the size of `grid` (a
    texture name) or grid(pass, ctx) -> (x, y, z) groups."""

    grid: str | Callable = ""
    entry: str = "main"


@dataclass(frozen=True)
class Fullscreen(Program):
    """A full-screen triangle (vs_fullscreen of shaders/fullscreen.wgsl or hdr_filter.wgsl) and
    fs_main, drawing into `targets`: texture names, or (name, blend) pairs. far_only: the
    triangle lies at the far plane (vs_fullscreen_far) with the depth test EQUAL against the
    render pass's depth attachment (the prepass's `depth`, read only), so pixels that hold
    geometry are rejected before the fragment shader runs (the pass attaches the depth); a
    callable (pass, ctx) -> bool decides per build (e.g. whether the frame has a `depth`).
    near_only: the other way round, the depth test GREATER at the far plane: only pixels that
    hold geometry are shaded (the rest keep what the pass's attachment was cleared to)."""

    targets: tuple = ()
    far_only: bool | Callable = False
    near_only: bool | Callable = False


# -- WGSL generation --------------------------------------------------------------------------

_STORAGE_KIND = {"uniform": "uniform", "storage": "storage, read", "storage_rw": "storage, read_write"}
_BUFFER_TYPE = {"uniform": "uniform", "storage": "read-only-storage", "storage_rw": "storage"}
_COMMENT = re.compile(r"//[^\n]*")
_BINDING = re.compile(r"@binding\s*\(")
_GROUP_1_UP = re.compile(r"@group\s*\(\s*[1-9]")
FRAME_WGSL = "frame.wgsl"


@dataclass
class Slot:
    """One resolved binding: what it is, its WGSL declaration and its layout entry."""

    use: Use
    kind: str            # frame | settings | texture | storage | buffer | sampler
    binding: int
    wgsl: str = ""       # the var line ("" for frame: shaders/frame.wgsl declares it)
    layout: dict = field(default_factory=dict)


def texture_wgsl(fmt: str, layers: int, override: str = "") -> str:
    if override:
        return override
    arr = "_array" if layers > 1 else ""
    if fmt == DEPTH_STENCIL or fmt.startswith("depth"):
        return f"texture_depth_2d{arr}"
    kind = "u32" if fmt.endswith("uint") else "i32" if fmt.endswith("sint") else "f32"
    return f"texture_2d{arr}<{kind}>"


def sample_type(fmt: str, wgsl: str, float32_filterable: bool) -> str:
    if wgsl.startswith("texture_depth"):
        return "depth"
    if "<u32>" in wgsl:
        return "uint"
    if "<i32>" in wgsl:
        return "sint"
    if fmt == DEPTH_STENCIL or fmt.startswith("depth") or (fmt.endswith("32float") and not float32_filterable):
        return "unfilterable-float"
    return "float"


# WGSL's reserved words a setting's name may be (the field then takes a trailing underscore)
RESERVED = frozenset("""auto default filter sample precision layout handle module static target
typedef typename unless volatile when where yield with template this self super switch case
enum export extern final friend goto import inline interface macro new null of operator
private protected public readonly require resource signed unsigned using virtual void""".split())


def wgsl_field(name: str) -> str:
    return f"{name}_" if name in RESERVED else name


def settings_struct(settings: dict) -> str:
    if not settings:
        return ""
    fields = "\n".join(f"    {wgsl_field(k)}: f32,   // {s.doc}" if s.doc else f"    {wgsl_field(k)}: f32,"
                       for k, s in settings.items())
    return f"struct Settings {{\n{fields}\n}}\n"


def check_shader(pass_name: str, path: Path, template: str, slots: list[Slot]) -> None:
    """The shader and the declaration must agree: every declared use is mentioned, and no
    @binding is written by hand (except shaders/frame.wgsl's Frame uniform, when "frame" is used)."""
    code = _COMMENT.sub("", template)
    short = path.name
    for s in slots:
        if s.kind == "frame":
            continue
        if not re.search(rf"\b{re.escape(s.use.var)}\b", code.replace(s.wgsl, "")):
            raise DeclarationError(f"pass {pass_name}: {short} binds {s.use.var!r} but never uses it "
                                   f"(remove it from the program's uses)")
    if "frame" in {s.kind for s in slots} and not re.search(r"\bframe\.", code):
        raise DeclarationError(f"pass {pass_name}: {short} binds 'frame' but never uses it")


def check_no_hand_bindings(pass_name: str, source, uses_frame: bool) -> None:
    """source: gpu.wgsl.WgslSource of the assembled shader, before the generated block went in."""
    for i, line in enumerate(source.code.splitlines(), 1):
        if _BINDING.search(_COMMENT.sub("", line)):
            where = source.where(i)
            if where.split(":")[0].endswith(FRAME_WGSL) and uses_frame:
                continue
            # Groups 1+ of the shared geometry includes (shaders/: the objects' materials), whose
            # layouts the pass supplies through Pass.extra_layouts: not generated, so allowed there.
            if where.startswith("shaders/") and _GROUP_1_UP.search(line):
                continue
            raise DeclarationError(f"pass {pass_name}: {where}: @binding written by hand; declare it in "
                                   f"the pass and let #bindings generate it")


def generate_block(pass_name: str, program_name: str, slots: list[Slot], settings: dict) -> str:
    lines = [f"// generated from the declaration of pass {pass_name}, program {program_name}"]
    if any(s.kind == "settings" for s in slots):
        lines.append(settings_struct(settings).rstrip())
    lines += [s.wgsl for s in slots if s.wgsl]
    return "\n".join(lines)


def layout_entry(binding: int, visibility: int, kind: str, **what) -> dict:
    return {"binding": binding, "visibility": visibility, kind: what}


STAGES = {"compute": wgpu.ShaderStage.COMPUTE,
          "render": wgpu.ShaderStage.VERTEX | wgpu.ShaderStage.FRAGMENT}
