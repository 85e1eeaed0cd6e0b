"""The frame graph: passes with named reads and writes, allocation, ordering checks, capture, timing."""

from .graph import FrameGraph, GraphError, PassStats
from .pass_base import Pass, Tex
from .context import FrameContext

__all__ = ["FrameGraph", "GraphError", "PassStats", "Pass", "Tex", "FrameContext"]
