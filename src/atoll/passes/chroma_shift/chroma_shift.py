"""Chroma shift (crysis-techniques.md section 24, CE5's CA_SharpeningPS): red is sampled at
(uv - 0.5)(1 + 2s/W) + 0.5, blue at (uv - 0.5)(1 - 2s/W) + 0.5, green where it is; s = `amount`
in pixels at the output's width. The screen centre keeps its colour and the fringes widen
toward the edges. In HDR, after the other camera effects, over a copy of hdr_color (a
full-screen fragment pass). Amount 0 (the default) leaves the image as it is (nothing runs);
`atoll render --chroma-shift PIXELS`.
"""

from __future__ import annotations

from ...graph import Setting
from ...graph.fullscreen import HdrFilterPass, hdr_filter


class ChromaShiftPass(HdrFilterPass):
    name = "chroma_shift"
    purpose = "chromatic aberration: red scaled out, blue scaled in about the screen centre"
    settings = {"amount": Setting(0.0, "chroma shift: fringe width in pixels at the output's width (0: off)", range=(-64, 64),
                                flag="chroma-shift", metavar="PIXELS")}
    programs = hdr_filter("chroma_shift.wgsl", "lin")
