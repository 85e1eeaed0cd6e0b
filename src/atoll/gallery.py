"""`atoll gallery`: the camera presets at a set of hours, plus snow and night, on one contact sheet.

    atoll gallery --out out/gallery [--width 320 --height 180] [--jpeg docs/gallery.jpg]

writes DIR/sheet.png (the tiles in a grid: one row per camera preset, one column per tile
setting), DIR/tiles/CAMERA-NAME.png and DIR/index.html (the sheet's tiles with the settings of
each), with a progress bar on stderr (one plain line per tile where stderr is no terminal).
`--jpeg PATH` also writes the sheet as a small JPEG (the one docs/gallery.jpg the README shows).
"""

from __future__ import annotations

import html
import json
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

CAMERAS = ("overview", "beach", "summit", "sea")


@dataclass(frozen=True)
class Column:
    name: str
    time: str
    extra: dict = field(default_factory=dict)   # further Settings fields (snow, frozen_sea)


COLUMNS = (
    Column("dawn", "06:30"), Column("noon", "12:00"), Column("dusk", "17:30"),
    Column("moon", "19:30"), Column("night", "23:00"), Column("snow", "10:00", {"snow": 6.0, "frozen_sea": True}),
)


class Bar:
    """`[#####-----] 5/24 beach dusk  12.3 s` redrawn in place on a terminal, else one line per step."""

    def __init__(self, total: int, stream=None, width: int = 30):
        self.total, self.width, self.stream = total, width, stream or sys.stderr
        self.tty = getattr(self.stream, "isatty", lambda: False)()
        self.t0 = time.perf_counter()

    def step(self, done: int, label: str) -> None:
        fill = round(self.width * done / self.total)
        line = (f"atoll: gallery [{'#' * fill}{'-' * (self.width - fill)}] {done}/{self.total} {label}"
                f"  {time.perf_counter() - self.t0:.1f} s")
        if self.tty:
            self.stream.write("\r" + line + ("\n" if done == self.total else ""))
        else:
            self.stream.write(line + "\n")
        self.stream.flush()


def _settings(camera: str, col: Column, width: int, height: int):
    from .api import Settings

    return Settings(width=width, height=height, camera=camera, time=col.time, **col.extra)


def _index_html(rows: list[list[dict]], size: tuple[int, int], columns) -> str:
    w, h = size
    head = "".join(f"<th>{html.escape(c.name)} {html.escape(c.time)}</th>" for c in columns)
    body = []
    for row in rows:
        cells = []
        for t in row:
            about = html.escape(json.dumps(t["settings"], sort_keys=True))
            cells.append(f'<td><img src="{html.escape(t["file"])}" width="{w}" height="{h}" title="{about}">'
                         f'<br><code>{about}</code></td>')
        body.append(f"<tr><th>{html.escape(row[0]['settings']['camera'])}</th>{''.join(cells)}</tr>")
    return ("<!doctype html><meta charset=utf-8><title>atoll gallery</title>"
            "<style>body{font:13px sans-serif;background:#222;color:#ddd}td{vertical-align:top;width:"
            f"{w}px}}code{{font-size:10px;word-break:break-all}}</style>"
            '<h1>atoll gallery</h1><p><a href="sheet.png">sheet.png</a></p>'
            f"<table><tr><th></th>{head}</tr>{''.join(body)}</table>\n")


def run(out: Path, width: int = 320, height: int = 180, jpeg: Path | None = None, renderer=None,
        stream=None, cameras=CAMERAS, columns=COLUMNS) -> Path:
    """Render every tile, write the sheet, the tiles and index.html under `out`; returns the sheet."""
    from .api import Renderer
    from .images import write_png
    from .io_safety import atomic_output

    (out / "tiles").mkdir(parents=True, exist_ok=True)
    bar = Bar(len(cameras) * len(columns), stream)
    own = renderer is None
    r = Renderer() if own else renderer
    sheet = np.zeros((height * len(cameras), width * len(columns), 3), np.uint8)
    rows, done = [], 0
    try:
        for i, cam in enumerate(cameras):
            row = []
            for j, col in enumerate(columns):
                img = r.render(_settings(cam, col, width, height)).image[..., :3]
                name = f"tiles/{cam}-{col.name}.png"
                write_png(out / name, img)
                sheet[i * height:(i + 1) * height, j * width:(j + 1) * width] = img
                row.append({"file": name, "settings": {"camera": cam, "time": col.time, "width": width,
                                                       "height": height, **col.extra}})
                done += 1
                bar.step(done, f"{cam} {col.name}")
            rows.append(row)
    finally:
        if own:
            r.close()
    write_png(out / "sheet.png", sheet)
    with atomic_output(out / "index.html") as tmp:
        Path(tmp).write_text(_index_html(rows, (width, height), columns))
    if jpeg is not None:
        write_jpeg(jpeg, sheet)
    return out / "sheet.png"


def write_jpeg(path: Path, pixels: np.ndarray, limit: int = 400_000) -> None:
    """The sheet as a JPEG at the best quality that stays under `limit` bytes."""
    import io

    from PIL import Image

    from .io_safety import atomic_output

    for q in (85, 75, 65, 55, 45):
        buf = io.BytesIO()
        Image.fromarray(pixels).save(buf, format="JPEG", quality=q, optimize=True)
        if buf.tell() <= limit:
            break
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_output(path) as tmp:
        Path(tmp).write_bytes(buf.getvalue())
