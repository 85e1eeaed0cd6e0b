"""`atoll` as a user runs it, in a subprocess: files appear on success; bad input gives one
error line, a non-zero exit and no output file."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image


def atoll(*args, env=None, cwd=None):
    e = {**os.environ, **(env or {})}
    return subprocess.run([sys.executable, "-m", "atoll", *args], capture_output=True, text=True,
                          env=e, cwd=cwd, timeout=300)


def test_render_writes_a_png_by_default_to_out_island_png(tmp_path):
    r = atoll("render", "--width", "320", "--height", "180", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = tmp_path / "out" / "island.png"
    img = np.asarray(Image.open(out))
    assert img.shape == (180, 320, 3) and img.std() > 10
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask, "written with the user's usual permissions"


def test_capture_writes_frame_json_and_every_resource(beach_capture):
    cap = beach_capture   # conftest: `atoll capture --report --out DIR --width 320 --height 180 --camera beach`
    meta = json.loads((cap / "frame.json").read_text())
    from atoll.frame.frame import pass_names

    assert [p["name"] for p in meta["passes"]] == pass_names()  # every pass of the frame, in its order
    for p in meta["passes"]:
        assert {"reads", "writes", "gpu_ms", "cpu_ms", "draw_calls", "triangles"} <= set(p)
    assert meta["seed"] == 1 and meta["adapter"]["device"]
    assert {"view", "proj", "near", "far", "eye"} <= set(meta["camera"])
    assert "direction" in meta["sun"]
    for name in ("depth", "linear_depth", "hdr_color", "ldr_color"):
        assert meta["resources"][name]["size"] == [320, 180]
    for name, res in meta["resources"].items():
        assert res["format"] and len(res["size"]) == 2
        w, h = res["size"]
        for f in res.get("files", []):
            if f.endswith(".npy"):
                assert np.load(cap / f).shape[-3:-1] == (h, w), f  # (layers,) H, W, C
            else:
                assert Image.open(cap / f).size == (w, h), f
        assert "files" in res, f"{name} was not captured"
    depth = np.load(cap / "linear_depth.npy")
    assert depth.dtype == np.float32 and depth.max() == 1.0


def test_passes_lists_reads_and_writes():
    r = atoll("passes")
    assert r.returncode == 0
    assert "zprepass" in r.stdout and "linear_depth" in r.stdout and "r32float" in r.stdout


@pytest.mark.parametrize("args,needle", [
    (["render", "--bogus"], "unrecognized arguments"),
    (["render", "--width", "0"], "--width 0"),
    (["render", "--height", "-5"], "--height -5"),
    (["render", "--width", "99999"], "--width 99999"),
    (["render", "--camera", "nowhere"], "unknown camera 'nowhere'"),
    (["render", "--time", "26:00"], "--time"),
    (["render", "--eye", "1,2"], "--eye"),
    (["render", "--eye", "1,2,3"], "--eye and --look-at go together"),
    (["render", "--disable", "nothing"], "unknown pass 'nothing'"),
    (["render", "--disable", "tonemap"], "cannot be disabled"),
    (["render", "--adapter", "tpu"], "unknown adapter"),
    (["render", "--out", "/proc/atoll/x.png"], "--out"),
    (["render", "--out", "picture.jpg"], ".png"),
    (["frobnicate"], "invalid choice"),
])
def test_bad_input_is_one_line_and_no_file(tmp_path, args, needle):
    r = atoll(*args, cwd=tmp_path)
    assert r.returncode != 0
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("atoll: error: ") and needle in lines[0], r.stderr
    assert "Traceback" not in r.stderr
    assert not any(tmp_path.rglob("*.png"))


def test_no_adapter_prints_the_install_hint(tmp_path):
    hide = {"VK_ICD_FILENAMES": "/nonexistent.json", "VK_DRIVER_FILES": "/nonexistent.json"}
    out = tmp_path / "x.png"
    r = atoll("render", "--out", str(out), "--width", "32", "--height", "32", env=hide)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "mesa-vulkan-drivers" in lines[0]
    assert not out.exists()


def test_adapter_environment_variable_is_honoured(tmp_path):
    r = atoll("render", "--out", str(tmp_path / "x.png"), env={"ATOLL_ADAPTER": "quantum"})
    assert r.returncode == 2 and "unknown adapter 'quantum'" in r.stderr
