"""atoll: the Crysis (CryEngine 2) frame re-created in Python on WebGPU."""

from .errors import AtollError

__all__ = ["AtollError"]
__version__ = "0.1.0"
