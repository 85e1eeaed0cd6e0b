"""The frame graph: passes declared as data (declare.py), their generated bindings (bindings.py),
allocation with pooled transients (pool.py), ordering checks, capture and timing (graph.py)."""

from .context import FrameContext, FrameInputs, GpuCache
from .declare import (DEPTH_STENCIL, Buffer, Compute, DeclarationError, Fullscreen, Image, Input, Modify, Obj,
                      Program, Sampler, Setting, Tex, Use, write)
from .graph import FrameGraph, GraphError, PassError, PassStats
from .pass_base import Pass

__all__ = ["FrameGraph", "GraphError", "PassError", "PassStats", "Pass", "FrameContext", "FrameInputs", "GpuCache",
           "DEPTH_STENCIL", "Buffer", "Compute", "DeclarationError", "Fullscreen", "Image", "Input", "Modify", "Obj",
           "Program", "Sampler", "Setting", "Tex", "Use", "write"]
