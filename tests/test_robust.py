"""Determinism (same input, same PNG bytes, across processes and within one), a short soak (no GPU
growth after warm-up, bounded pipeline cache), errors that name the pass, file and line, and an
allocation past the adapter's limits reported in one line."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys

import pytest

from atoll.api import Renderer, Settings
from atoll.errors import AtollError, ShaderError
from atoll.graph import FrameGraph
from atoll.graph.context import MAX_CACHED
from atoll.graph.pass_base import Pass, Tex
from fuzzing import run_atoll
from test_viewer import HERE, _env, xdisplay  # noqa: F401  (xdisplay: the Xvfb fixture)

EFFECTS = ["--camera", "beach", "--dof", "0.5", "--chroma-shift", "2", "--radial-blur", "0.3", "--wet-screen", "0.5",
           "--snow", "1", "--weapon", "on", "--hud", "--camera-velocity", "3,0,0", "--seconds", "2.5"]


def test_two_processes_write_identical_png_bytes(tmp_path):
    """Different hash seeds too: set/dict order keyed by str hashes must never reach the image."""
    outs = []
    for k, hash_seed in enumerate(("1", "2")):
        out = tmp_path / f"f{k}.png"
        r = subprocess.run([sys.executable, "-m", "atoll", "render", "--width", "64", "--height", "36", *EFFECTS,
                            "--out", str(out)], capture_output=True, text=True, timeout=300,
                           env={**os.environ, "PYTHONHASHSEED": hash_seed})
        assert r.returncode == 0, r.stderr
        outs.append(out.read_bytes())
    assert outs[0] == outs[1]


def _digest(frame) -> str:
    return hashlib.sha256(frame.image.tobytes()).hexdigest()


def test_one_process_renders_the_same_frame_whatever_came_before(renderer):
    """A renderer keeps state (adapted luminance, last camera, VSM cache, pipelines): a frame after
    other frames (another size, time and camera in a sequence with dt, disabled passes) equals a first one."""
    base = Settings(width=96, height=54, camera="beach", time="16:00", snow=0.5,
                    params={"dof": {"amount": 0.4}, "ui": {"hud": 1}})
    first = _digest(Renderer(gpu=renderer.gpu).render(base))
    r = Renderer(gpu=renderer.gpu)
    r.render(Settings(width=64, height=36, time="09:00", dt=0.1, eye=(50.0, 60.0, 20.0), look_at=(0.0, 0.0, 0.0)))
    r.render(Settings(width=96, height=54, disable=("ssao", "bloom")))
    assert _digest(r.render(base)) == first


def test_short_soak_does_not_grow_after_warm_up(renderer):
    from atoll import soak

    result = soak.run(40, (10, 40), renderer=Renderer(gpu=renderer.gpu))
    assert result.idle == {}, "every pass does its work in every soak frame"
    g = result.growth(10)
    assert g["gpu_objects"] == 0, result.samples[-1].by_kind
    assert g["gpu_mb"] == 0
    assert g["cache_entries"] == 0
    # no shader compiled again every frame (lavapipe JIT code: it once did ~2 a frame for the
    # cascades' impostors, whose vertex shader branched on the sun; docs/vegetation.md)
    assert result.samples[-1].jit_maps < 0 or g["jit_maps"] == 0, g
    # host RSS: ~0.08 MB a frame here (allocator noise, the sky-state cache filling); lavapipe's
    # per-frame shader variants for motion blur (1.3 MB a frame), the shadow mask (0.55) or the
    # sun shafts' attenuation switch (0.7) fail it, as would any 1 MB a frame
    assert g["host_mb"] / (g["to"] - g["from"]) < 0.4


def test_pipeline_cache_is_bounded_and_least_recently_used_goes_first(renderer):
    from atoll.graph import FrameContext

    ctx = FrameContext(gpu=renderer.gpu)
    made = []
    for i in range(MAX_CACHED + 50):
        ctx.pipeline(("k", i), lambda i=i: made.append(i) or i)
        ctx.pipeline(("k", 0), lambda: made.append("again"))  # kept warm: never evicted
    assert len(ctx.cache._items) == MAX_CACHED and "again" not in made
    assert ("k", 1) not in ctx.cache._items and ("k", MAX_CACHED + 49) in ctx.cache._items


class _Broken(Pass):
    """A crafted pass that fails on purpose; subclasses say how. Its WGSL sits in `folder`."""

    creates = (Tex("bad_out", "rgba8unorm"),)

    def __init__(self, folder=None):
        self.file = folder / "pass.py" if folder else None

    def encode(self, ctx, encoder):
        pass


class _BadWgsl(_Broken):
    name = "bad_wgsl"
    purpose = "a pass whose shader does not compile"

    def setup(self, ctx):
        ctx.shader(str(self.file), "broken.wgsl")


class _BadPipeline(_Broken):
    name = "bad_pipeline"
    purpose = "a pass whose pipeline fails validation (entry point missing)"

    def setup(self, ctx):
        module = ctx.shader(str(self.file), "ok.wgsl")
        ctx.device.create_compute_pipeline(layout="auto", compute={"module": module, "entry_point": "no_such"})


class _BadEncode(_Broken):
    name = "bad_encode"
    purpose = "a pass that dispatches with no pipeline set"

    def encode(self, ctx, encoder):
        cp = ctx.compute_pass(encoder)
        cp.dispatch_workgroups(1)
        cp.end()


class _Huge(_Broken):
    name = "huge"
    purpose = "a pass creating a texture past max-texture-dimension-2d"
    creates = (Tex("huge_map", "rgba8unorm", fixed=(100000, 4)),)


def _allocate(renderer, passes):
    from atoll.graph import FrameContext

    ctx = FrameContext(gpu=renderer.gpu, frame_buffer=renderer.ctx.frame_buffer)
    graph = FrameGraph(passes)
    graph.allocate(ctx, 16, 16)
    return graph, ctx


def test_wgsl_error_names_pass_file_and_line(renderer, tmp_path):
    (tmp_path / "broken.wgsl").write_text("// one\n\nfn f() -> f32 {\n    let x: f32 = 1u;\n    return x;\n}\n")
    with pytest.raises(ShaderError) as e:
        _allocate(renderer, [_BadWgsl(tmp_path)])
    msg = str(e.value)
    assert msg.startswith("pass bad_wgsl: ") and "broken.wgsl:4:" in msg and "\n" not in msg


def test_pipeline_validation_error_names_the_pass(renderer, tmp_path):
    (tmp_path / "ok.wgsl").write_text("@compute @workgroup_size(1) fn main() {}\n")
    with pytest.raises(AtollError) as e:
        _allocate(renderer, [_BadPipeline(tmp_path)])
    msg = str(e.value)
    assert msg.startswith("pass bad_pipeline (setup): ") and "no_such" in msg and "\n" not in msg


def test_validation_error_during_a_frame_names_the_pass(renderer):
    graph, ctx = _allocate(renderer, [_BadEncode()])
    with pytest.raises(AtollError) as e:
        graph.run(ctx)
    msg = str(e.value)
    assert msg.startswith("pass bad_encode (encode): ") and "\n" not in msg


def test_allocation_past_the_adapter_limit_is_one_line(renderer):
    with pytest.raises(AtollError) as e:
        _allocate(renderer, [_Huge()])
    msg = str(e.value)
    assert msg.startswith("cannot allocate huge_map (100000x4x1 rgba8unorm)") and "\n" not in msg


def test_cli_refuses_absurd_sizes_and_densities_in_one_line(tmp_path):
    from fuzzing import check_outcome

    for argv in (["--width", "100000"], ["--set", "vegetation.density_scale=1000"], ["--eye", "nan,1,2"]):
        out = tmp_path / "x.png"
        r = run_atoll(["render", *argv, "--look-at", "0,0,0", "--out", str(out)], cwd=tmp_path)
        assert check_outcome(r, out) == "refused", argv


@pytest.mark.slow
def test_long_soak_gpu_side_is_flat(renderer):
    """300 frames (minutes on lavapipe): benchmarks/soak.py runs the 2000-frame version."""
    from atoll import soak

    g = soak.run(300, (50, 300), renderer=Renderer(gpu=renderer.gpu)).growth(50)
    assert g["gpu_objects"] == 0 and g["gpu_mb"] == 0 and g["cache_entries"] == 0



def test_viewer_recovers_from_a_lost_device(xdisplay, tmp_path):
    """device.destroy() mid-session: one line on stderr, a new device, and the frame renders again."""
    out = tmp_path / "lost.json"
    r = subprocess.run([sys.executable, str(HERE / "viewer_lost_session.py"), str(out)],
                       env=_env(DISPLAY=xdisplay), capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, r.stderr[-3000:]
    rec = json.loads(out.read_text())
    assert rec["closed"] and rec["frames"] >= 6
    assert rec["resets"] == 1 and rec["new_device"] and "lost" in rec["message"]
    assert rec["after"] > 5 and abs(rec["after"] - rec["before"]) < 0.05 * rec["before"]  # the same view again
    assert sum("device was lost" in line for line in r.stderr.splitlines()) >= 1
    assert "Traceback" not in r.stderr


def test_frame_texture_estimate_matches_what_allocate_creates(renderer):
    """The budget check before allocating sums the graph's textures: within a few per cent of
    wgpu-py's own accounting of the textures allocate() then creates (formats' padding aside)."""
    from atoll.memory import gpu_counts

    r = Renderer(gpu=renderer.gpu)
    r.render(Settings(width=64, height=36))
    before_est, before = r.graph.texture_bytes(r.ctx, 64, 36), gpu_counts()["Texture"]["resource_mem"]
    r.render(Settings(width=240, height=136))
    grown = gpu_counts()["Texture"]["resource_mem"] - before
    estimated = r.graph.texture_bytes(r.ctx, 240, 136) - before_est
    assert grown > 0 and abs(estimated - grown) < 0.05 * grown


def test_primed_c_types_are_the_ones_cffi_would_parse(renderer):
    """gpu/cffi_types: the cached pointer and array types wgpu-py creates its structs with are
    the very types cffi's parser makes for the same spellings (a sample: parsing is slow)."""
    from wgpu.backends.wgpu_native._ffi import ffi

    from atoll.gpu import cffi_types

    cffi_types.prime()   # the renderer fixture primed already: a second call adds nothing
    assert cffi_types.prime() == 0
    names = [s for s, _ in cffi_types.spellings(ffi)]
    assert len(names) > 400 and "WGPURenderPassDescriptor *" in names and "WGPUTextureFormat[]" in names
    sample = names[::45] + ["WGPURenderPassDescriptor *", "WGPUTextureFormat[]", "WGPUBindGroupLayout[]",
                            "WGPUBufferDescriptor *"]
    with ffi._lock:
        for spelled in sample:
            primed = ffi._parsed_types[spelled][0]
            assert primed is ffi._get_cached_btype(ffi._parser.parse_type(spelled)), spelled
