"""atoll in a Jupyter notebook: `atoll.show(camera="beach")` displays the frame inline.

The plain form renders one frame and returns an object Jupyter draws through `_repr_png_` (no
widget library needed, and it saves with the notebook). `interactive=True` returns a live
rendercanvas Jupyter canvas running the viewer (fly camera, panel), which needs the jupyter_rfb
package in the kernel.
"""

from __future__ import annotations

import io
from dataclasses import replace

from ..errors import AtollError

_renderer = None  # one device and island per kernel: the second show() is fast


def _shared_renderer(adapter=None):
    global _renderer
    if _renderer is None:
        from ..api import Renderer

        _renderer = Renderer(adapter)
    return _renderer


class FrameView:
    """One rendered frame, shown inline by Jupyter; `.frame` holds the image and the stats."""

    def __init__(self, frame):
        self.frame = frame

    def _repr_png_(self) -> bytes:
        from PIL import Image

        buf = io.BytesIO()
        Image.fromarray(self.frame.image[..., :3]).save(buf, format="PNG")
        return buf.getvalue()

    def __repr__(self) -> str:
        s = self.frame.settings
        tot = self.frame.totals()
        gpu = "" if tot["gpu_ms"] is None else f", GPU {tot['gpu_ms']:.1f} ms"
        return f"<atoll frame {s.width}x{s.height}{gpu}>"


def show(settings=None, *, interactive: bool = False, adapter: str | None = None, **kw):
    """Render the island for a notebook cell: show(width=640, height=360, camera="beach")."""
    from ..api import Settings

    s = replace(settings or Settings(width=640, height=360), **kw)
    renderer = _shared_renderer(adapter)
    if not interactive:
        return FrameView(renderer.render(s))
    try:
        from rendercanvas.jupyter import RenderCanvas
    except ImportError as e:
        raise AtollError(f"show(interactive=True) needs jupyter_rfb in the kernel ({e}); "
                         "show() without it displays the frame as a picture") from None
    from .app import Viewer

    canvas = RenderCanvas(size=(s.width, s.height), update_mode="continuous", max_fps=30)
    Viewer(canvas, s, renderer=renderer)
    return canvas
