"""Shader hot reload: watch the WGSL files each pass compiled from (its includes too) and rebuild
the passes whose files changed. A failed rebuild keeps the pass's last good pipeline running
(FrameGraph.reload_pass) and leaves its error here for the panel to show.

The watcher stats the files at most every `interval` seconds (a few dozen stat calls), so it costs
the frame almost nothing.
"""

from __future__ import annotations

import time
from pathlib import Path


class ShaderWatcher:
    def __init__(self, get_graph, interval: float = 0.25):
        self.get_graph = get_graph          # () -> the FrameGraph now in use (it changes on effect switches)
        self.interval = interval
        self.errors: dict[str, str] = {}    # pass -> its last compile error
        self.reloaded: list[str] = []       # passes rebuilt, most recent last
        self._mtimes: dict[Path, float] = {}
        self._next = 0.0

    def _files(self) -> dict[Path, set[str]]:
        by_file: dict[Path, set[str]] = {}
        graph = self.get_graph()
        if graph is None or graph.ctx is None:
            return by_file
        for pass_name, files in graph.ctx.cache.shader_files.items():
            for f in files:
                by_file.setdefault(Path(f), set()).add(pass_name)
        return by_file

    def poll(self, now: float | None = None) -> list[str]:
        """Rebuild what changed since the last poll; returns the passes it tried."""
        now = time.monotonic() if now is None else now
        if now < self._next:
            return []
        self._next = now + self.interval
        changed: set[str] = set()
        for path, passes in self._files().items():
            try:
                m = path.stat().st_mtime_ns
            except OSError:
                continue
            old = self._mtimes.get(path)
            self._mtimes[path] = m
            if old is not None and m != old:
                changed |= passes
        tried = []
        graph = self.get_graph()
        order = [p.name for p in graph.passes] if graph else []
        for name in sorted(changed, key=lambda n: order.index(n) if n in order else len(order)):
            if name not in order:
                continue
            tried.append(name)
            try:
                graph.reload_pass(name)
            except Exception as e:  # a compile or pipeline error: keep the old pipeline, show why
                self.errors[name] = str(e).splitlines()[0] if str(e) else type(e).__name__
            else:
                self.errors.pop(name, None)
                self.reloaded.append(name)
        return tried
