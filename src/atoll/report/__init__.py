"""The frame report: DIR/index.html, written by `atoll capture --report` from the capture in DIR.

It shows the final image first, then walks the frame in pass order the way the
reverse-engineering report does: each pass with what its technique does (the summary paragraph of
its section in docs/, else its one-line purpose; report/docs.py) and links to its WGSL, its cost (GPU ms, CPU ms, draw calls, triangles), its parameters, and its inputs and
outputs as pictures with format and size; resources whose channels hold different things are also
shown one channel at a time (channels.py); a bar chart shows where the frame's time goes. It is one
HTML file with inline CSS and no scripts, linking only the PNGs beside it: it opens offline.

Everything comes from DIR/frame.json and the files listed there, so whatever passes the frame
graph had when it was captured appear, in order. A resource that several passes write (the HDR
target: sky, main pass, fog, ...) is shown as each pass leaves it and as the next pass reads it,
where the capture took snapshots between its writers (plan_snapshots(), before the frame renders);
otherwise as the frame ends, and the page says so.
"""

from __future__ import annotations

import html
import json
import shutil
from pathlib import Path

import numpy as np

from ..gpu.textures import channel_count, is_depth, readable
from ..graph.pass_base import DEPTH_STENCIL
from ..images import atomic_output, viewable, write_png
from .channels import channel_display, channel_plan, should_split

TINY = 128  # resources of at most this many texels are shown as a table of values


def _e(x) -> str:
    return html.escape(str(x), quote=True)


def _ms(x) -> str:
    return "-" if x is None else f"{x:.2f}"


def _channels_of(info: dict) -> int:
    return channel_count(info["format"])


def plan_snapshots(graph) -> dict[str, tuple[str, ...]]:
    """Ask the graph to copy every resource that several passes write after each writer but the
    last (readable colour formats; depth stays as the frame ends), for the frame about to render."""
    plan: dict[str, list[str]] = {}
    for name, writers in graph.writers.items():
        tex = graph.resources.get(name)   # None: an object resource (vegetation_batches)
        if tex is None or len(writers) < 2 or tex.format == DEPTH_STENCIL or is_depth(tex.format) or not readable(tex.format):
            continue
        for w in writers[:-1]:
            plan.setdefault(w, []).append(name)
    graph.snapshot_after = {k: tuple(v) for k, v in plan.items()}
    return graph.snapshot_after


def write_snapshots(out: Path, renderer, meta: dict) -> tuple[dict, dict]:
    """PNGs (and arrays kept in memory) of the graph's snapshots: {(pass, resource): files}."""
    graph = renderer.graph
    files: dict[tuple[str, str], list[str]] = {}
    data: dict[tuple[str, str], np.ndarray] = {}
    if not graph or not graph.snapshots:
        return files, data
    (out / "report").mkdir(exist_ok=True)
    for (after, name), tex in graph.snapshots.items():
        info = meta["resources"].get(name)
        if info is None:
            continue
        layers = tex.size[2]
        arrays = [graph.capture(name, k, after=after) for k in range(layers)]
        names = [f"report/{name}.after-{after}.png"] if layers == 1 else \
            [f"report/{name}.after-{after}.layer{k}.png" for k in range(layers)]
        for f, a in zip(names, arrays):
            write_png(out / f, viewable(a, info["format"], info.get("display", "auto")))
        files[(after, name)] = names
        if layers == 1:
            data[(after, name)] = arrays[0]
    return files, data


class _Resources:
    """Pictures (and channel pictures, value tables) of every captured resource, made once."""

    def __init__(self, out: Path, meta: dict, snap_files: dict | None = None, snap_data: dict | None = None):
        self.out = out
        self.meta = meta
        self.dir = out / "report"
        self.snap_files = snap_files or {}
        self.snap_data = snap_data or {}
        self.arrays: dict = {}   # resource -> array, when the capture kept them in memory (--no-npy)
        self._html: dict[str, str] = {}

    def _data(self, name: str, info: dict):
        if name in self.arrays:
            return self.arrays[name]
        npy = next((f for f in info.get("files", []) if f.endswith(".npy")), None)
        if npy and (self.out / npy).is_file():
            return np.load(self.out / npy)
        return None

    def has_snapshot(self, name: str, after: str) -> bool:
        return (after, name) in self.snap_files

    def figure(self, name: str, small: bool = False, after: str | None = None, big: bool = False) -> str:
        """The resource as the frame ends, or (after=PASS, where a snapshot exists) right after PASS."""
        after = after if after and self.has_snapshot(name, after) else None
        key = (name, small, after, big)
        if key not in self._html:
            self._html[key] = self._figure(name, small, after, big)
        return self._html[key]

    def _figure(self, name: str, small: bool, after: str | None, big: bool = False) -> str:
        info = self.meta["resources"].get(name)
        if info is None:
            return f'<figure class="res missing"><figcaption>{_e(name)}: not in this capture</figcaption></figure>'
        size = "x".join(map(str, info["size"])) + (f"x{info['layers']}" if info.get("layers", 1) > 1 else "")
        state = f' <span class="state">after {_e(after)}</span>' if after else ""
        cap = (f'<b>{_e(name)}</b>{state} <span class="fmt">{_e(info["format"])} {size}</span>'
               f'<br><span class="about">{_e(info.get("about", ""))}</span>')
        if after:
            pngs, data = self.snap_files[(after, name)], self.snap_data.get((after, name))
        else:
            pngs = [f for f in info.get("files", []) if f.endswith(".png")]
            data = self._data(name, info) if pngs else None
        if not pngs:
            why = info.get("capture", "not captured")
            return f'<figure class="res"><div class="none">{_e(why)}</div><figcaption>{cap}</figcaption></figure>'
        w, h = info["size"]
        if data is not None and w * h <= TINY and info.get("layers", 1) == 1:
            return f'<figure class="res">{self._table(data)}<figcaption>{cap}</figcaption></figure>'
        cls = "thumb small" if small else "big" if big else "thumb"
        imgs = "".join(f'<a href="{_e(p)}"><img class="{cls}" src="{_e(p)}" alt="{_e(p)}"></a>' for p in pngs)
        body = f'<div class="layers">{imgs}</div>'
        if not small and data is not None and info.get("layers", 1) == 1 and \
                should_split(info["format"], info.get("display", "auto"), info.get("about", ""), _channels_of(info)):
            body += self._split(name, info, data, after)
        return f'<figure class="res">{body}<figcaption>{cap}</figcaption></figure>'

    def _split(self, name: str, info: dict, data: np.ndarray, after: str | None = None) -> str:
        self.dir.mkdir(exist_ok=True)
        parts = []
        display = info.get("display", "auto")
        for ch in channel_plan(data, info.get("about", "")):
            label = _e(ch["label"])
            if ch["constant"] is not None:
                v = ch["constant"] / (255.0 if data.dtype == np.uint8 else 1.0)
                parts.append(f'<div class="chan const"><span>{label}</span><br>= {v:.4g} everywhere</div>')
                continue
            if ch["same_as"] is not None:
                parts.append(f'<div class="chan const"><span>{label}</span><br>same as {"RGBA"[ch["same_as"]]}</div>')
                continue
            file = f"report/{name}.{'rgba'[ch['index']]}.png" if after is None else \
                f"report/{name}.after-{after}.{'rgba'[ch['index']]}.png"
            one = data[..., ch["index"]: ch["index"] + 1]
            write_png(self.out / file, viewable(one, info["format"], channel_display(display, ch["label"])))
            parts.append(f'<div class="chan"><a href="{_e(file)}"><img class="thumb small" src="{_e(file)}" '
                         f'alt="{_e(file)}"></a><br><span>{label}</span></div>')
        return f'<div class="channels">{"".join(parts)}</div>'

    @staticmethod
    def _table(data: np.ndarray) -> str:
        a = np.asarray(data)
        h, w, c = a.shape
        rows = []
        for y in range(h):
            cells = "".join("<td>" + ", ".join(f"{float(v):.4g}" for v in a[y, x]) + "</td>" for x in range(w))
            rows.append(f"<tr>{cells}</tr>")
        return f'<div class="scroll"><table class="values">{"".join(rows)}</table></div>'


def _bars(passes: list[dict]) -> str:
    key = "gpu_ms" if any(p.get("gpu_ms") is not None for p in passes) else "cpu_ms"
    total = sum(p.get(key) or 0.0 for p in passes) or 1.0
    top = max((p.get(key) or 0.0) for p in passes) or 1.0
    rows = []
    for p in passes:
        v = p.get(key) or 0.0
        rows.append(f'<div class="bar"><a href="#pass-{_e(p["name"])}">{_e(p["name"])}</a>'
                    f'<span class="track"><span class="fill{"" if p.get("enabled", True) else " off"}" '
                    f'style="width:{100 * v / top:.1f}%"></span></span>'
                    f'<span class="num">{v:.2f} ms, {100 * v / total:.0f}%</span></div>')
    what = "GPU time (timestamp queries)" if key == "gpu_ms" else "CPU encode time (no GPU timestamps here)"
    return f'<h2>Where the time goes</h2><p class="note">{what}, {total:.1f} ms in all.</p>{"".join(rows)}'


CSS = """
body{font:14px/1.4 system-ui,sans-serif;margin:0 auto;max-width:1180px;padding:16px 24px;background:#fafafa;color:#222}
h1{margin:0 0 4px} .note,.about,.fmt{color:#666} .fmt{font-family:monospace;font-size:12px}
.summary td{padding:1px 10px 1px 0}
.bar{display:flex;align-items:center;gap:8px;margin:2px 0} .bar a{width:130px;text-align:right}
.track{flex:1;background:#e6e6e6;height:14px} .fill{display:block;height:14px;background:#3a78c2} .fill.off{background:#bbb}
.num{width:130px;font-family:monospace;font-size:12px}
section.pass{background:#fff;border:1px solid #ddd;border-radius:6px;margin:18px 0;padding:10px 16px}
section.pass.off{opacity:.6} section.pass h2{margin:4px 0} .cost{font-family:monospace}
.io{display:flex;flex-wrap:wrap;gap:14px} .io h3{width:100%;margin:8px 0 0;font-size:14px;color:#444}
figure.res{margin:0;max-width:100%} figure.res figcaption{font-size:13px;max-width:520px}
img.thumb{max-width:480px;max-height:300px;border:1px solid #ccc;image-rendering:pixelated;background:#888}
img.thumb.small{max-width:240px;max-height:150px}
img.big{max-width:100%;border:1px solid #ccc} section.final{margin:12px 0}
.technique{max-width:900px} .wgsl{font-family:monospace;font-size:12px} a.more{font-size:12px}
.layers,.channels{display:flex;flex-wrap:wrap;gap:6px} .chan{font-size:12px;max-width:240px}
.chan.const{border:1px dashed #bbb;padding:6px;min-width:120px}
table.values{border-collapse:collapse;font-family:monospace;font-size:12px} table.values td{border:1px solid #ccc;padding:2px 5px}
.params{font-family:monospace;font-size:12px;color:#555} .scroll{max-width:1100px;overflow-x:auto}
.none{color:#a33;font-size:12px} .state{color:#fff;background:#777;border-radius:3px;padding:0 4px;font-size:11px}
"""


def warm_timings(renderer, settings, frames: int = 3) -> dict:
    """Median GPU and CPU ms per pass over `frames` more frames of the same settings: the captured
    frame is the renderer's first, whose times include building pipelines and first uploads."""
    graph = renderer.graph
    graph.snapshot_after = {}  # the timing frames copy nothing
    runs = [renderer.render(settings, readback=False, timings=True).stats for _ in range(frames)]
    out = {}
    for k, st in enumerate(runs[0]):
        gpu = [r[k].gpu_ms for r in runs if r[k].gpu_ms is not None]
        out[st.name] = {"gpu_ms": float(np.median(gpu)) if gpu else None,
                        "cpu_ms": float(np.median([r[k].cpu_ms for r in runs]))}
    return {"frames": frames, "passes": out}


def render_html(out: Path, meta: dict, snap_files: dict | None = None, snap_data: dict | None = None,
                timing: dict | None = None, docs: dict | None = None, wgsl: dict | None = None,
                arrays: dict | None = None) -> str:
    """docs: {pass: (summary, page)} (report/docs.py summaries); wgsl: {pass: [relative links]};
    arrays: {resource: array} held in memory (a capture without .npy files)."""
    from .docs import markdown_inline

    docs, wgsl = docs or {}, wgsl or {}
    res = _Resources(out, meta, snap_files, snap_data)
    res.arrays = arrays or {}
    passes = meta["passes"]
    if timing:  # warm medians replace the first frame's times; the first frame's stay as a note
        warm = timing["passes"]
        passes = [dict(p, first_gpu_ms=p.get("gpu_ms"), first_cpu_ms=p.get("cpu_ms"), **warm.get(p["name"], {}))
                  for p in passes]
    s = meta.get("settings", {})
    tot = dict(meta.get("totals", {}))
    if timing:
        gpus = [p["gpu_ms"] for p in passes if p.get("gpu_ms") is not None]
        tot.update(gpu_ms=sum(gpus) if gpus else None, cpu_ms=sum(p.get("cpu_ms") or 0 for p in passes))
    adapter = meta.get("adapter", {})
    head = (f'<h1>atoll: one frame, pass by pass</h1>'
            f'<p class="note">{s.get("width")}x{s.get("height")}, camera {_e(s.get("camera") or "custom")}, '
            f'time {_e(s.get("time"))}, seed {_e(meta.get("seed"))}, on {_e(adapter.get("device", "?"))} '
            f'({_e(adapter.get("backend", adapter.get("backend_type", "")))}), atoll {_e(meta.get("atoll", ""))}.</p>'
            f'<table class="summary"><tr><td>GPU</td><td>{_ms(tot.get("gpu_ms"))} ms</td><td>CPU encode</td>'
            f'<td>{_ms(tot.get("cpu_ms"))} ms</td><td>draw calls</td><td>{tot.get("draw_calls", "-")}</td>'
            f'<td>triangles</td><td>{tot.get("triangles", 0):,}</td></tr></table>')
    if timing:
        first = meta.get("totals", {}).get("gpu_ms")
        head += (f'<p class="note">Times are medians of {timing["frames"]} frames rendered after the captured '
                 f'one (the captured frame, the renderer\'s first, builds its pipelines: GPU {_ms(first)} ms).</p>')
    toc = " &middot; ".join(f'<a href="#pass-{_e(p["name"])}">{i}. {_e(p["name"])}</a>'
                            for i, p in enumerate(passes, 1))
    final = next((n for n in ("ldr_color", "hdr_color") if n in meta["resources"]), None)
    final_html = (f'<section class="final"><h2>The frame</h2>{res.figure(final, big=True)}</section>'
                  if final else "")
    body = [head, final_html, f'<p>{toc}</p>', _bars(passes)]
    writers = {n: r.get("writers", []) for n, r in meta["resources"].items()}
    order = {p["name"]: k for k, p in enumerate(passes)}
    for i, p in enumerate(passes, 1):
        on = p.get("enabled", True)
        state = "" if on else (" (disabled: what it creates holds its neutral value, "
                               "what it modifies passes through)")
        params = ", ".join(f"{k}={v}" for k, v in (p.get("params") or {}).items())
        later = _later_writers(p, writers, res)
        note = (f'<p class="note">Shown as the frame ends: later passes also write them: '
                f'{_e(", ".join(later))}.</p>') if later else ""
        # an input as this pass finds it: after its last writer before this pass (what it
        # modifies, it reads too)
        mods = [r for r in p.get("writes", []) if writers.get(r, [p["name"]])[0] != p["name"]]
        ins = "".join(res.figure(r, small=True, after=_last_writer_before(writers.get(r, []), order, i - 1))
                      for r in p.get("reads", []) + mods) or '<p class="note">none</p>'
        outs = "".join(res.figure(r, after=p["name"]) for r in p.get("writes", []))
        first = (f' <span class="note">(captured frame: GPU {_ms(p["first_gpu_ms"])} ms)</span>'
                 if "first_gpu_ms" in p else "")
        summary, page = docs.get(p["name"], (None, None))
        about = (f'<p class="technique">{markdown_inline(summary)}'
                 + (f' <a class="more" href="report/docs/{_e(page.name)}">more in docs/{_e(page.name)}</a>' if page else "")
                 + f'</p><p class="note">{_e(p.get("purpose", ""))}</p>') if summary else f'<p>{_e(p.get("purpose", ""))}</p>'
        links = wgsl.get(p["name"], [])
        if links:
            about += ('<p class="wgsl">WGSL: ' + ", ".join(f'<a href="{_e(f)}">{_e(f.rsplit("/", 1)[-1])}</a>'
                                                         for f in links) + "</p>")
        body.append(
            f'<section class="pass{"" if on else " off"}" id="pass-{_e(p["name"])}">'
            f'<h2>{i}. {_e(p["name"])}{state}</h2>{about}'
            f'<p class="cost">GPU {_ms(p.get("gpu_ms"))} ms &middot; CPU {_ms(p.get("cpu_ms"))} ms &middot; '
            f'{p.get("draw_calls", 0)} draw calls &middot; {p.get("triangles", 0):,} triangles{first}</p>'
            + (f'<p class="params">params: {_e(params)}</p>' if params else "") + note +
            f'<div class="io"><h3>reads</h3>{ins}</div><div class="io"><h3>writes</h3>{outs}</div></section>')
    return (f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>atoll frame report</title>'
            f'<meta name="viewport" content="width=device-width,initial-scale=1"><style>{CSS}</style></head>'
            f'<body>{"".join(body)}</body></html>\n')


def _later_writers(p: dict, writers: dict, res: _Resources) -> list[str]:
    """Passes after `p` that write what it writes, where no snapshot shows p's own result."""
    out: list[str] = []
    for r in p.get("writes", []):
        ws = writers.get(r, [])
        if p["name"] in ws and not res.has_snapshot(r, p["name"]):
            out += ws[ws.index(p["name"]) + 1:]
    return list(dict.fromkeys(out))


def _last_writer_before(writers: list[str], order: dict[str, int], index: int) -> str | None:
    before = [w for w in writers if order.get(w, 1 << 30) < index]
    return before[-1] if before else None


def write_report(out_dir: str | Path, renderer=None, settings=None, timing_frames: int = 3,
                 arrays: dict | None = None, docs_folder: Path | None = None) -> Path:
    """Write DIR/index.html (and DIR/report/*.png: channel pictures, snapshots between writers)
    from the capture in DIR. `renderer` (the one that rendered it) gives the graph's snapshots;
    with `settings` too, it renders `timing_frames` more frames for warm per-pass times
    (DIR/report/timing.json). arrays: the resources' data when no .npy files were written.
    docs_folder: the technique pages (default: the repository's docs/, report/docs.py); the
    pages quoted are copied into DIR/report/docs/, each pass's WGSL into DIR/report/wgsl/."""
    from . import docs as docs_mod

    out = Path(out_dir)
    meta = json.loads((out / "frame.json").read_text())
    docs = docs_mod.summaries(docs_folder)
    if docs:
        (out / "report" / "docs").mkdir(parents=True, exist_ok=True)
        for page in {page for _, page in docs.values()}:
            shutil.copyfile(page, out / "report" / "docs" / page.name)
    if renderer is not None and renderer.graph is not None:
        passes = renderer.graph.passes
    else:
        from ..frame.frame import build_passes

        passes = build_passes()
    wgsl = docs_mod.copy_wgsl(passes, out)
    snap_files, snap_data = write_snapshots(out, renderer, meta) if renderer is not None else ({}, {})
    timing = None
    if renderer is not None and settings is not None and timing_frames > 0:
        timing = warm_timings(renderer, settings, timing_frames)
        (out / "report").mkdir(exist_ok=True)
        with atomic_output(out / "report" / "timing.json") as tmp:
            tmp.write_text(json.dumps(timing, indent=2))
    page = out / "index.html"
    with atomic_output(page) as tmp:   # removed on any failure (a full disk), renamed into place when whole
        tmp.write_text(render_html(out, meta, snap_files, snap_data, timing, docs, wgsl, arrays))
    return page
