"""`atoll view`: the live frame in a window, with a fly camera and a panel to take it apart.

rendercanvas's auto backend aborts the whole process when there is no display, so the viewer checks
for one first (DISPLAY / WAYLAND_DISPLAY set, and glfw able to open it) and otherwise raises one
AtollError line.
"""

from __future__ import annotations

import os

from ..errors import AtollError


class NoDisplayError(AtollError):
    exit_code = 3


def check_display() -> None:
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise NoDisplayError("atoll view needs a display (DISPLAY and WAYLAND_DISPLAY are not set); "
                             "use `atoll render` or `atoll capture` without one")
    try:
        import glfw
    except ImportError as e:  # pragma: no cover - a dependency of the package
        raise NoDisplayError(f"atoll view needs glfw ({e})") from None
    reporting = glfw.ERROR_REPORTING
    glfw.ERROR_REPORTING = "ignore"  # its warning would be a second line
    try:
        ok = glfw.init()
    finally:
        glfw.ERROR_REPORTING = reporting
    if not ok:
        where = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
        raise NoDisplayError(f"atoll view cannot open the display {where!r} (is an X or Wayland server running?)")


def run(settings, adapter: str | None = None, scale: float = 1.0, frames: int | None = None,
        screenshot_dir: str = "out", size: tuple[int, int] | None = None, on_frame=None, renderer=None):
    """Open the window and run until it closes (or after `frames` frames); returns the Viewer."""
    check_display()
    from rendercanvas.glfw import RenderCanvas, loop

    from ..api import Renderer
    from .app import Viewer

    renderer = renderer or Renderer(adapter)  # the adapter check (and its one-line error) before a window opens
    w, h = size or (settings.width, settings.height)
    canvas = RenderCanvas(size=(w, h), title="atoll", update_mode="continuous", max_fps=1000, vsync=False)
    viewer = Viewer(canvas, settings, renderer=renderer, scale=scale, screenshot_dir=screenshot_dir,
                    max_frames=frames)
    viewer.on_frame = on_frame
    loop.run()
    return viewer
