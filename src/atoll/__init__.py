"""atoll: the Crysis (CryEngine 2) frame re-created in Python on WebGPU.

    import atoll
    frame = atoll.render(width=640, height=360, camera="beach")   # one frame, a fresh renderer
    frame.save("beach.png")

    with atoll.Renderer() as r:                                   # several frames: keep one
        frame = r.render(atoll.Settings(width=640, height=360, preset="low", time="18:30"))
        depth = r.capture("linear_depth")                         # (H, W, 1) float32

`Renderer`, `Settings`, `Frame` and `render` live in `atoll.api`; they are imported on first use,
so `import atoll` stays cheap (no GPU, no numpy work).
"""

from .errors import AtollError

__all__ = ["AtollError", "Frame", "Renderer", "Settings", "render", "show"]
_API = ("Frame", "Renderer", "Settings", "render")


def __getattr__(name: str):
    if name in _API:
        from . import api

        return getattr(api, name)
    raise AttributeError(f"module 'atoll' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_API))


def show(*args, **kw):
    """Display a frame inline in a Jupyter notebook (atoll/viewer/notebook.py)."""
    from .viewer.notebook import show as _show

    return _show(*args, **kw)


__version__ = "0.1.0"
