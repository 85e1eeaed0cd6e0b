"""The HUD's layout: quads in screen pixels with atlas rectangles and colours, built on the CPU.

A quad is one row of a (N, 12) float32 array: x0, y0, x1, y1 (pixels, origin top-left),
u0, v0, u1, v1 (atlas pixels), r, g, b, a (display-encoded colour, alpha = opacity). Elements:
a compass band at the top (headings from the camera's yaw, north = +Y), health and energy bars
and the ammo count at the bottom right, a line of text at the bottom left, and optionally the
timing overlay (each pass's GPU ms) at the top left. Sizes follow the screen height.
"""

from __future__ import annotations

import math

import numpy as np

from .font import FontAtlas

WHITE = (0.92, 0.95, 0.90, 0.95)
GREEN = (0.55, 0.95, 0.62, 0.9)
DIM = (0.02, 0.05, 0.04, 0.45)


def text_quads(atlas: FontAtlas, text: str, x: float, baseline: int, color) -> list[list[float]]:
    """One quad per visible letter: the pen starts at x and moves by each glyph's advance."""
    quads, pen = [], float(x)
    for ch in text:
        g = atlas.glyph(ch)
        if g.w and g.h:
            gx, gy = int(round(pen)) + g.left, int(baseline) + g.top
            quads.append([gx, gy, gx + g.w, gy + g.h, g.u, g.v, g.u + g.w, g.v + g.h, *color])
        pen += g.advance
    return quads


def rect_quad(atlas: FontAtlas, x0, y0, x1, y1, color) -> list[float]:
    u, v, w, h = atlas.solid
    return [round(x0), round(y0), round(x1), round(y1), u + 1, v + 1, u + w - 1, v + h - 1, *color]


def heading_deg(camera) -> float:
    fwd = camera.basis()[2]
    return math.degrees(math.atan2(fwd[0], fwd[1])) % 360.0


def compass(atlas: FontAtlas, width: int, unit: float, heading: float) -> list[list[float]]:
    cx, top, half = width / 2, round(12 * unit), round(180 * unit)
    band = round(atlas.size * 1.6)
    quads = [rect_quad(atlas, cx - half, top, cx + half, top + band, DIM)]
    px_per_deg = half / 60.0
    names = {0: "N", 45: "NE", 90: "E", 135: "SE", 180: "S", 225: "SW", 270: "W", 315: "NW"}
    for mark in range(0, 360, 15):
        off = (mark - heading + 540.0) % 360.0 - 180.0
        if abs(off) > 58:
            continue
        x = cx + off * px_per_deg
        if mark in names:
            t = names[mark]
            quads += text_quads(atlas, t, x - atlas.width(t) / 2, top + band - round(5 * unit), WHITE)
        else:
            quads.append(rect_quad(atlas, x - 1, top + band * 0.55, x + 1, top + band - 3 * unit, WHITE))
    quads.append(rect_quad(atlas, cx - 1, top - 4 * unit, cx + 1, top + band + 4 * unit, GREEN))
    return quads


def bars(atlas: FontAtlas, width: int, height: int, unit: float, health: float, energy: float):
    quads, w, h = [], round(220 * unit), max(round(8 * unit), 3)
    x1, y = width - round(24 * unit), height - round(28 * unit)
    step = h + atlas.ascent + atlas.descent + 2  # a bar and its label, at any font size
    for label, value, color, dy in (("HEALTH", health, (0.85, 0.95, 0.85, 0.9), 0),
                                    ("ENERGY", energy, (0.45, 0.80, 1.0, 0.9), -step)):
        y0 = y + dy
        quads.append(rect_quad(atlas, x1 - w, y0, x1, y0 + h, DIM))
        quads.append(rect_quad(atlas, x1 - w, y0, x1 - w + round(w * value), y0 + h, color))
        quads += text_quads(atlas, label, x1 - w, y0 - atlas.descent - 1, WHITE)
    return quads


def hud_quads(atlas: FontAtlas, width: int, height: int, camera, timings: dict | None = None,
              message: str = "Reach the summit before dusk", ammo: tuple[int, int] = (30, 120)) -> np.ndarray:
    unit = height / 720.0
    quads = compass(atlas, width, unit, heading_deg(camera)) if camera is not None else []
    quads += bars(atlas, width, height, unit, 0.8, 0.55)
    ammo_text = f"{ammo[0]} | {ammo[1]}"
    line = atlas.ascent + atlas.descent
    bars_top = height - round(28 * unit) - 2 * (max(round(8 * unit), 3) + line + 2)
    quads += text_quads(atlas, ammo_text, width - round(24 * unit) - atlas.width(ammo_text),
                        bars_top - atlas.descent - 2, WHITE)
    quads += text_quads(atlas, message, round(24 * unit), height - round(24 * unit), WHITE)
    if timings is not None:
        quads += timing_quads(atlas, height, timings).tolist()
    return np.asarray(quads, np.float32).reshape(-1, 12)


def timing_quads(atlas: FontAtlas, height: int, timings: dict | None) -> np.ndarray:
    """The timing overlay: a name and GPU ms per pass, and the total, at the top left."""
    unit, line = height / 720.0, atlas.ascent + atlas.descent
    rows = [f"{name}  {ms:.3f} ms" for name, ms in (timings or {}).items()]
    rows.append(f"GPU total  {sum((timings or {}).values()):.3f} ms" if timings else "GPU ms: next frame")
    longest = max(atlas.width(r) for r in rows)
    quads = [rect_quad(atlas, 8 * unit, 8 * unit, 16 * unit + longest, 12 * unit + line * len(rows), DIM)]
    for i, row in enumerate(rows):
        quads += text_quads(atlas, row, 12 * unit, round(8 * unit) + atlas.ascent + line * i, WHITE)
    return np.asarray(quads, np.float32).reshape(-1, 12)
