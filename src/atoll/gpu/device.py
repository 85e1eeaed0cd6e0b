"""Adapter choice and device creation.

A real GPU is preferred; Mesa's lavapipe (a Vulkan CPU adapter) is the fallback. wgpu also offers
an OpenGL adapter when Vulkan is missing, with fewer features: atoll refuses it and says what to
install, rather than rendering a different frame quietly.
"""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile
from dataclasses import dataclass, field

from ..errors import NoAdapterError, UsageError

ADAPTER_CHOICES = ("auto", "gpu", "cpu")

# Features atoll uses where offered; every pass degrades without them.
OPTIONAL_FEATURES = (
    "timestamp-query",
    "float32-filterable",
    "float32-blendable",
    "texture-compression-bc",
    "depth32float-stencil8",
    "indirect-first-instance",   # draw/objects.py: each indirect draw picks its objects' rows
)

INSTALL_HINT = (
    "no Vulkan GPU adapter found; install a GPU driver, or Mesa's software Vulkan driver "
    "(Debian/Ubuntu: sudo apt-get install mesa-vulkan-drivers)"
)

_GPU_TYPES = ("DiscreteGPU", "IntegratedGPU", "VirtualGPU")


@dataclass
class Gpu:
    """The device atoll renders with, and what it learned about the adapter."""

    device: object
    adapter: object
    features: frozenset = field(default_factory=frozenset)

    @property
    def info(self) -> dict:
        i = self.adapter.info
        return {
            "device": i.get("device", ""),
            "description": i.get("description", ""),
            "adapter_type": i.get("adapter_type", ""),
            "backend_type": i.get("backend_type", ""),
            "features": sorted(self.features),
        }

    @property
    def is_software(self) -> bool:
        return self.adapter.info.get("adapter_type") == "CPU"

    def has(self, feature: str) -> bool:
        return feature in self.features

    @property
    def depth_format(self) -> str:
        return "depth32float-stencil8" if self.has("depth32float-stencil8") else "depth24plus-stencil8"


def is_device_lost(error: BaseException) -> bool:
    """Whether a wgpu error says the device is gone (wgpu-native: "Parent device is lost")."""
    text = str(error).lower()
    return "device is lost" in text or "device lost" in text or "device was lost" in text


def _quiet_mesa() -> None:
    # Mesa's device-select layer complains on stderr when XDG_RUNTIME_DIR is unset.
    # The folder stays empty; it is removed at exit so runs leave nothing behind in /tmp.
    if not os.environ.get("XDG_RUNTIME_DIR"):
        path = tempfile.mkdtemp(prefix="atoll-xdg-")
        os.environ["XDG_RUNTIME_DIR"] = path
        atexit.register(shutil.rmtree, path, ignore_errors=True)


def _rank(adapter, want: str) -> int | None:
    """Lower is better; None means the adapter is not acceptable for `want`."""
    info = adapter.info
    if info.get("backend_type") == "OpenGL":
        return None
    is_cpu = info.get("adapter_type") == "CPU"
    if want == "gpu" and is_cpu:
        return None
    if want == "cpu" and not is_cpu:
        return None
    order = {"DiscreteGPU": 0, "IntegratedGPU": 1, "VirtualGPU": 2}
    return order.get(info.get("adapter_type"), 3 if not is_cpu else 4)


def resolve_adapter_choice(choice: str | None) -> str:
    choice = choice or os.environ.get("ATOLL_ADAPTER") or "auto"
    choice = choice.strip().lower()
    if choice not in ADAPTER_CHOICES:
        raise UsageError(f"unknown adapter {choice!r} (expected one of: {', '.join(ADAPTER_CHOICES)})")
    return choice


def create_gpu(choice: str | None = None) -> Gpu:
    """Pick an adapter (`auto`: a real GPU first, else lavapipe) and create the device."""
    want = resolve_adapter_choice(choice)
    _quiet_mesa()
    import wgpu

    from .cffi_types import prime

    prime()   # wgpu's C type names without cffi's parser: ~2 s less per process
    try:
        adapters = wgpu.gpu.enumerate_adapters_sync()
    except Exception:  # wgpu-native raises when no backend loads at all
        adapters = []
    ranked = sorted(
        ((r, i, a) for i, a in enumerate(adapters) if (r := _rank(a, want)) is not None),
        key=lambda t: (t[0], t[1]),
    )
    if not ranked:
        if want == "gpu" and any(_rank(a, "cpu") is not None for a in adapters):
            raise NoAdapterError("--adapter gpu: no hardware GPU adapter found (only the software one)")
        if want == "cpu" and any(_rank(a, "gpu") is not None for a in adapters):
            raise NoAdapterError("--adapter cpu: no software adapter found; install mesa-vulkan-drivers")
        raise NoAdapterError(INSTALL_HINT)
    adapter = ranked[0][2]
    features = frozenset(f for f in OPTIONAL_FEATURES if f in adapter.features)
    device = adapter.request_device_sync(required_features=sorted(features), label="atoll")
    return Gpu(device=device, adapter=adapter, features=features)
