"""The HUD's font atlas, rasterised at start-up with Pillow from the font Pillow ships
(ImageFont.load_default(size): a FreeType font bundled with the package).

Each printable ASCII glyph is drawn once into a one-channel atlas; its metrics say where it
lands: a glyph drawn with its pen at (x, baseline) covers the atlas rectangle (u, v, w, h) at
pixel (round(x) + left, baseline + top); the pen then moves by `advance`. A solid 4x4 white block
(`solid`) fills rectangles (bars, the compass band) from the same texture.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FIRST, LAST = 32, 126


@dataclass(frozen=True)
class Glyph:
    u: int       # atlas rectangle, pixels
    v: int
    w: int
    h: int
    left: int    # offset of the rectangle from the pen at the baseline (top is negative: above)
    top: int
    advance: float


@dataclass
class FontAtlas:
    pixels: np.ndarray            # (H, W) uint8 coverage
    glyphs: dict[str, Glyph]
    size: int                     # font size in pixels
    ascent: int
    descent: int
    solid: tuple[int, int, int, int]

    def glyph(self, ch: str) -> Glyph:
        return self.glyphs.get(ch) or self.glyphs["?"]

    def width(self, text: str) -> float:
        return sum(self.glyph(c).advance for c in text)


def build_atlas(size: int, width: int = 512) -> FontAtlas:
    from PIL import Image, ImageDraw, ImageFont

    font = ImageFont.load_default(size)
    ascent, descent = font.getmetrics()
    row_h = ascent + descent + 2
    cells, x, y = [], 1, 1
    for code in range(FIRST, LAST + 1):
        ch = chr(code)
        l, t, r, b = (int(v) for v in font.getbbox(ch, anchor="ls"))
        w, h = max(r - l, 0), max(b - t, 0)
        if x + w + 1 > width:
            x, y = 1, y + row_h
        cells.append((ch, x, y, w, h, l, t, float(font.getlength(ch))))
        x += w + 2
    height = y + row_h + 6
    atlas = Image.new("L", (width, height), 0)
    draw = ImageDraw.Draw(atlas)
    glyphs = {}
    for ch, gx, gy, w, h, l, t, adv in cells:
        if w and h:  # draw with the pen placed so the glyph's box starts at (gx, gy)
            draw.text((gx - l, gy - t), ch, font=font, fill=255, anchor="ls")
        glyphs[ch] = Glyph(gx, gy, w, h, l, t, adv)
    pixels = np.array(atlas, np.uint8)
    # the solid block sits below the last row of glyphs
    solid = (1, height - 5, 4, 4)
    pixels[solid[1]:solid[1] + 4, 1:5] = 255
    return FontAtlas(pixels, glyphs, size, ascent, descent, solid)
