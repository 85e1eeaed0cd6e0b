"""The hostile-user case table of issue #19, re-run: each case is a command (the CLI, or a few
lines of the API) in a fresh folder; it must either succeed with a complete output, or fail
with exactly one `atoll: error:` line and a non-zero exit, leaving no partial output and no
temporary file. Prints one row per case and the totals (cases, clean refusals, successes,
crashes, hangs, partial files left); exits 1 unless crashes, hangs and partial files are 0.

    PYTHONPATH=src .venv/bin/python benchmarks/hostile_cases.py [--only SUBSTRING]

Rendering cases run at 32x18 with most passes off; full-disk cases need root (a tmpfs).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
SRC = Path(os.environ.get("ATOLL_CASES_SRC", ROOT / "src"))   # another tree's src/: its numbers (before a fix)
sys.path.insert(0, str(SRC))
PY = sys.executable
ENV = {**os.environ, "PYTHONPATH": str(SRC)}
TIMEOUT = float(os.environ.get("ATOLL_CASES_TIMEOUT", 240))   # seconds before a case counts as a hang
PATH = ROOT / "examples" / "beach_path.toml"
CORE = ("zprepass", "main", "sky", "sun_shadows", "tonemap")


def light() -> list[str]:
    from atoll.frame.frame import pass_names

    return ["--width", "32", "--height", "18", "--preset", "low", "--disable",
            ",".join(n for n in pass_names() if n not in CORE)]


def gltf(folder: Path, buffer_uri: str, images=(), byte_length=60, write_buffer=True) -> Path:
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    uv = np.array([[0, 0], [1, 0], [0, 1]], np.float32)
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
           "buffers": [{"uri": buffer_uri, "byteLength": byte_length}],
           "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 24}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                         {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, **({"material": k} if images else {})}
                                      for k in range(max(len(images), 1))]}]}
    if images:
        doc |= {"images": [{"uri": u} for u in set(images)], "textures": [{"source": sorted(set(images)).index(u)} for u in images],
                "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": k}}} for k in range(len(images))]}
        doc["images"] = [{"uri": u} for u in sorted(set(images))]
    if write_buffer:
        (folder / buffer_uri.replace("%20", " ")).write_bytes(pos.tobytes() + uv.tobytes())
    p = folder / "m.gltf"
    p.write_text(json.dumps(doc))
    return p


def fake_frames(out: Path, n: int, size=(160, 90)) -> None:
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(0)
    for i in range(n):
        Image.fromarray(rng.integers(0, 255, (size[1], size[0], 3), np.uint8)).save(out / f"frame_{i:05d}.png")


def gltf_scene(d: Path, model: Path) -> list[str]:
    """`atoll render --scene` of a scene with the model: a bad model is refused before rendering."""
    (d / "g.toml").write_text(f'island_objects = false\n[[objects]]\ngltf = "{model.name}"\nposition = [0, 0]\n')
    return ["render", "--scene", str(d / "g.toml"), "--out", str(d / "x.png")]


def scene(d: Path, body: str) -> str:
    (d / "s.toml").write_text(body)
    return str(d / "s.toml")


def mount_small(d: Path, kb: int) -> Path | None:
    m = d / f"disk{kb}"
    m.mkdir()
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={kb}k", "tmpfs", str(m)],
                                           capture_output=True).returncode:
        return None
    return m


# each case: (name, expect "refuse" | "ok", setup(d) -> dict(argv | code, stdin, stdout, signal, absent))
def cases(L):
    api = [PY, "-c"]

    def c(name, expect, setup):
        return name, expect, setup

    def fifo(d, name="f.toml"):
        os.mkfifo(d / name)
        return str(d / name)

    def bomb(d):
        Image.new("1", (9500, 9500)).save(d / "big.png")
        m = gltf(d, "b.bin", ["big.png"])
        return {"argv": gltf_scene(d, m), "expect_text": "9500 x 9500", "absent": [d / "x.png"]}

    def sparse(d):
        m = gltf(d, "my%20b.bin")
        with open(d / "my b.bin", "r+b") as f:
            f.truncate(3 << 30)
        return {"argv": api + ["import psutil; from atoll.scene.gltf import load_gltf; load_gltf(%r); "
                               "assert psutil.Process().memory_info().rss < 1 << 30" % str(m)]}

    def six(d):
        Image.fromarray(np.full((64, 64, 3), 9, np.uint8)).save(d / "t.png")
        m = gltf(d, "b.bin", ["t.png"] * 6)
        return {"argv": api + ["from atoll.scene.gltf import load_gltf; m = load_gltf(%r); "
                               "assert all(p.texture is m.primitives[0].texture for p in m.primitives)" % str(m)]}

    def video_full(d):
        disk = mount_small(d, 12)
        if disk is None:
            return None
        fake_frames(d / "seq", 8)
        return {"argv": ["sequence", "--path", str(PATH), "--fps", "24", "--frames", "0:8", "--out", str(d / "seq"),
                         "--video", str(disk / "v.mp4")], "absent": [disk / "v.mp4"], "errors_after": 1}

    def capture_full(d, report=False):
        disk = mount_small(d, 2048)
        if disk is None:
            return None
        return {"argv": ["capture", *L, "--out", str(disk / "cap")] + (["--report"] if report else []),
                "absent": [disk / "cap"]}

    def report_full(d):
        return capture_full(d, True)

    def sig_render(sig):
        return lambda d: {"argv": ["render", *L, "--out", str(d / "x.png")], "signal": (sig, "handler"), "absent": [d / "x.png"]}

    def sig_capture(d):
        return {"argv": ["capture", *L, "--out", str(d / "cap"), "--report"],
                "signal": (signal.SIGTERM, lambda: any(".cap.atoll-" in q.name for q in d.iterdir())), "absent": [d / "cap"]}

    def sig_sequence(d):
        out = d / "seq"
        return {"argv": ["sequence", "--path", str(PATH), "--fps", "4", "--frames", "0:8", "--chunk", "4", "--warmup", "0",
                         *L, "--out", str(out)], "signal": (signal.SIGINT, lambda: (out / "frame_00000.png").exists()),
                "whole_pngs": out}

    def sig_video(sig):
        def setup(d):
            fake_frames(d / "seq", 24, (192, 108))
            return {"argv": ["sequence", "--path", str(PATH), "--fps", "24", "--frames", "0:24", "--out", str(d / "seq"),
                             "--video", str(d / "v.mp4")],
                    "signal": (sig, lambda: any(q.name.startswith(".v.mp4.atoll-") for q in d.iterdir())),
                    "absent": [d / "v.mp4"], "errors_after": 1}
        return setup

    def kill_then_rerun(d):
        s = sig_video(signal.SIGKILL)(d)
        s["rerun"] = True
        s["present"] = s.pop("absent")
        return s

    def threads(d):
        code = ("import threading, numpy as np; from atoll.api import Renderer, Settings; r = Renderer(); "
                "a, b = Settings(width=64, height=36, camera='beach'), Settings(width=48, height=27, camera='sea'); "
                "ref = [r.render(a).image, r.render(b).image]; bad = []\n"
                "def w(s, k):\n    for _ in range(3):\n        bad.append(not np.array_equal(r.render(s).image, ref[k]))\n"
                "t = [threading.Thread(target=w, args=(s, k)) for k, s in enumerate((a, b))]; [x.start() for x in t]; "
                "[x.join() for x in t]; assert not any(bad) and len(bad) == 6")
        return {"argv": api + [code]}

    def outside(name):
        def setup(d):
            (d / "sub").mkdir()
            np.save(d / "m.npy", np.linspace(0, 1, 16).reshape(4, 4))
            if name == "link.npy":
                os.symlink(d / "m.npy", d / "sub" / "link.npy")
            return {"argv": ["render", "--scene", scene(d / "sub", f'[terrain]\nheightmap = "{name}"\nsize_m = 256\n'),
                             "--out", str(d / "x.png")], "absent": [d / "x.png"], "expect_text": "--assets DIR"}
        return setup

    def gltf_outside(uri, image=False):
        def setup(d):
            (d / "sub").mkdir()
            m = gltf(d / "sub", "b.bin", [uri] if image else []) if image else gltf(d / "sub", uri, write_buffer=False)
            return {"argv": gltf_scene(d / "sub", m), "expect_text": "outside the model's folder"}
        return setup

    def gltf_fifo(d):
        os.mkfifo(d / "b.bin")
        m = gltf(d, "b.bin", write_buffer=False)
        return {"argv": gltf_scene(d, m), "expect_text": "FIFO"}

    def path_file(body):
        def setup(d):
            (d / "p.toml").write_text(body)
            return {"argv": ["sequence", "--path", str(d / "p.toml"), "--fps", "4", "--out", str(d / "o")], "absent": [d / "o"]}
        return setup

    def loop(sub):
        def setup(d):
            os.symlink(d / "loop", d / "loop")
            return {"argv": ["capture", "--out", str(d / "loop" / sub if sub else d / "loop"), *L]}
        return setup

    def a_file(d):
        (d / "f").write_text("x")
        return {"argv": ["capture", "--out", str(d / "f"), *L]}

    def dangling(d):
        os.symlink(d / "nowhere", d / "dl")
        return {"argv": ["capture", "--out", str(d / "dl"), *L]}

    return [
        c("render ok", "ok", lambda d: {"argv": ["render", *L, "--out", str(d / "x.png")], "present": [d / "x.png"]}),
        c("--exposure 1e300", "refuse", lambda d: {"argv": ["render", "--exposure", "1e300", "--out", str(d / "x.png")]}),
        c("--exposure 0", "refuse", lambda d: {"argv": ["render", "--exposure", "0", "--out", str(d / "x.png")]}),
        c("--exposure nan", "refuse", lambda d: {"argv": ["render", "--exposure", "nan", "--out", str(d / "x.png")]}),
        c("--exposure 2e4", "refuse", lambda d: {"argv": ["render", "--exposure", "2e4", "--out", str(d / "x.png")]}),
        c("--scene FIFO", "refuse", lambda d: {"argv": ["render", "--scene", fifo(d), "--out", str(d / "x.png")]}),
        c("--scene /dev/zero", "refuse", lambda d: {"argv": ["render", "--scene", "/dev/zero", "--out", str(d / "x.png")]}),
        c("--scene a directory", "refuse", lambda d: {"argv": ["render", "--scene", str(d), "--out", str(d / "x.png")]}),
        c("--path FIFO", "refuse", lambda d: {"argv": ["sequence", "--path", fifo(d), "--out", str(d / "o")]}),
        c("--path /dev/zero", "refuse", lambda d: {"argv": ["sequence", "--path", "/dev/zero", "--out", str(d / "o")]}),
        c("--path /dev/stdin (pipe)", "refuse", lambda d: {"argv": ["sequence", "--path", "/dev/stdin", "--out", str(d / "o")],
                                                            "stdin": PATH.read_text(), "absent": [d / "o"]}),
        c("heightmap FIFO", "refuse", lambda d: {"argv": ["render", "--scene", scene(d, '[terrain]\nheightmap = "h.raw"\n'
                                                         'raw_width = 4\nraw_height = 4\n'), "--out", str(d / "x.png")],
                                                 "pre": lambda: os.mkfifo(d / "h.raw")}),
        c("heightmap /etc/passwd", "refuse", lambda d: {"argv": ["render", "--scene", scene(d, '[terrain]\nheightmap = '
                                                                '"/etc/passwd"\nraw_width = 4\nraw_height = 4\n'),
                                                                "--out", str(d / "x.png")], "expect_text": "--assets DIR"}),
        c("heightmap ../", "refuse", outside("../m.npy")),
        c("heightmap symlink out", "refuse", outside("link.npy")),
        c("--assets without --scene", "refuse", lambda d: {"argv": ["render", "--assets", str(d), "--out", str(d / "x.png")]}),
        c("--assets not a folder", "refuse", lambda d: {"argv": ["render", "--scene", scene(d, 'camera = "beach"\n'),
                                                                 "--assets", str(d / "none"), "--out", str(d / "x.png")]}),
        c("glTF buffer ../", "refuse", gltf_outside("../b.bin")),
        c("glTF buffer /etc/passwd", "refuse", gltf_outside("/etc/passwd")),
        c("glTF image ../", "refuse", gltf_outside("../t.png", image=True)),
        c("glTF buffer FIFO", "refuse", gltf_fifo),
        c("glTF 9500^2 image", "refuse", bomb),
        c("glTF 3 GB sparse .bin, %20 URI", "ok", sparse),
        c("glTF six textures, one image", "ok", six),
        c("path focus 1e9", "refuse", path_file('[[keyframe]]\ntime = 0\nposition = [0, 0, 10]\nlook_at = [9, 0, 10]\n'
                                                'focus = 1e9\n[[keyframe]]\ntime = 1\nposition = [5, 0, 10]\nlook_at = [15, 0, 10]\n')),
        c("path eye crosses look_at", "refuse", path_file('[[keyframe]]\ntime = 0\nposition = [0, 0, 10]\nlook_at = [20, 0, 10]\n'
                                                          '[[keyframe]]\ntime = 1\nposition = [20, 0, 10]\nlook_at = [0, 0, 10]\n')),
        c("capture --out symlink loop", "refuse", loop("")),
        c("capture --out loop/sub", "refuse", loop("sub")),
        c("capture --out a file", "refuse", a_file),
        c("capture --out dangling link", "refuse", dangling),
        c("passes >/dev/full", "refuse", lambda d: {"argv": ["passes"], "stdout": "full"}),
        c("passes | true", "refuse", lambda d: {"argv": ["passes"], "stdout": "closed"}),
        c("bench >/dev/full", "refuse", lambda d: {"argv": ["bench", "--frames", "1", "--warmup", "0", *L], "stdout": "full",
                                                   "errors_after": None}),
        c("video, full disk", "refuse", video_full),
        c("capture, full disk", "refuse", capture_full),
        c("capture --report, full disk", "refuse", report_full),
        c("SIGINT in render", "refuse", sig_render(signal.SIGINT)),
        c("SIGTERM in render", "refuse", sig_render(signal.SIGTERM)),
        c("SIGHUP in render", "refuse", sig_render(signal.SIGHUP)),
        c("SIGTERM in capture writing", "refuse", sig_capture),
        c("SIGINT in sequence", "refuse", sig_sequence),
        c("SIGINT in video", "refuse", sig_video(signal.SIGINT)),
        c("SIGTERM in video", "refuse", sig_video(signal.SIGTERM)),
        c("SIGKILL in video, rerun", "ok", kill_then_rerun),
        c("two threads, one Renderer", "ok", threads),
    ]


def temporaries(d: Path) -> list[str]:
    out = []
    for root, dirs, files in os.walk(d):
        out += [n for n in dirs + files if n.endswith(".tmp") or ".atoll-" in n]
    return out


def _limit_memory() -> None:
    """At most 8 GB of address space per case: an unbounded read (of /dev/zero, before the fix)
    fails there instead of taking a shared machine's memory."""
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (8 << 30, 8 << 30))


def run_case(name, expect, setup, d: Path) -> dict:
    spec = setup(d)
    if spec is None:
        return {"case": name, "outcome": "skipped"}
    if "pre" in spec:
        spec["pre"]()
    argv = spec["argv"] if spec["argv"][0] == PY else [PY, "-m", "atoll", *spec["argv"]]
    stdout = subprocess.PIPE
    if spec.get("stdout") == "full":
        stdout = open("/dev/full", "w")
    t0 = time.monotonic()
    p = subprocess.Popen(argv, stdin=subprocess.PIPE if "stdin" in spec else subprocess.DEVNULL, stdout=stdout,
                         stderr=subprocess.PIPE, text=True, env=ENV, cwd=d, preexec_fn=_limit_memory)
    if spec.get("stdout") == "closed":
        p.stdout.close()
    hang = False
    if "signal" in spec:
        sig, when = spec["signal"]
        while p.poll() is None and time.monotonic() - t0 < TIMEOUT:
            if when == "handler":
                try:
                    status = Path(f"/proc/{p.pid}/status").read_text()
                    mask = int(next(ln.split()[1] for ln in status.splitlines() if ln.startswith("SigCgt:")), 16)
                    if mask >> (signal.SIGTERM - 1) & 1:
                        time.sleep(0.5)
                        break
                except OSError:
                    pass
            elif when():
                break
            time.sleep(0.005)
        p.send_signal(sig)
    try:
        if spec.get("stdout") == "closed":
            err = p.stderr.read()
            p.wait(TIMEOUT)
        else:
            err = p.communicate(input=spec.get("stdin"), timeout=TIMEOUT)[1]
    except subprocess.TimeoutExpired:
        p.kill()
        err, hang = p.communicate()[1], True
    rc = p.returncode
    if spec.get("rerun"):
        r = subprocess.run(argv, capture_output=True, text=True, env=ENV, cwd=d, timeout=TIMEOUT)
        rc, err = r.returncode, r.stderr
    lines = [ln for ln in (err or "").splitlines() if ln.strip()]
    errors = [ln for ln in lines if ln.startswith("atoll: error: ")]
    traceback = any("Traceback" in ln or "Warning" in ln or "panic" in ln for ln in lines)
    left = temporaries(d) + [str(a) for a in spec.get("absent", []) if os.path.lexists(a)]
    if "whole_pngs" in spec:
        for f in Path(spec["whole_pngs"]).glob("*.png"):
            try:
                with Image.open(f) as im:
                    im.load()
            except Exception:
                left.append(str(f))
    if hang:
        outcome = "hang"
    elif rc < 0 or traceback:
        outcome = "crash"
    elif left:
        outcome = "partial files left"
    elif expect == "refuse":
        text_ok = spec.get("expect_text", "") in (errors[-1] if errors else "")
        n_after = spec.get("errors_after", 0)
        clean = rc != 0 and len(errors) == 1 and text_ok and (n_after is None or len(lines) == 1 + n_after)
        outcome = "clean refusal" if clean else "unclean refusal"
    else:
        outcome = "ok" if rc == 0 and all(os.path.exists(a) for a in spec.get("present", [])) and not errors else "failed"
    return {"case": name, "outcome": outcome, "rc": rc, "s": round(time.monotonic() - t0, 1),
            "line": errors[-1][:150] if errors else (lines[-1][:150] if lines else "")}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", default=None, help="run the cases whose name contains this")
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    rows = []
    for name, expect, setup in cases(light()):
        if a.only and a.only not in name:
            continue
        with tempfile.TemporaryDirectory() as tmp:
            d = Path(tmp)
            try:
                row = run_case(name, expect, setup, d)
            finally:
                for m in d.glob("disk*"):
                    subprocess.run(["umount", "-l", str(m)], capture_output=True)
        rows.append(row)
        print(f"{row['outcome']:<20} {row.get('s', 0):>6} s  rc {row.get('rc', '-')!s:>4}  {name:<32} {row.get('line', '')}",
              flush=True)
    count = {k: sum(r["outcome"] == k for r in rows) for k in
             ("clean refusal", "ok", "unclean refusal", "failed", "crash", "hang", "partial files left", "skipped")}
    print(f"{len(rows)} cases: " + ", ".join(f"{v} {k}" for k, v in count.items()))
    if a.json:
        Path(a.json).write_text(json.dumps({"rows": rows, "count": count}, indent=2))
    bad = count["crash"] + count["hang"] + count["partial files left"] + count["unclean refusal"] + count["failed"]
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
