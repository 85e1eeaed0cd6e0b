"""A one-line status while a slow first frame is built (`atoll render`, `capture`, `bench`).

The Renderer names its stages through `Renderer.progress(stage)` (opening the device, building the
island, uploading the objects, compiling the pipelines and baking impostors, reading back);
`FirstFrameStatus` shows the current one with the seconds so far, once the work has taken more
than `after` seconds, on one line redrawn in place on a terminal, and clears it when done. Where
stderr is no terminal (logs, CI, tests that count stderr lines) it writes nothing, unless
ATOLL_PROGRESS=1, which prints one plain line per stage instead.
"""

from __future__ import annotations

import os
import sys
import threading
import time


class FirstFrameStatus:
    def __init__(self, stream=None, after: float = 1.0, interval: float = 0.25, plain: bool | None = None):
        self.stream = stream or sys.stderr
        self.after, self.interval = after, interval
        tty = getattr(self.stream, "isatty", lambda: False)()
        self.plain = (os.environ.get("ATOLL_PROGRESS") == "1" and not tty) if plain is None else plain
        self.enabled = tty or self.plain
        self.stage = "starting"
        self.t0 = time.perf_counter()
        self._shown = False
        self._printed: set[str] = set()
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None

    def __call__(self, stage: str) -> None:
        """The renderer's progress callback: the stage now running."""
        self.stage = stage
        self._draw()

    def __enter__(self) -> "FirstFrameStatus":
        self.t0 = time.perf_counter()
        if self.enabled and not self.plain:
            self._thread = threading.Thread(target=self._tick, name="atoll-status", daemon=True)
            self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=1.0)
        with self._lock:
            if self._shown and not self.plain:
                self.stream.write("\r\x1b[K")   # the status line goes; the result line takes its place
                self.stream.flush()

    def _tick(self) -> None:
        while not self._stop.wait(self.interval):
            self._draw()

    def _draw(self) -> None:
        if not self.enabled or self._stop.is_set():
            return
        elapsed = time.perf_counter() - self.t0
        if elapsed < self.after:
            return
        with self._lock:
            if self.plain:
                if self.stage not in self._printed:
                    self._printed.add(self.stage)
                    self.stream.write(f"atoll: {self.stage} ({elapsed:.1f} s)\n")
            else:
                self.stream.write(f"\r\x1b[Katoll: {self.stage}... {elapsed:.0f} s")
            self._shown = True
            self.stream.flush()


def notify(renderer, stage: str) -> None:
    """Tell the renderer's progress callback (if any) that `stage` starts."""
    cb = getattr(renderer, "progress", None)
    if cb is not None:
        cb(stage)
