"""What a pass is: a name, a purpose, the resources it reads, creates and modifies, and encode()."""

from __future__ import annotations

from dataclasses import dataclass

DEPTH_STENCIL = "depth-stencil"  # stands for the device's depth-stencil format (see gpu/device.py)


@dataclass(frozen=True)
class Tex:
    """A texture resource of the frame, declared by the pass that creates it."""

    name: str
    format: str
    scale: float = 1.0                 # size relative to the output
    fixed: tuple[int, int] | None = None  # absolute size instead (e.g. a 1x1 luminance)
    neutral: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)  # its value when the creating pass is disabled
    storage: bool = False              # written by a compute shader
    about: str = ""                    # one line for `atoll passes` and the frame report
    display: str = "auto"              # how captures show it: auto, unit (0..1 as is), depth, hdr
    layers: int = 1                    # array layers (e.g. shadow cascades); views of all layers bind as 2d-array

    def size(self, width: int, height: int) -> tuple[int, int]:
        if self.fixed:
            return self.fixed
        return max(1, round(width * self.scale)), max(1, round(height * self.scale))


class Pass:
    """One technique of the frame. Subclasses set the class attributes and implement encode().

    setup() runs once per graph allocation (a new size re-runs it): build pipelines through
    ctx.pipeline(), which caches them across allocations, and bind groups over ctx.view(name).
    Shader hot reload (FrameGraph.reload_pass, the viewer) drops the cache entries the pass built
    and calls setup() again, so setup() must be safe to re-run and take its shaders from
    ctx.shader() (which records the WGSL files, includes too, that the viewer watches).
    """

    name: str = ""
    purpose: str = ""
    reads: tuple[str, ...] = ()
    creates: tuple[Tex, ...] = ()
    modifies: tuple[str, ...] = ()
    required: bool = False  # the frame has no meaning without it (e.g. the final resolve)
    params: dict = {}       # tunable parameters and their defaults (graph/params.py)

    def setup(self, ctx) -> None:  # pragma: no cover - default
        pass

    def encode(self, ctx, encoder) -> None:
        raise NotImplementedError
