"""`atoll sequence`: camera paths, the chunk rule, resume, video, and Ray giving the same frames.

The rendering tests run the real command in subprocesses at 160x90 on the low preset, with
3-frame chunks and 1 warm-up frame so that a 6-frame sequence has two chunks."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from atoll.errors import UsageError
from atoll.sequence.path import catmull_rom, parse_path
from atoll.sequence.plan import Run, frame_settings, plan_runs, render_run

PATH = (Path(__file__).parents[1] / "examples" / "beach_path.toml").read_text()  # 2 s, 3 keys
FRAME = ["--width", "160", "--height", "90", "--preset", "low", "--fps", "3", "--chunk", "3", "--warmup", "1"]
FRAME4 = [*FRAME[:-3], "2", *FRAME[-2:]]   # the same with --chunk 2


def atoll(*args, env=None):
    e = {**os.environ, **(env or {})}
    return subprocess.run([sys.executable, "-m", "atoll", *args], capture_output=True, text=True,
                          env=e, timeout=300)


def key(t, pos, look, **extra):
    return {"time": t, "position": list(pos), "look_at": list(look), **extra}


# -- paths ----------------------------------------------------------------------------------------

def test_spline_passes_through_the_keys_and_is_straight_for_two():
    rng = np.random.default_rng(3)
    times = np.array([0.0, 0.7, 2.0, 2.5, 4.0])
    pts = rng.uniform(-100, 100, (5, 3))
    np.testing.assert_allclose(catmull_rom(times, pts, times), pts, atol=1e-9)
    t = np.linspace(0, 4, 101)
    c = catmull_rom(times, pts, t)
    assert np.isfinite(c).all()
    step = np.linalg.norm(np.diff(c, axis=0), axis=1)
    assert step.max() < 0.25 * np.linalg.norm(np.diff(pts, axis=0), axis=1).max()  # continuous, no jumps
    line = catmull_rom(np.array([0.0, 2.0]), np.array([[0.0, 0, 0], [10.0, 20, 30]]), t[:51])
    np.testing.assert_allclose(np.cross(line, [10.0, 20, 30]), 0, atol=1e-9)  # on the line between them


def test_spline_holds_a_repeated_key():
    times = np.array([0.0, 1.0, 2.0, 3.0])
    pts = np.array([[0.0, 0, 0], [5.0, 0, 0], [5.0, 0, 0], [9.0, 3, 0]])
    c = catmull_rom(times, pts, np.linspace(1, 2, 11))
    np.testing.assert_allclose(c, np.repeat([[5.0, 0, 0]], 11, axis=0), atol=1e-6)


def test_optional_values_are_linear_between_the_keys_that_give_them():
    p = parse_path({"keyframe": [key(0, (0, 0, 5), (1, 0, 5), time_of_day="17:00", fov=50),
                                 key(2, (10, 0, 5), (11, 0, 5), focus=30.0),
                                 key(4, (20, 0, 5), (21, 0, 5), time_of_day="18:00", fov=70)]})
    s = p.sample([0.0, 1.0, 3.0, 4.0, 9.0])
    np.testing.assert_allclose(s.hours, [17.0, 17.25, 17.75, 18.0, 18.0])
    np.testing.assert_allclose(s.fov, [50, 55, 65, 70, 70])
    np.testing.assert_allclose(s.focus, 30.0)       # one key: held everywhere
    assert p.end == 4.0 and s.position[-1].tolist() == [20, 0, 5]  # clamped to the path's end
    settings = frame_settings(__import__("atoll.api").api.Settings(), p, 2.0, Run(0, (1, 3)))
    assert [x.dt for x in settings] == [None, 0.5, 0.5, 0.5]
    assert settings[1].time == "17:07:30.0000" and settings[1].params["dof"]["focus"] == 30.0
    assert settings[2].eye == tuple(s.position[1]) and settings[3].seconds == 1.5


@pytest.mark.parametrize("data, words", [
    ({"keyframe": [key(0, (0, 0, 0), (1, 0, 0), lookat=3)]}, "keyframe 1: unknown key 'lookat'"),
    ({"keyframe": [key(0, (0, 0, 0), (1, 0, 0)), {"time": 1, "position": [1, 2, 3]}]}, "keyframe 2: missing 'look_at'"),
    ({"keyframe": [key(1, (0, 0, 0), (1, 0, 0)), key(1, (0, 0, 0), (1, 0, 0))]}, "keyframe 2: time 1 must be later"),
    ({"keyframe": [key(0, (0, 0), (1, 0, 0))]}, "keyframe 1: position: expected [X, Y, Z]"),
    ({"keyframe": [key(0, (0, 0, 0), (1, 0, 0), time_of_day="25:00")]}, "keyframe 1: time_of_day '25:00'"),
    ({"keyframe": [key(0, (0, 0, 0), (1, 0, 0), focus=-1)]}, "keyframe 1: focus: expected metres"),
    ({"keyframe": [key(0, (0, 0, 0), (0, 0, 0))]}, "keyframe 1: position and look_at must differ"),
    ({"keyframes": []}, "unknown key 'keyframes'"),
])
def test_path_errors_name_the_keyframe_and_key(data, words):
    with pytest.raises(UsageError, match=None) as e:
        parse_path(data)
    assert words in str(e.value) and "\n" not in str(e.value)


# -- the chunk rule -------------------------------------------------------------------------------

def test_runs_do_not_depend_on_how_the_range_is_split():
    """Each frame is rendered from the same first frame whatever the other frames asked for."""
    whole = {n: r.first for r in plan_runs(range(0, 40), chunk=8, warmup=3) for n in r.write}
    rng = np.random.default_rng(0)
    for _ in range(20):
        part = rng.choice(40, size=rng.integers(1, 40), replace=False)
        runs = plan_runs(part, chunk=8, warmup=3)
        assert sorted(n for r in runs for n in r.write) == sorted(part.tolist())
        assert all(whole[n] == r.first for r in runs for n in r.write)
        assert all(r.first == max(0, (r.write[0] // 8) * 8 - 3) for r in runs)


def test_a_run_renders_in_time(renderer):
    """Frames after a run's first carry dt = 1 / fps: motion blur sees the previous frame's
    camera and eye adaptation steps by dt."""
    from atoll.api import Settings

    p = parse_path({"keyframe": [key(0, (390, -160, 4), (288, -110, 15)), key(1, (380, -140, 6), (288, -110, 15))]})
    run = Run(0, (2,))
    settings = frame_settings(Settings(width=64, height=36, quality="low"), p, 4.0, run)
    frames = list(render_run(renderer, settings, run))
    assert [n for n, _ in frames] == [2] and frames[0][1].shape == (36, 64, 3)
    g = {q.name: q for q in renderer.graph.passes}
    assert g["motion_blur"].report(renderer.ctx)["previous_eye"] == [round(x, 3) for x in settings[1].eye]
    assert g["luminance"].report(renderer.ctx)["dt"] == 0.25


def test_frames_in_flight_read_back_what_single_renders_do(renderer):
    """A run renders with two frames in flight (Renderer.render_many): frame n + 1 is submitted
    before frame n's image is read, and every image equals a plain render()'s, in order."""
    from atoll.api import Settings

    p = parse_path({"keyframe": [key(0, (390, -160, 4), (288, -110, 15)), key(1, (380, -140, 6), (288, -110, 15))]})
    run = Run(0, (1, 2, 3))
    settings = frame_settings(Settings(width=64, height=36, quality="low"), p, 4.0, run)
    piped = dict(render_run(renderer, settings, run))
    renderer.reset_history()
    single = {n: renderer.render(s).image[..., :3] for n, s in zip(run.frames, settings)}
    assert sorted(piped) == [1, 2, 3]
    assert all(np.array_equal(piped[n], single[n]) for n in piped)
    assert not np.array_equal(piped[1], piped[3])      # the camera moved: distinct frames, not one repeated


# -- the command ----------------------------------------------------------------------------------

def _frames(folder):
    return {f.name: f.read_bytes() for f in sorted(folder.glob("frame_*.png"))}


def test_sequence_frames_video_resume_and_ray(tmp_path):
    # 4 frames in chunks of 2: the two Ray workers get a chunk each
    path = tmp_path / "path.toml"
    path.write_text(PATH)
    out, video = tmp_path / "seq", tmp_path / "seq.mp4"
    r = atoll("sequence", "--path", str(path), "--frames", "0:4", "--out", str(out), "--video", str(video), *FRAME4)
    assert r.returncode == 0, r.stderr
    first = _frames(out)
    assert list(first) == [f"frame_{n:05d}.png" for n in range(4)]
    imgs = [np.asarray(Image.open(out / f)) for f in first]
    assert all(i.shape == (90, 160, 3) and i.std() > 5 for i in imgs)
    assert all(np.abs(a.astype(int) - b).mean() > 0.5 for a, b in zip(imgs, imgs[1:])), "the camera moves"
    from atoll.sequence.video import count_frames

    assert count_frames(video) == 4
    assert not list(tmp_path.glob(".*.tmp")) and not list(out.glob(".*.tmp"))

    # resume: two frames deleted, only those two rendered again, byte for byte the same
    mtimes = {f: (out / f).stat().st_mtime_ns for f in first}
    for f in ("frame_00001.png", "frame_00003.png"):
        (out / f).unlink()
    r = atoll("sequence", "--path", str(path), "--frames", "0:4", "--out", str(out), *FRAME4)
    assert r.returncode == 0, r.stderr
    assert "wrote 2 frames" in r.stderr and "kept 2" in r.stderr, r.stderr
    again = _frames(out)
    assert again == first
    assert [f for f in first if (out / f).stat().st_mtime_ns != mtimes.get(f)] == ["frame_00001.png", "frame_00003.png"]

    # Ray, 2 local workers, worker 0 made to fail on frame 1: retried elsewhere, same bytes
    ray_out = tmp_path / "ray"
    r = atoll("sequence", "--path", str(path), "--frames", "0:4", "--out", str(ray_out), "--ray", "--workers", "2",
              *FRAME4, env={"ATOLL_RAY_FAIL_FRAME": "1"})
    assert r.returncode == 0, r.stderr
    assert "on 2 Ray workers, 1 retried" in r.stderr, r.stderr
    assert _frames(ray_out) == first

    # the same folder with other settings is refused before anything is rendered
    r = atoll("sequence", "--path", str(path), "--frames", "0:4", "--out", str(out), *FRAME4[:-6], "--fps", "4")
    assert r.returncode == 2 and "another sequence" in r.stderr and "fps" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("text, extra, words", [
    (PATH, ["--frames", "3:1"], "B must be greater than A"),
    (PATH, ["--frames", "0:100"], "past the path's end"),
    (PATH, ["--frames", "zero"], "expected A:B"),
    (PATH, ["--fps", "0"], "--fps 0"),
    (PATH, ["--camera", "beach"], "the path gives the camera"),
    (PATH, ["--workers", "2"], "--workers goes with --ray"),
    (PATH, ["--ray", "127.0.0.1:1"], "cannot reach the Ray head"),
    ("[[keyframe]]\ntime = 0\nposition = [1, 2]\nlook_at = [0, 0, 0]\n", [], "keyframe 1: position"),
    ("[[keyframe]\n", [], "not valid TOML"),
])
def test_bad_input_gives_one_line_and_exit_2(tmp_path, text, extra, words):
    path = tmp_path / "p.toml"
    path.write_text(text)
    r = atoll("sequence", "--path", str(path), "--out", str(tmp_path / "o"), *extra)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("atoll: error:") and words in lines[0], r.stderr
    assert not (tmp_path / "o").exists()


def test_missing_path_file_and_unknown_option(tmp_path):
    for args in (["--path", str(tmp_path / "none.toml"), "--out", str(tmp_path / "o")],
                 ["--path", "x.toml", "--out", "o", "--bogus"]):
        r = atoll("sequence", *args)
        assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "atoll: error:" in r.stderr


def test_video_is_atomic(tmp_path):
    """A failure while encoding leaves neither the video nor its temporary file."""
    from atoll.errors import AtollError
    from atoll.images import write_png
    from atoll.sequence.video import encode_video

    frames = [tmp_path / "a.png", tmp_path / "b.png"]
    write_png(frames[0], np.zeros((16, 16, 3), np.uint8))
    write_png(frames[1], np.zeros((8, 16, 3), np.uint8))
    with pytest.raises(AtollError, match="b.png is 16x8"):
        encode_video(frames, tmp_path / "v.mp4", 24)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png", "b.png"]
