"""atoll: the Crysis (CryEngine 2) frame re-created in Python on WebGPU."""

from .errors import AtollError

__all__ = ["AtollError", "show"]


def show(*args, **kw):
    """Display a frame inline in a Jupyter notebook (atoll/viewer/notebook.py)."""
    from .viewer.notebook import show as _show

    return _show(*args, **kw)


__version__ = "0.1.0"
