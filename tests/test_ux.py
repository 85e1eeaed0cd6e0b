"""What a new user meets first (issue [ux]): every README command block runs (the slow ones under
-m slow), the examples' script and notebook run, the Python API's manners (atoll.Renderer,
Frame._repr_png_, a short repr, close(), the CLI's Settings names), help texts with their
examples and "did you mean", the first frame's status line, and the frame report's technique
paragraphs, WGSL links, final image first and --no-npy."""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import atoll
from atoll.api import Settings

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
TINY = dict(width=160, height=90)


# ---------------------------------------------------------------- README command blocks

def _sh_blocks() -> list[str]:
    """Every command line of the README's ```sh blocks (indented ones too), comments dropped."""
    lines = []
    for block in re.findall(r"^[ ]*```sh\n(.*?)^[ ]*```", README, re.S | re.M):
        for line in block.splitlines():
            line = line.strip()
            if line and not line.startswith("#"):
                lines.append(line)
    return lines


SKIP = [   # (pattern, why) the README commands this test cannot run here
    (r"^make ", "make sets the machine up (venv, apt-get) and runs the whole suite"),
    (r"^pip install", "installing: the package is installed already"),
    (r"atoll view", "needs a display: tests/test_viewer.py runs the viewer under Xvfb"),
    (r"--ray ray://", "needs a running Ray cluster"),
    (r"benchmarks/gpu\.sh", "an NVIDIA machine's benchmark"),
    (r"compare_panda3d", "installs Panda3D into its own venv (network) and runs for minutes"),
]
FAST = [r"atoll passes", r"examples/make_assets\.py"]


def _argv(line: str) -> tuple[list[str], dict]:
    """The README line as an argv for this interpreter, at a tiny size; (argv, extra env)."""
    words = shlex.split(line, comments=True)
    env = {}
    while words and re.fullmatch(r"[A-Z_]+=.*", words[0]):
        k, v = words.pop(0).split("=", 1)
        env[k] = str(ROOT / v) if k == "PYTHONPATH" else v
    head = words[0]
    if head in (".venv/bin/atoll", "atoll"):
        words = [sys.executable, "-m", "atoll"] + words[1:]
    elif head == ".venv/bin/python":
        words = [sys.executable] + words[1:]
    out = []
    it = iter(range(len(words)))
    for i in it:
        w = words[i]
        nxt = words[i + 1] if i + 1 < len(words) else None
        if w in ("--width", "--height") and nxt:
            out += [w, "160" if w == "--width" else "90"]
            next(it)
        elif w == "--frames" and nxt and nxt.isdigit():
            out += [w, "2"]
            next(it)
        elif w == "--range" and nxt:
            out += [w, "0:2"]
            next(it)
        elif w == "--sizes" and nxt:
            out += [w, "160x90"]
            next(it)
        elif w == "--clutter" and nxt:
            out += [w, "20"]
            next(it)
        else:
            out.append(w)
    if "sequence" in out and "--range" not in out:
        out += ["--range", "0:2"]
    if any(w in ("render", "capture", "bench", "sequence") for w in out[3:4]) and "--width" not in out:
        out += ["--width", "160", "--height", "90"]
    if any(w.endswith("soak.py") for w in out):   # 2 frames: sampled at 1 and 2, growth from 1
        out += ["--at", "1,2", "--warmup", "1"]
    return out, env


def _cases():
    for line in _sh_blocks():
        why = next((w for p, w in SKIP if re.search(p, line)), None)
        marks = [pytest.mark.skip(reason=why)] if why else \
            [] if any(re.search(p, line) for p in FAST) else [pytest.mark.slow]
        yield pytest.param(line, marks=marks, id=line[:60])


@pytest.fixture
def workdir(tmp_path):
    """A folder holding a copy of examples/ (make_assets.py rewrites beside itself), the sources
    the README names by relative path, and nothing else."""
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    for name in ("benchmarks", "src"):
        (tmp_path / name).symlink_to(ROOT / name)
    return tmp_path


def test_the_readme_has_command_blocks_for_every_command():
    lines = _sh_blocks()
    for cmd in ("render", "capture", "passes", "sequence", "bench", "view"):
        assert any(f"atoll {cmd}" in line for line in lines), cmd
    assert any("examples/scene.toml" in line for line in lines)
    assert any("examples/fly.toml" in line for line in lines)


@pytest.mark.parametrize("line", list(_cases()))
def test_readme_command_runs(line, workdir):
    argv, env = _argv(line)
    r = subprocess.run(argv, cwd=workdir, capture_output=True, text=True, timeout=900,
                       env={**os.environ, **env})
    if "soak.py" in line:   # two frames cannot judge growth (exit 1 past a bound): it ran and reported
        assert r.returncode in (0, 1) and "2 frames at 160x90" in r.stdout + r.stderr, r.stderr[-3000:]
    else:
        assert r.returncode == 0, f"{argv}\n{r.stderr[-3000:]}"
    assert "Traceback" not in r.stderr
    if "make_assets.py" in line:   # the committed assets are what the script makes
        for name in ("hill.png", "crate.glb"):
            assert (workdir / "examples" / name).read_bytes() == (ROOT / "examples" / name).read_bytes(), name


def test_readme_scene_example_is_the_shipped_file():
    block = re.search(r"```toml\n(.*?)```", README, re.S).group(1)
    shipped = (ROOT / "examples" / "scene.toml").read_text()
    assert shipped.endswith(block)
    for name in ("hill.png", "crate.glb"):
        assert (ROOT / "examples" / name).stat().st_size < 64_000, "small enough to commit"


class _Shared:
    """The session's renderer behind `atoll.Renderer()`: the examples make their own, and a new
    device would compile every pipeline again; closing it is left to the session."""

    def __init__(self, renderer):
        self._r = renderer

    def __getattr__(self, name):
        return getattr(self._r, name)

    def __enter__(self):
        return self._r

    def __exit__(self, *exc):
        return None

    def close(self):
        return None


@pytest.fixture
def shared_renderer(renderer, monkeypatch):
    import atoll.api

    monkeypatch.setattr(atoll.api, "Renderer", lambda *a, **k: _Shared(renderer))
    return renderer


def test_readme_python_block_runs(shared_renderer, tmp_path, monkeypatch):
    code = re.search(r"```python\n(.*?)```", README, re.S).group(1)
    # tiny, and on the session renderer's preset (another preset compiles every pipeline again)
    code = code.replace("width=640, height=360", "width=160, height=90").replace(', preset="low"', "")
    monkeypatch.chdir(tmp_path)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README.md", "exec"), {})
    assert Image.open(tmp_path / "beach.png").size == (160, 90)
    assert out.getvalue().startswith("<atoll.Frame 160x90 camera=beach")


def test_example_script_and_notebook_run(shared_renderer, tmp_path):
    sys.path.insert(0, str(ROOT / "examples"))
    try:
        import render_views
    finally:
        sys.path.pop(0)
    with contextlib.redirect_stdout(io.StringIO()):
        written = render_views.main(["--width", "160", "--height", "90", "--out", str(tmp_path / "views")])
    assert len(written) == 3 and all(Image.open(p).size == (160, 90) for p in written)

    nb = json.loads((ROOT / "examples" / "atoll.ipynb").read_text())
    assert nb["nbformat"] == 4
    cells = ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code"]
    scope: dict = {}
    with contextlib.redirect_stdout(io.StringIO()):
        for src in cells:
            exec(compile(src.replace("WIDTH, HEIGHT = 640, 360", "WIDTH, HEIGHT = 160, 90"), "atoll.ipynb", "exec"),
                 scope)
    assert scope["frame"]._repr_png_()[:8] == b"\x89PNG\r\n\x1a\n"


# ---------------------------------------------------------------- the Python API

def test_import_atoll_is_cheap_and_exports_the_api():
    r = subprocess.run([sys.executable, "-c", "import sys, atoll; print(sorted(m for m in ('numpy', 'wgpu') "
                        "if m in sys.modules)); print(atoll.Renderer.__module__, atoll.Settings.__name__)"],
                       capture_output=True, text=True, timeout=60)
    assert r.stdout.split("\n")[:2] == ["[]", "atoll.api Settings"], r.stderr


def test_settings_take_the_command_lines_names():
    s = Settings(preset="low", day=30, set={"bloom": {"threshold": 1.2}})
    assert (s.quality, s.day_of_year, s.params) == ("low", 30, {"bloom": {"threshold": 1.2}})
    assert (s.preset, s.day, s.set) == ("low", 30, {"bloom": {"threshold": 1.2}})
    from dataclasses import fields, replace

    assert replace(s, preset="high").quality == "high" and replace(s, quality="medium").preset == "medium"
    assert Settings(quality="high").preset == "high"
    s.preset = "medium"
    assert s.quality == "medium"
    assert Settings.__doc__ and "preset" in Settings.__doc__
    import ast
    import inspect

    # every field has a docstring (the string right after it in the class body, as pdoc reads it)
    tree = ast.parse(inspect.getsource(Settings))
    body = tree.body[0].body
    documented = {b.target.id for b, nxt in zip(body, body[1:]) if isinstance(b, ast.AnnAssign)
                  and isinstance(nxt, ast.Expr) and isinstance(nxt.value, ast.Constant)}
    assert {f.name for f in fields(Settings)} <= documented


def test_frame_shows_as_png_with_a_short_repr(renderer):
    frame = renderer.render(Settings(camera="beach", **TINY))
    png = frame._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and Image.open(io.BytesIO(png)).size == (160, 90)
    assert len(repr(frame)) < 300 and repr(frame).startswith("<atoll.Frame 160x90 camera=beach")


def test_renderer_closes_and_works_as_a_context_manager(renderer):
    from atoll.errors import UsageError

    with atoll.Renderer(gpu=renderer.gpu) as r:     # shares the session's device: left open
        assert r.max_size >= 2048
    with pytest.raises(UsageError, match="closed"):
        r.render(Settings(**TINY))
    r.close()                                       # twice: harmless
    renderer.render(Settings(**TINY))               # the shared device still renders
    own = atoll.Renderer()                          # its own device: destroyed by close()
    own.close()
    own.close()


# ---------------------------------------------------------------- help, did you mean, status

def test_help_texts_have_their_examples():
    from atoll.cli import build_parser
    from atoll.cli_help import EXAMPLES

    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    assert "examples:" in parser.format_help()
    for name, p in sub.choices.items():
        text = p.format_help()
        assert "examples:" in text and EXAMPLES[name].splitlines()[0].strip() in text, name
        assert p.description and len(p.description) > 40, name
        if name not in ("passes", "gallery"):   # the gallery's tiles are its own settings
            assert "frame: size and scene:" in text and "camera effects, snow and the HUD:" in text, name
    seq = sub.choices["sequence"].format_help()
    assert "--range A:B" in seq and "--frames" not in seq.split("examples:")[0]


@pytest.mark.parametrize("argv, hint", [
    (["rendr"], "did you mean 'render'?"),
    (["capure", "--out", "x"], "did you mean 'capture'?"),
    (["render", "--widht", "5"], "did you mean --width?"),
    (["bench", "--frmes", "3"], "did you mean --frames?"),
])
def test_misspellings_get_a_did_you_mean(argv, hint, capsys):
    from atoll.cli import main

    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("atoll: error: ") and err[0].endswith(hint), err


class _Tty(io.StringIO):
    def isatty(self):
        return True


def test_first_frame_status_line(renderer):
    import time

    from atoll.progress import FirstFrameStatus

    stages = []
    renderer.progress = stages.append
    try:
        renderer.render(Settings(**TINY))
    finally:
        renderer.progress = None
    assert "building the island" in stages and "rendering" in " ".join(stages)
    tty = _Tty()
    with FirstFrameStatus(tty, after=0.05, interval=0.02) as status:
        status("building the island")
        time.sleep(0.15)
        status("compiling pipelines")
        time.sleep(0.1)
    text = tty.getvalue()
    assert "\r\x1b[Katoll: building the island... 0 s" in text and "atoll: compiling pipelines..." in text
    assert text.endswith("\r\x1b[K") and "\n" not in text   # one line, cleared at the end
    quiet = io.StringIO()                                   # not a terminal: nothing
    with FirstFrameStatus(quiet, after=0.0, interval=0.01) as status:
        status("building the island")
        time.sleep(0.05)
    assert quiet.getvalue() == ""


# ---------------------------------------------------------------- the frame report

def test_report_explains_each_pass_links_its_wgsl_and_shows_the_frame_first(renderer, tmp_path):
    from atoll.api import write_capture
    from atoll.report import write_report

    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "post.md").write_text("# Post\n\n## bloom\n\nBloom spreads the **bright** parts of the `HDR` image into "
                                  "a glow.\nSecond line of the summary.\n\nMore detail, not shown.\n\n"
                                  "## Not a pass\n\ntext\n")
    frame = renderer.render(Settings(camera="beach", **TINY))
    out = tmp_path / "cap"
    keep: dict = {}
    files = write_capture(renderer, frame, out, npy=False, keep=keep)
    assert not list(out.glob("*.npy")) and all(f.suffix in (".png", ".json") for f in files)
    page = write_report(out, renderer, None, arrays=keep, docs_folder=docs)
    text = page.read_text()
    assert text.index('<section class="final">') < text.index('<section class="pass')
    assert 'src="ldr_color.png"' in text.split('<section class="pass')[0]
    bloom = re.search(r'<section[^>]*id="pass-bloom">(.*?)</section>', text, re.S).group(1)
    assert ("Bloom spreads the <b>bright</b> parts of the <code>HDR</code> image into a glow. "
            "Second line of the summary.") in bloom
    assert "More detail" not in bloom and 'href="report/docs/post.md"' in bloom
    links = re.findall(r'href="(report/wgsl/[^"]+)"', bloom)
    assert links and all((out / f).is_file() and f.endswith(".wgsl") for f in links)
    main = re.search(r'<section[^>]*id="pass-main">(.*?)</section>', text, re.S).group(1)
    assert '<p class="technique">' not in main          # no docs section: its purpose line instead
    assert (out / "report" / "docs" / "post.md").is_file()
    # hardware depth uses its range: not (almost) all white
    depth = np.asarray(Image.open(out / "depth.png")).astype(int)
    drawn = depth < 255
    assert drawn.mean() > 0.3 and depth[drawn].std() > 30
