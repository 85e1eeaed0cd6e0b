"""`atoll bench` runs at a small size and writes valid JSON (timings are measured, not asserted)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest


def test_bench_writes_json(tmp_path):
    out = tmp_path / "bench.json"
    r = subprocess.run([sys.executable, "-m", "atoll", "bench", "--frames", "3", "--width", "160", "--height", "90",
                        "--json", str(out)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    data = json.loads(out.read_text())
    names = [p["name"] for p in data["passes"]]
    assert "zprepass" in names and "main" in names
    assert data["frames"] == 3 and data["frame"]["draw_calls"] > 0 and data["frame"]["triangles"] > 0
    assert data["peak_host_mib"] > 0 and data["peak_gpu_mib"] > 0
    for p in data["passes"]:
        assert p["cpu_ms"]["min"] <= p["cpu_ms"]["median"] <= p["cpu_ms"]["max"]
    assert "frame" in r.stdout and "zprepass" in r.stdout


def test_bench_rejects_bad_counts():
    r = subprocess.run([sys.executable, "-m", "atoll", "bench", "--frames", "0"], capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.startswith("atoll: error: --frames")


def test_bench_throughput_reports_fps_and_python_ms(tmp_path):
    out = tmp_path / "tp.json"
    r = subprocess.run([sys.executable, "-m", "atoll", "bench", "--throughput", "--frames", "3", "--warmup", "1",
                        "--width", "160", "--height", "90", "--json", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    data = json.loads(out.read_text())
    assert data["frames"] == 3 and data["fps"] > 0
    assert 0 < data["python_ms"]["min"] <= data["python_ms"]["median"] <= data["python_ms"]["max"]
    # the main thread's CPU time cannot exceed the wall time of the frames it encoded
    assert data["python_ms"]["median"] <= data["wall_ms"] * 1.05
    assert "frames per second" in r.stdout


def test_throughput_orbit_moves_the_eye_about_the_target():
    # --orbit's flight: the eye turns about the target at its own height and distance, by the
    # given angle a frame (what the moving-camera Python ms are measured on)
    import math

    from atoll.api import Settings
    from atoll.bench import _orbit
    from atoll.scene.camera import Camera

    cam = Camera(eye=(10.0, 0.0, 5.0), target=(0.0, 0.0, 1.0))
    s = _orbit(Settings(), cam, 30.0, 3)
    assert s.look_at == cam.target
    assert s.eye == pytest.approx((0.0, 10.0, 5.0), abs=1e-9)
    assert math.dist(s.eye[:2], cam.target[:2]) == pytest.approx(10.0)
    r = subprocess.run([sys.executable, "-m", "atoll", "bench", "--orbit", "2", "--width", "32", "--height", "18"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and r.stderr.strip() == "atoll: error: --orbit needs --throughput"
