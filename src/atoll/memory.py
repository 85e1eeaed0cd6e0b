"""What a process holds: host RSS and the GPU objects wgpu-py tracks (count and bytes by kind).

wgpu-py counts every live object it wraps (textures, buffers, bind groups, pipelines, ...) and the
bytes of textures and buffers (wgpu.diagnostics.object_counts); a count or byte total that keeps
rising over frames is a leak. Used by `atoll bench` (peaks) and benchmarks/soak.py (the curve).
"""

from __future__ import annotations

import gc
from dataclasses import dataclass, field


@dataclass
class MemorySample:
    frame: int
    host_rss: int                    # bytes
    gpu_objects: int                 # live wgpu objects of every kind
    gpu_bytes: int                   # bytes of live textures and buffers
    by_kind: dict = field(default_factory=dict)  # kind -> live count ("Texture", "BindGroup", ...)
    cache_entries: int = 0           # FrameContext's pipeline cache
    jit_maps: int = -1               # executable anonymous mappings (Linux; -1 elsewhere): JIT code

    def to_dict(self) -> dict:
        return {"frame": self.frame, "host_rss_mb": round(self.host_rss / 2**20, 2), "gpu_objects": self.gpu_objects,
                "gpu_mb": round(self.gpu_bytes / 2**20, 3), "cache_entries": self.cache_entries,
                "jit_maps": self.jit_maps, "by_kind": self.by_kind}


def gpu_counts() -> dict:
    """{kind: {"count": n, "resource_mem": bytes}} plus "total" (wgpu-py's own accounting)."""
    import wgpu

    return wgpu.diagnostics.object_counts.get_dict()


def gpu_bytes() -> int:
    return int(gpu_counts().get("total", {}).get("resource_mem", 0))


def host_rss() -> int:
    import psutil

    return psutil.Process().memory_info().rss


def jit_maps() -> int:
    """Executable mappings without a file: code a JIT made (lavapipe compiles each shader variant
    into some). One that keeps rising over frames is a shader compiled again every frame."""
    try:
        with open("/proc/self/maps") as f:
            return sum(1 for line in f if len(line.split()) < 6 and "x" in line.split()[1])
    except OSError:
        return -1


def sample(frame: int = 0, ctx=None) -> MemorySample:
    """One sample after a garbage collection, so objects only waiting on a cycle do not count."""
    gc.collect()
    counts = gpu_counts()
    total = counts.pop("total", {})
    return MemorySample(frame, host_rss(), int(total.get("count", 0)), int(total.get("resource_mem", 0)),
                        {k: v["count"] for k, v in counts.items() if v.get("count")},
                        len(ctx.cache) if ctx is not None else 0, jit_maps())
