"""The WGSL loader: includes expand once, errors name the file and line; shared WGSL matches numpy."""

from __future__ import annotations

import numpy as np
import pytest
import wgpu

from atoll.errors import ShaderError
from atoll.gpu.wgsl import compile_wgsl, load_wgsl


def test_includes_expand_once_and_map_lines(tmp_path):
    (tmp_path / "a.wgsl").write_text("// a\nconst A: f32 = 1.0;\n")
    (tmp_path / "b.wgsl").write_text('#include "a.wgsl"\nconst B: f32 = A;\n')
    (tmp_path / "m.wgsl").write_text('#include "a.wgsl"\n#include "b.wgsl"\nconst C: f32 = B;\n')
    src = load_wgsl(tmp_path / "m.wgsl")
    assert src.code.count("const A") == 1
    assert src.where(src.code.splitlines().index("const C: f32 = B;") + 1).endswith("m.wgsl:3")


def test_missing_include_names_file_and_line(tmp_path):
    (tmp_path / "m.wgsl").write_text('// x\n#include "nowhere.wgsl"\n')
    with pytest.raises(ShaderError, match=r'm.wgsl:2: #include "nowhere.wgsl" not found'):
        load_wgsl(tmp_path / "m.wgsl")


def test_compile_error_names_pass_file_and_line(renderer, tmp_path):
    (tmp_path / "inc.wgsl").write_text("fn ok() -> f32 { return 1.0; }\n")
    (tmp_path / "bad.wgsl").write_text('#include "inc.wgsl"\n\nfn f() -> f32 {\n    let x: f32 = 1u;\n    return x;\n}\n')
    with pytest.raises(ShaderError) as e:
        compile_wgsl(renderer.gpu.device, tmp_path / "bad.wgsl", label="mypass")
    msg = str(e.value)
    assert msg.startswith("pass mypass: ") and "bad.wgsl:4:" in msg and "\n" not in msg


def test_view_vector_matches_numpy(renderer, render, tmp_path):
    """shaders/depth.wgsl world_position() on the GPU against the same maths in numpy."""
    from conftest import view_vectors

    frame, _ = render(camera="beach")  # leaves the beach camera in the frame uniforms
    (tmp_path / "k.wgsl").write_text(
        '#include "depth.wgsl"\n'
        "@group(0) @binding(1) var<storage, read_write> out: array<vec4f>;\n"
        "@compute @workgroup_size(8, 8) fn main(@builtin(global_invocation_id) id: vec3u) {\n"
        "    if (id.x >= 320u || id.y >= 180u) { return; }\n"
        "    let d = 0.001 + 0.999 * f32(id.x) / 320.0;\n"
        "    out[id.y * 320u + id.x] = vec4f(world_position(pixel_uv(id.xy, vec2u(320u, 180u)), d), d);\n"
        "}\n")
    dev = renderer.gpu.device
    module = compile_wgsl(dev, tmp_path / "k.wgsl", label="test")
    pipe = dev.create_compute_pipeline(layout="auto", compute={"module": module, "entry_point": "main"})
    buf = dev.create_buffer(size=320 * 180 * 16, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC)
    bg = dev.create_bind_group(layout=pipe.get_bind_group_layout(0), entries=[
        {"binding": 0, "resource": {"buffer": renderer.ctx.frame_buffer}}, {"binding": 1, "resource": {"buffer": buf}}])
    enc = dev.create_command_encoder()
    cp = enc.begin_compute_pass()
    cp.set_pipeline(pipe)
    cp.set_bind_group(0, bg)
    cp.dispatch_workgroups(40, 23)
    cp.end()
    dev.queue.submit([enc.finish()])
    gpu = np.frombuffer(dev.queue.read_buffer(buf), np.float32).reshape(180, 320, 4)
    ref = np.asarray(frame.camera.eye) + view_vectors(frame.camera, 320, 180) * gpu[..., 3:4].astype(np.float64)
    assert np.abs(gpu[..., :3] - ref).max() < 1e-3 * frame.camera.far * 1e-2
