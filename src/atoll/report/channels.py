"""Which channels of a resource carry different things, and what each one holds.

A pass says what its channels hold in the resource's `about` line ("R = SSAO (blurred), G =
terrain AO", "raw SSAO (R), centre depth (G)"); those resources are shown one channel at a time.
Two-channel data (rg formats) and four-channel data that is not a colour image (display "unit", or
32-bit float tables) are split too. Colour images (HDR or 8-bit output) stay whole. Channels that
hold one value everywhere are listed as that value instead of a flat picture, and channels that
are copies of each other are shown once.
"""

from __future__ import annotations

import re

import numpy as np

NAMES = "RGBA"
_EQUALS = re.compile(r"\b((?:[RGBA]\s*=\s*)+)([^,;]+)")
_PAREN = re.compile(r"([^,;()]+?)\s*\(([RGBA])\)")


def named_channels(about: str) -> dict[int, str]:
    """{channel index: what it holds} from an `about` line; empty when it names none."""
    out: dict[int, str] = {}
    for m in _EQUALS.finditer(about or ""):
        what = m.group(2).strip()
        for c in re.findall(r"[RGBA]", m.group(1)):
            out.setdefault(NAMES.index(c), what)
    for m in _PAREN.finditer(about or ""):
        out.setdefault(NAMES.index(m.group(2)), m.group(1).strip())
    return out


def should_split(fmt: str, display: str, about: str, channels: int) -> bool:
    if channels < 2:
        return False
    if named_channels(about):
        return True
    if channels == 2:
        return True
    return display == "unit" or "32float" in fmt


def channel_plan(data: np.ndarray, about: str) -> list[dict]:
    """Per channel: {"index", "label", "constant": value or None, "same_as": index or None}."""
    a = np.asarray(data)
    names = named_channels(about)
    plan = []
    for c in range(a.shape[-1]):
        x = a[..., c]
        lo, hi = float(np.nanmin(x)), float(np.nanmax(x))
        same = next((p["index"] for p in plan if p["constant"] is None
                     and np.array_equal(a[..., p["index"]], x, equal_nan=True)), None)
        plan.append({"index": c, "label": f"{NAMES[c]}" + (f": {names[c]}" if c in names else ""),
                     "constant": lo if lo == hi else None, "same_as": same})
    return plan


def channel_display(display: str, label: str) -> str:
    """How one channel's picture maps values: a depth channel as depth (far plane white, the rest
    stretched), else the resource's own way ("unit" 0..1 as is, otherwise its own range)."""
    if "depth" in label.lower():
        return "depth"
    return "unit" if display == "unit" else "auto"
