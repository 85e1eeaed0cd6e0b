"""Issue #19: nothing lost, nothing claimed that did not happen. Full disks (a small tmpfs, as
root), signals (SIGINT, SIGTERM, SIGKILL then a rerun), two threads on one Renderer, special
files (FIFOs, /dev/zero, /dev/stdin), scene resources outside their folder, glTF buffers and
images, and command-line numbers. The promise each checks: a failure is one `atoll: error:` line
and a non-zero exit, with no partial output and no temporary file left behind.

Rendering subprocesses run at 32x18 with most passes off (the signal handling is the subject);
the rest runs in-process on the session renderer or needs no GPU at all."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from atoll import cli
from atoll.api import Renderer, Settings, write_capture
from atoll.errors import UsageError

ROOT = Path(__file__).resolve().parents[1]
PATH = ROOT / "examples" / "beach_path.toml"   # 2 s, 3 keys


def _thin() -> tuple[str, ...]:
    from atoll.frame.frame import pass_names

    return tuple(n for n in pass_names() if n not in ("zprepass", "main", "sky", "sun_shadows", "tonemap"))


THIN = _thin()   # the frame's core only: a new device compiles what is on, and signals are the subject
LIGHT = ["--width", "32", "--height", "18", "--preset", "low", "--disable", ",".join(THIN)]


def _env():
    return {**os.environ, "PYTHONPATH": str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", "")}


def atoll(*args, timeout=120, **kw):
    return subprocess.run([sys.executable, "-m", "atoll", *args], capture_output=True, text=True,
                          env=_env(), timeout=timeout, **kw)


def start(*args, cwd=None):
    return subprocess.Popen([sys.executable, "-m", "atoll", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=_env(), cwd=cwd)


def one_error_line(stderr: str) -> str:
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("atoll: error: "), stderr
    return lines[0]


def temporaries(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.rglob("*") if p.name.endswith(".tmp") or ".atoll-" in p.name)


def catches(proc, sig) -> bool:
    """Whether the process has its own handler for `sig` yet (/proc: SigCgt)."""
    try:
        status = Path(f"/proc/{proc.pid}/status").read_text()
    except OSError:
        return False
    mask = int(next(ln.split()[1] for ln in status.splitlines() if ln.startswith("SigCgt:")), 16)
    return bool(mask >> (sig - 1) & 1)


def wait_for(test, proc, timeout=120.0, step=0.005):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if test():
            return
        if proc.poll() is not None:
            pytest.fail(f"exited {proc.returncode} before the moment to signal it: {proc.stderr.read()}")
        time.sleep(step)
    proc.kill()
    pytest.fail("timed out waiting for the moment to signal it")


@pytest.fixture
def small_disk(tmp_path):
    """A folder on a tmpfs of a few KB: writes there fail with ENOSPC. Needs root (CI runs so)."""
    def mount(kb: int) -> Path:
        d = tmp_path / f"disk{kb}"
        d.mkdir()
        if os.geteuid() != 0:
            pytest.skip("a full-disk tmpfs needs root")
        r = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={kb}k", "tmpfs", str(d)], capture_output=True)
        if r.returncode:
            pytest.skip(f"cannot mount a tmpfs: {r.stderr.decode().strip()}")
        mounted.append(d)
        return d
    mounted: list[Path] = []
    yield mount
    for d in mounted:
        subprocess.run(["umount", "-l", str(d)], capture_output=True)


def fake_frames(out: Path, n: int, size=(160, 90), seed=0) -> None:
    """Frames a sequence keeps (already rendered): `sequence --video` then only encodes."""
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    for i in range(n):
        Image.fromarray(rng.integers(0, 255, (size[1], size[0], 3), np.uint8)).save(out / f"frame_{i:05d}.png")


VIDEO = ["--path", str(PATH), "--fps", "24", "--width", "32", "--height", "18"]


# -- 1. a failed video is not reported as written ---------------------------------------------------

def test_video_on_a_full_disk_is_one_error_and_no_file(tmp_path, small_disk):
    disk = small_disk(12)
    fake_frames(tmp_path / "seq", 8)
    r = atoll("sequence", *VIDEO, "--frames", "0:8", "--out", str(tmp_path / "seq"), "--video", str(disk / "v.mp4"))
    assert r.returncode == 1, r.stderr
    assert "wrote" not in r.stderr.split("atoll: error:")[-1]
    line = [ln for ln in r.stderr.splitlines() if "error" in ln]
    assert len(line) == 1 and "--video" in line[0] and "No space left" in line[0], r.stderr
    assert "frames to" in r.stderr and r.stderr.count("\n") == 2   # the frames' line, then the error only
    assert list(disk.iterdir()) == []


# -- 2. one Renderer, two threads ------------------------------------------------------------------

def test_one_renderer_shared_by_two_threads_renders_whole_frames(renderer):
    """A lock around a frame: the threads take turns, each frame is right (before: rc 134, a
    wgpu-native panic on a destroyed texture, or wrong pixels)."""
    r = Renderer(gpu=renderer.gpu)
    jobs = {"a": Settings(width=48, height=27, camera="beach", disable=THIN),
            "b": Settings(width=32, height=18, camera="summit", disable=THIN)}
    ref = {k: r.render(s).image.copy() for k, s in jobs.items()}
    got: dict[str, list] = {k: [] for k in jobs}
    errors: list[BaseException] = []

    def work(k):
        try:
            for _ in range(2):
                got[k].append(r.render(jobs[k]).image)
        except BaseException as e:   # noqa: BLE001 - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(k,)) for k in jobs]
    for t in threads:
        t.start()
    for t in threads:
        t.join(120)
    assert not errors, errors
    for k in jobs:
        assert len(got[k]) == 2 and all(np.array_equal(img, ref[k]) for img in got[k])


def test_one_renderer_per_thread_renders_in_parallel(renderer):
    s = Settings(width=48, height=27, camera="sea", disable=THIN)
    ref = Renderer(gpu=renderer.gpu).render(s).image
    out: dict = {}
    t = threading.Thread(target=lambda: out.setdefault("img", Renderer().render(s).image))
    t.start()
    mine = Renderer(gpu=renderer.gpu).render(s).image
    t.join(120)
    assert np.array_equal(out["img"], ref) and np.array_equal(mine, ref)


# -- 4. captures are atomic ------------------------------------------------------------------------

def test_capture_and_report_on_a_full_disk_leave_nothing(renderer, small_disk):
    from atoll.report import write_report

    frame = renderer.render(Settings(width=32, height=18, quality="low", disable=THIN))
    disk = small_disk(64)
    with pytest.raises(OSError):
        write_capture(renderer, frame, disk / "cap")
    assert list(disk.iterdir()) == []
    # the report: a capture that fits, then a disk too full for index.html
    big = small_disk(64 << 10)   # KB: the capture (a low preset's shadow maps included) fits
    write_capture(renderer, frame, big / "cap")
    free = os.statvfs(big).f_bavail * os.statvfs(big).f_frsize
    (big / "filler").write_bytes(b"\0" * (free - 4096))
    with pytest.raises(OSError):
        write_report(big / "cap")
    assert not (big / "cap" / "index.html").exists() and temporaries(big) == []


# -- 4, 5. signals ---------------------------------------------------------------------------------

def test_sigterm_during_render_is_one_error_line_and_no_file(tmp_path):
    p = start("render", *LIGHT, "--out", str(tmp_path / "x.png"))
    wait_for(lambda: catches(p, signal.SIGTERM), p)   # atoll's handler is in place: it is rendering
    time.sleep(0.5)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 128 + signal.SIGTERM
    assert one_error_line(err) == "atoll: error: interrupted (SIGTERM)"
    assert list(tmp_path.iterdir()) == []


def signal_when(test, sig, argv, capsys):
    """cli.main(argv) in this process, sent `sig` by a watcher thread once test() is true: the
    real handler and the real cleanup, without a subprocess's start-up (island, imports)."""
    late: list[int] = []
    old = {n: signal.signal(n, lambda signum, _f: late.append(signum)) for n in (signal.SIGINT, signal.SIGTERM)}
    done = threading.Event()

    def watch():
        while not done.is_set():
            if test():
                os.kill(os.getpid(), sig)
                return
            time.sleep(0.005)

    watcher = threading.Thread(target=watch)
    watcher.start()
    try:
        rc = cli.main(argv)
    finally:
        done.set()
        watcher.join()
        for n, h in old.items():
            signal.signal(n, h)
    assert not late, "the signal came after the command had finished"
    return rc, capsys.readouterr().err


def test_sigint_while_capture_writes_leaves_no_folder(tmp_path, capsys):
    rc, err = signal_when(lambda: any(".cap.atoll-" in q.name for q in tmp_path.iterdir()), signal.SIGINT,
                          ["capture", *LIGHT, "--out", str(tmp_path / "cap"), "--report"], capsys)
    assert rc == 130
    assert one_error_line(err) == "atoll: error: interrupted (SIGINT)"
    assert list(tmp_path.iterdir()) == []


def test_sigterm_during_a_sequence_keeps_whole_frames_only(tmp_path, capsys):
    out = tmp_path / "seq"
    rc, err = signal_when(lambda: (out / "frame_00000.png").exists(), signal.SIGTERM,
                          ["sequence", "--path", str(PATH), "--fps", "4", "--frames", "0:8", "--chunk", "4",
                           "--warmup", "0", *LIGHT, "--out", str(out)], capsys)
    frames = sorted(out.glob("frame_*.png"))
    assert rc == 128 + signal.SIGTERM, (rc, err, len(frames))
    assert one_error_line(err) == "atoll: error: interrupted (SIGTERM)"
    assert temporaries(tmp_path) == []
    assert 1 <= len(frames) < 8, len(frames)
    for f in frames:   # every frame left is whole (a resume keeps them)
        with Image.open(f) as im:
            im.load()


def test_video_sigint_then_sigkill_then_a_rerun_cleans_up(tmp_path, capsys):
    seq, video = tmp_path / "seq", tmp_path / "v.mp4"
    fake_frames(seq, 24, (192, 108))
    args = ("sequence", *VIDEO, "--frames", "0:24", "--out", str(seq), "--video", str(video))

    def encoding():
        return any(q.name.startswith(".v.mp4.atoll-") for q in tmp_path.iterdir())

    rc, err = signal_when(encoding, signal.SIGINT, list(args), capsys)   # in-process: ffmpeg killed, temporary removed
    assert rc == 130 and "interrupted (SIGINT)" in one_error_line(err.split("\n", 1)[1])
    assert not video.exists() and temporaries(tmp_path) == []
    p = start(*args)
    wait_for(encoding, p)
    p.kill()   # SIGKILL: nothing runs, the temporary stays ...
    p.communicate(timeout=60)
    assert temporaries(tmp_path)
    assert cli.main(list(args)) == 0   # ... until the next write of that video removes it
    assert "wrote" in capsys.readouterr().err and temporaries(tmp_path) == []
    from atoll.sequence.video import count_frames

    assert count_frames(video) == 24


# -- 6, 7. sequence inputs -------------------------------------------------------------------------

def test_path_from_a_pipe_is_refused_and_from_a_file_read_once(tmp_path):
    r = atoll("sequence", "--path", "/dev/stdin", "--out", str(tmp_path / "o"), input=PATH.read_text())
    assert r.returncode == 2 and "a FIFO, expected a regular file" in one_error_line(r.stderr)
    assert not (tmp_path / "o").exists()
    out = tmp_path / "seq"
    fake_frames(out, 2, (32, 18))
    with open(PATH) as f:   # stdin a regular file: read once, the manifest hashes what was parsed
        r = atoll("sequence", *VIDEO, "--frames", "0:2", "--path", "/dev/stdin", "--out", str(out), stdin=f)
    assert r.returncode == 0, r.stderr
    manifest = json.loads((out / "sequence.json").read_text())
    assert manifest["path_sha256"] == hashlib.sha256(PATH.read_bytes()).hexdigest()


def _path_file(tmp_path, keys: str) -> Path:
    p = tmp_path / "p.toml"
    p.write_text(keys)
    return p


def test_a_path_that_would_fail_while_rendering_is_refused_before_any_file(tmp_path, capsys):
    focus = _path_file(tmp_path, '[[keyframe]]\ntime = 0\nposition = [0, 0, 10]\nlook_at = [10, 0, 10]\nfocus = 1e9\n'
                                 '[[keyframe]]\ntime = 1\nposition = [5, 0, 10]\nlook_at = [15, 0, 10]\n')
    cross = tmp_path / "c.toml"
    cross.write_text('[[keyframe]]\ntime = 0\nposition = [0, 0, 10]\nlook_at = [20, 0, 10]\n'
                     '[[keyframe]]\ntime = 1\nposition = [20, 0, 10]\nlook_at = [0, 0, 10]\n')
    for path, expect in ((focus, "keyframe 1: focus"), (cross, "frame 2 (0.5 s): the camera's position reaches")):
        out = tmp_path / "out"
        assert cli.main(["sequence", "--path", str(path), "--fps", "4", "--out", str(out)]) == 2
        line = one_error_line(capsys.readouterr().err)
        assert expect in line and "--set" not in line
        assert not out.exists()


# -- 8. glTF ---------------------------------------------------------------------------------------

def _gltf(folder: Path, buffer_uri: str, buffer_bytes: bytes, images: list[str], textures: int = 1,
          byte_length: int | None = None) -> Path:
    """One triangle per texture, every material's base colour from texture k % len(images)."""
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    uv = np.array([[0, 0], [1, 0], [0, 1]], np.float32)
    data = pos.tobytes() + uv.tobytes()
    if buffer_bytes is None:
        buffer_bytes = data
    doc = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "buffers": [{"uri": buffer_uri, "byteLength": byte_length or len(data)}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 24}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                      {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}],
        "images": [{"uri": u} for u in images],
        "textures": [{"source": k % len(images)} for k in range(textures)] if images else [],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": k}}} for k in range(textures)] if images else [],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, **({"material": k} if images else {})}
                                   for k in range(max(textures, 1))]}],
    }
    if buffer_bytes:
        (folder / buffer_uri.replace("%20", " ")).write_bytes(buffer_bytes)
    path = folder / "m.gltf"
    path.write_text(json.dumps(doc))
    return path


def test_gltf_decodes_each_image_once_and_reads_a_buffer_up_to_its_byte_length(tmp_path):
    import psutil

    from atoll.scene.gltf import load_gltf

    Image.fromarray(np.full((64, 64, 3), 200, np.uint8)).save(tmp_path / "t.png")
    m = _gltf(tmp_path, "my%20cube.bin", None, ["t.png"], textures=6)   # a percent-encoded URI
    # a sparse 3 GB buffer file whose byteLength is 60: only those bytes are read
    with open(tmp_path / "my cube.bin", "r+b") as f:
        f.truncate(3 << 30)
    rss = psutil.Process().memory_info().rss
    model = load_gltf(m)
    assert psutil.Process().memory_info().rss - rss < 200 << 20
    images = [p.texture for p in model.primitives]
    assert len(images) == 6 and all(img is images[0] for img in images)   # one decode, shared


def test_gltf_huge_image_is_refused_from_its_header_without_a_warning(tmp_path, recwarn, capfd):
    from atoll.scene.gltf import load_gltf

    Image.new("1", (9500, 9500)).save(tmp_path / "big.png")   # 90 Mpx: PIL's DecompressionBombWarning
    m = _gltf(tmp_path, "b.bin", None, ["big.png"], textures=1)
    with pytest.raises(UsageError, match="9500 x 9500: more than"):
        load_gltf(m)
    assert not [w for w in recwarn if "Decompression" in type(w.message).__name__]
    assert capfd.readouterr().err == ""


def test_gltf_images_share_a_decoded_memory_budget(tmp_path, monkeypatch):
    from atoll.scene import gltf

    for k in range(2):
        Image.fromarray(np.full((64, 64, 3), 10 * k, np.uint8)).save(tmp_path / f"t{k}.png")
    monkeypatch.setattr(gltf, "MAX_DECODED_BYTES", 64 * 64 * 3 + 10)
    with pytest.raises(UsageError, match="images need more than"):
        gltf.load_gltf(_gltf(tmp_path, "b.bin", None, ["t0.png", "t1.png"], textures=2))


# -- 9. FIFOs and devices --------------------------------------------------------------------------

def test_fifos_and_devices_are_refused_without_waiting_or_reading(tmp_path):
    fifo = tmp_path / "f.toml"
    os.mkfifo(fifo)
    (tmp_path / "hm.raw").unlink(missing_ok=True)
    os.mkfifo(tmp_path / "hm.raw")
    scene = tmp_path / "s.toml"
    scene.write_text('[terrain]\nheightmap = "hm.raw"\nraw_width = 4\nraw_height = 4\n')
    cases = [["render", "--scene", str(fifo)], ["render", "--scene", "/dev/zero"],
             ["sequence", "--path", str(fifo), "--out", str(tmp_path / "o")],
             ["sequence", "--path", "/dev/zero", "--out", str(tmp_path / "o")],
             ["render", "--scene", str(scene)]]
    code = ("import sys, json; from atoll import cli\n"
            f"print(json.dumps([cli.main(a + ['--out', {str(tmp_path / 'x.png')!r}] if a[0] == 'render' else a) "
            f"for a in {cases!r}]))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=_env(), timeout=60)
    assert json.loads(r.stdout) == [2] * len(cases), r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == len(cases) and all(ln.startswith("atoll: error: ") for ln in lines), r.stderr
    assert all(("FIFO" in ln or "character device" in ln) for ln in lines), r.stderr
    assert not (tmp_path / "x.png").exists() and not (tmp_path / "o").exists()


# -- 10. scene resources stay in the scene's folder ------------------------------------------------

def test_scene_resources_outside_its_folder_are_refused_unless_assets(tmp_path):
    from atoll.scene.scene_file import load

    scenes, assets = tmp_path / "scenes", tmp_path / "assets"
    scenes.mkdir(), assets.mkdir()
    np.save(assets / "m.npy", np.linspace(0, 1, 16).reshape(4, 4))
    os.symlink(assets / "m.npy", scenes / "link.npy")
    for name in ("/etc/passwd", "../assets/m.npy", "link.npy"):
        s = scenes / "s.toml"
        s.write_text(f'[terrain]\nheightmap = "{name}"\nsize_m = 256\n')
        with pytest.raises(UsageError, match="outside the scene file's folder.*--assets DIR") as e:
            load(s)
        assert "bytes" not in str(e.value) and "passwd:" not in str(e.value)   # nothing read, nothing echoed
    assert load(s, assets=assets).terrain.heightmap == str((assets / "m.npy").resolve())
    # a glTF's own URIs stay beside it
    m = _gltf(scenes, "../assets/b.bin", b"", [])
    (assets / "b.bin").write_bytes(b"\0" * 60)
    from atoll.scene.gltf import load_gltf

    with pytest.raises(UsageError, match="outside the model's folder"):
        load_gltf(m)


# -- 11. command-line numbers and standard output --------------------------------------------------

def test_exposure_has_the_scene_files_bounds(capsys, monkeypatch):
    monkeypatch.setattr("atoll.api.Renderer", None)   # refused before a renderer is made
    for v in ("1e300", "0", "2e4"):
        assert cli.main(["render", "--exposure", v, "--out", "/tmp/never.png"]) == 2
        assert "must be within 1e-06..1e4" in one_error_line(capsys.readouterr().err)


def test_passes_to_a_full_or_closed_stdout_is_one_error_line():
    with open("/dev/full", "w") as full:
        r = subprocess.run([sys.executable, "-m", "atoll", "passes"], stdout=full, stderr=subprocess.PIPE,
                           text=True, env=_env(), timeout=60)
    assert r.returncode == 1 and "standard output: No space left" in one_error_line(r.stderr)
    p = subprocess.Popen([sys.executable, "-m", "atoll", "passes"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=_env())
    p.stdout.close()   # `atoll passes | true`
    err = p.stderr.read()
    assert p.wait(60) == 1 and "standard output: Broken pipe" in one_error_line(err)


def test_bench_to_a_full_stdout_is_one_error_line(renderer, monkeypatch, capsys):
    """`atoll bench >/dev/full`: the table's write fails after the frames (in-process, 16x16)."""
    from atoll import bench

    monkeypatch.setattr(bench, "Renderer", lambda adapter=None, **kw: Renderer(gpu=renderer.gpu, **kw))
    with open("/dev/full", "w") as full:
        monkeypatch.setattr(sys, "stdout", full)
        rc = cli.main(["bench", "--frames", "1", "--warmup", "0", "--width", "16", "--height", "16"])
    monkeypatch.undo()
    err = capsys.readouterr().err.splitlines()
    assert rc == 1 and err[-1] == "atoll: error: standard output: No space left on device"
    assert sum("error" in ln for ln in err) == 1 and "Traceback" not in "".join(err)


# -- 12. an unusable --out is refused before the render --------------------------------------------

def test_capture_into_a_symlink_loop_is_refused_before_rendering(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("atoll.api.Renderer", None)   # the render would fail if it started
    os.symlink(tmp_path / "loop", tmp_path / "loop")
    for out in (tmp_path / "loop", tmp_path / "loop" / "sub"):
        assert cli.main(["capture", "--out", str(out), "--width", "16", "--height", "16"]) == 2
        assert "Too many levels of symbolic links" in one_error_line(capsys.readouterr().err)


def test_atomic_dir_places_the_whole_folder_or_nothing(tmp_path):
    from atoll.io_safety import atomic_dir

    def fill(out):
        with atomic_dir(out) as tmp:
            (tmp / "a.npy").write_text("a")
            (tmp / "report").mkdir()
            (tmp / "report" / "p.png").write_text("p")
            (tmp / "frame.json").write_text("{}")

    fill(tmp_path / "new" / "deep")   # absent (and its parents)
    (tmp_path / "empty").mkdir()
    fill(tmp_path / "empty")
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "mine.txt").write_text("kept")
    fill(tmp_path / "full")            # an existing folder: files moved in, others kept
    os.symlink(tmp_path / "full", tmp_path / "link")
    fill(tmp_path / "link")            # a link to a folder stays a link
    for d in ("new/deep", "empty", "full", "link"):
        assert sorted(str(p.relative_to(tmp_path / d)) for p in (tmp_path / d).rglob("*") if p.is_file()) == \
            sorted(["a.npy", "frame.json", "report/p.png"] + (["mine.txt"] if d in ("full", "link") else []))
    assert (tmp_path / "link").is_symlink()
    with pytest.raises(ZeroDivisionError), atomic_dir(tmp_path / "gone" / "cap") as tmp:
        (tmp / "a.npy").write_text("a")
        1 / 0
    assert not (tmp_path / "gone").exists() and temporaries(tmp_path) == []
