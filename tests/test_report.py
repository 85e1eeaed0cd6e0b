"""The frame report: `atoll capture --report` writes DIR/index.html that walks frame.json's passes in
order, links only files that exist, names channels that carry different things, draws the time
chart from the measured GPU ms, and opens in headless Chromium without errors."""

from __future__ import annotations

import html
import json
import re
import shutil
import subprocess
from html.parser import HTMLParser

import numpy as np
import pytest
from PIL import Image

from atoll.images import viewable
from atoll.report.channels import channel_display, channel_plan, named_channels, should_split


class _Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.sections: list[str] = []
        self.links: list[str] = []
        self.tags: set[str] = set()
        self.bars: list[tuple[str, float]] = []
        self._bar: str | None = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.add(tag)
        if tag == "section" and a.get("id", "").startswith("pass-"):
            self.sections.append(a["id"][5:])
        for k in ("src", "href"):
            if a.get(k):
                self.links.append(a[k])
        if tag == "a" and a.get("href", "").startswith("#") and self._bar is None:
            self._bar = a["href"][6:]
        if tag == "span" and "fill" in (a.get("class") or "") and self._bar:
            self.bars.append((self._bar, float(re.search(r"width:([\d.]+)%", a["style"]).group(1))))
            self._bar = None

    def handle_endtag(self, tag):
        if tag == "div":
            self._bar = None


@pytest.fixture(scope="module")
def report(beach_capture):
    return beach_capture   # conftest: one capture --report of the beach, shared with test_cli


def test_the_page_walks_every_pass_in_order(report):
    meta = json.loads((report / "frame.json").read_text())
    page = _Page()
    text = (report / "index.html").read_text()
    page.feed(text)
    assert page.sections == [p["name"] for p in meta["passes"]]
    for p in meta["passes"]:                         # purpose and cost printed with each pass
        assert p["purpose"] in html.unescape(text)
        if p["gpu_ms"] is not None:                  # the captured frame's own time
            assert f"captured frame: GPU {p['gpu_ms']:.2f} ms" in text
    # offline: no scripts, nothing fetched from elsewhere, every linked file exists
    assert "script" not in page.tags and "link" not in page.tags
    assert not re.search(r"(src|href)=\"(https?:)?//", text)
    files = [l for l in page.links if not l.startswith("#")]
    assert files and all((report / f).is_file() for f in files), [f for f in files if not (report / f).is_file()]
    # every captured picture is on the page
    for info in meta["resources"].values():
        w, h = info["size"]
        for f in info.get("files", []):
            if f.endswith(".png") and w * h > 128:
                assert f in files


def test_the_bar_chart_is_the_measured_gpu_time(report):
    """Bars are the warm frames' median GPU ms (report/timing.json) per pass, in pass order; the
    captured frame's own times are printed too."""
    meta = json.loads((report / "frame.json").read_text())
    timing = json.loads((report / "report" / "timing.json").read_text())
    assert timing["frames"] >= 1 and list(timing["passes"]) == [p["name"] for p in meta["passes"]]
    text = (report / "index.html").read_text()
    page = _Page()
    page.feed(text)
    gpu = {n: t["gpu_ms"] or 0.0 for n, t in timing["passes"].items()}
    for n, t in timing["passes"].items():
        if t["gpu_ms"] is not None:
            assert f"GPU {t['gpu_ms']:.2f} ms &middot; CPU {t['cpu_ms']:.2f} ms" in text
    assert [n for n, _ in page.bars] == list(gpu)
    top = max(gpu.values())
    for name, width in page.bars:
        assert width == pytest.approx(100 * gpu[name] / top, abs=0.06)


def test_channels_that_carry_different_things_are_shown_apart(report):
    meta = json.loads((report / "frame.json").read_text())
    text = (report / "index.html").read_text()
    split = 0
    for name, info in meta["resources"].items():
        if "files" not in info or info.get("layers", 1) > 1 or info["size"][0] * info["size"][1] <= 128:
            continue
        data = np.load(report / f"{name}.npy")
        if not should_split(info["format"], info["display"], info["about"], data.shape[-1]):
            assert not list((report / "report").glob(f"{name}.?.png"))
            continue
        for ch in channel_plan(data, info["about"]):
            png = report / "report" / f"{name}.{'rgba'[ch['index']]}.png"
            if ch["constant"] is not None or ch["same_as"] is not None:
                assert not png.exists()
                continue
            split += 1
            shown = np.asarray(Image.open(png)).astype(int)
            x = data[..., ch["index"]].astype(np.float64) / (255 if data.dtype == np.uint8 else 1)
            mode = channel_display(info["display"], ch["label"])
            if mode == "unit":                     # 0..1 as is
                ref = np.round(np.clip(np.nan_to_num(x), 0, 1) * 255)
            elif mode == "depth":                  # far plane white, the rest sqrt-stretched to its farthest
                top = x[x < 1].max() if (x < 1).any() else 1.0
                ref = np.where(x >= 1, 255, np.round(np.sqrt(np.clip(x / top, 0, 1)) * 235))
            else:                                  # stretched to the channel's own range
                ref = viewable(data[..., ch["index"]:ch["index"] + 1], info["format"])
            assert np.abs(shown - ref).max() <= 1, (name, ch)
            assert ch["label"].split(":")[0] in "RGBA" and ch["label"] in html.unescape(text)
    assert split >= 2


def test_a_resource_is_shown_between_its_writers(report):
    """Each writer but the last shows its own snapshot of a resource several passes write, and the
    next pass reads that same picture; the last writer shows the frame's final capture."""
    meta = json.loads((report / "frame.json").read_text())
    text = (report / "index.html").read_text()
    sections = {m.group(1): m.group(2)
                for m in re.finditer(r'<section[^>]*id="pass-([^"]+)">(.*?)</section>', text, re.S)}
    checked = 0
    for name, info in meta["resources"].items():
        ws = info["writers"]
        if len(ws) < 2 or info["format"].startswith("depth") or "files" not in info or info.get("layers", 1) > 1:
            continue
        for w, nxt in zip(ws, ws[1:]):
            snap = f"report/{name}.after-{w}.png"
            assert (report / snap).is_file() and snap in sections[w]
            assert snap in sections[nxt]                        # the next writer reads it
            checked += 1
        assert f'src="{name}.png"' in sections[ws[-1]]
    assert checked >= 2


def test_snapshot_after_the_last_writer_is_the_final_resource(renderer):
    from atoll.api import Settings
    from atoll.report import plan_snapshots

    s = Settings(width=160, height=90, camera="beach")
    graph = renderer.prepare(s)
    try:
        plan = plan_snapshots(graph)
        planned = [n for n in graph.writers if any(n in v for v in plan.values())]
        name = "hdr_color" if "hdr_color" in planned else planned[0]  # sky, then the main pass over it
        ws = graph.writers[name]
        graph.snapshot_after[ws[-1]] = graph.snapshot_after.get(ws[-1], ()) + (name,)
        renderer.render(s)
        final = graph.capture(name)
        assert np.array_equal(graph.capture(name, after=ws[-1]), final)
        # and the first writer's copy is an earlier state, not the final one
        assert not np.array_equal(graph.capture(name, after=ws[0]), final)
    finally:
        graph.snapshot_after = {}                               # other tests' frames pay nothing


def test_channel_names_come_from_the_about_line():
    assert named_channels("ambient occlusion: R = SSAO (blurred), G = terrain AO, 1 = open") == \
        {0: "SSAO (blurred)", 1: "terrain AO"}
    assert named_channels("R = A = static AO, G = sky access") == {0: "static AO", 3: "static AO", 1: "sky access"}
    assert named_channels("raw SSAO before the blur (R), centre linear depth (G)") == \
        {0: "raw SSAO before the blur", 1: "centre linear depth"}
    assert named_channels("the final image, sRGB-encoded") == {}
    assert not should_split("rgba8unorm", "auto", "the final image, sRGB-encoded", 4)
    assert should_split("rgba8unorm", "auto", "R = SSAO, G = terrain AO", 4)
    plan = channel_plan(np.stack([np.eye(3), np.eye(3), np.ones((3, 3))], -1), "")
    assert plan[1]["same_as"] == 0 and plan[2]["constant"] == 1.0 and plan[0]["constant"] is None


def test_it_opens_in_headless_chromium(report, tmp_path):
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if not chromium:
        pytest.skip("chromium is not installed (Debian: apt-get install chromium; .ci/run installs it)")
    shot = tmp_path / "page.png"
    r = subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                        "--disable-background-networking", "--disable-component-update", "--disable-sync",
                        f"--user-data-dir={tmp_path / 'profile'}", "--enable-logging=stderr", "--v=0",
                        "--window-size=1200,2400", f"--screenshot={shot}", (report / "index.html").as_uri()],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    # the page has no scripts: any console line (an error, a blocked load) is a fault
    for bad in ("ERR_FILE_NOT_FOUND", "Failed to load resource", "Uncaught", ":CONSOLE"):
        assert bad not in r.stderr, [l for l in r.stderr.splitlines() if bad in l]
    img = np.asarray(Image.open(shot).convert("RGB")).astype(int)
    assert img.shape[:2] == (2400, 1200)
    # the page drew text, bars and pictures: far from one flat colour, and the chart's blue is there
    assert img.std() > 20
    blue = (np.abs(img - [0x3A, 0x78, 0xC2]).max(axis=-1) <= 6).sum()
    assert blue > 500
    shutil.copy(shot, report / "chromium.png")   # kept beside the report for a person to look at
