"""The frame graph: passes with named reads and writes, allocation, ordering checks, capture, timing."""

from .graph import FrameGraph, GraphError, PassError, PassStats
from .pass_base import Pass, Tex
from .context import FrameContext

__all__ = ["FrameGraph", "GraphError", "PassError", "PassStats", "Pass", "Tex", "FrameContext"]
