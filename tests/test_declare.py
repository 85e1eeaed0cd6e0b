"""The declared form of a pass (graph/declare.py): generated bindings and their checks, pooled
transients, neutral outputs of an inactive pass, optional inputs. Crafted passes whose WGSL sits
in tests/declared/, run alone on the real adapter at 16x16."""

from __future__ import annotations

import numpy as np
import pytest

from atoll.api import run_passes
from atoll.errors import UsageError
from atoll.graph import Compute, DeclarationError, Input, Pass, Sampler, Setting, Tex, Use, write
from atoll.graph.bindings import BoundProgram
from atoll.graph.declare import generate_block

SIZE = (16, 16)


def _fill_then_copy(name: str, value: float) -> Pass:
    """A pass whose scratch is filled with `value` and then copied into its output."""

    class P(Pass):
        transients = (Tex(f"{name}_scratch", "r32float", storage=True),)
        outputs = (Tex(f"{name}_out", "r32float", storage=True),)
        settings = {"value": Setting(value, "what the scratch is filled with")}
        programs = {
            "fill": Compute("declared/fill.wgsl", ("settings", write(f"{name}_scratch", "out")),
                            grid=f"{name}_scratch"),
            "copy": Compute("declared/copy.wgsl", (Use(f"{name}_scratch", "src"), write(f"{name}_out", "dst")),
                            grid=f"{name}_out"),
        }

    P.name = name
    return P()


def _run(renderer, passes, keep=False):
    return run_passes(renderer, passes, {}, size=SIZE, keep_transients=keep)


def test_two_passes_scratch_share_one_texture_and_each_reads_its_own(renderer):
    g = _run(renderer, [_fill_then_copy("a", 0.25), _fill_then_copy("b", 0.75)])
    assert g.pool.shares("a_scratch", "b_scratch")
    assert g.ctx.textures["a_scratch"] is g.ctx.textures["b_scratch"]
    assert np.all(g.capture("a_out") == 0.25) and np.all(g.capture("b_out") == 0.75)
    assert np.all(g.capture("b_scratch") == 0.75)      # written last: still there
    with pytest.raises(UsageError, match="pooled"):
        g.capture("a_scratch")                          # overwritten by b: refused, not wrong
    # pooled, the two scratch textures cost one
    kept = _run(renderer, [_fill_then_copy("a", 0.25), _fill_then_copy("b", 0.75)], keep=True)
    one = 16 * 16 * 4
    assert kept.texture_bytes(kept.ctx, *SIZE) - g.texture_bytes(g.ctx, *SIZE) == one


def test_kept_transients_each_capture_correctly(renderer):
    g = _run(renderer, [_fill_then_copy("a", 0.25), _fill_then_copy("b", 0.75)], keep=True)
    assert g.ctx.textures["a_scratch"] is not g.ctx.textures["b_scratch"]
    assert np.all(g.capture("a_scratch") == 0.25) and np.all(g.capture("b_scratch") == 0.75)


def test_a_transient_read_by_another_pass_is_refused(renderer):
    class Reader(Pass):
        name = "reader"
        inputs = ("a_scratch",)

    from atoll.graph import FrameGraph, GraphError

    with pytest.raises(GraphError, match="transient 'a_scratch' of pass 'a' is read by another pass"):
        FrameGraph([_fill_then_copy("a", 0.5), Reader()])


def test_inactive_pass_writes_its_neutral_value_and_runs_nothing(renderer):
    class Off(Pass):
        name = "off"
        outputs = (Tex("off_out", "r32float", storage=True, neutral=(0.125, 0, 0, 0)),)
        settings = {"value": Setting(0.75, "")}
        programs = {"fill": Compute("declared/fill.wgsl", ("settings", write("off_out", "out")), grid="off_out")}

        def active(self, ctx):
            return False

    g = _run(renderer, [Off()])
    assert np.all(g.capture("off_out") == 0.125)
    assert g.stats[1].draws == 0


def test_optional_input_binds_a_neutral_stand_in(renderer):
    class Reads(Pass):
        name = "reads"
        inputs = (Input("maybe_mask", optional=True, neutral=(0.5, 0, 0, 0), format="r32float"),)
        outputs = (Tex("reads_out", "r32float", storage=True),)
        programs = {"copy": Compute("declared/copy.wgsl", (Use("maybe_mask", "src"), write("reads_out", "dst")),
                                    grid="reads_out")}

    g = _run(renderer, [Reads()])
    assert np.all(g.capture("reads_out") == 0.5)
    # and when a pass does write it, that is what is read
    mask = np.full((16, 16), 0.3, np.float32)
    g = run_passes(renderer, [Reads()], {"maybe_mask": (mask, "r32float")})
    assert np.allclose(g.capture("reads_out"), 0.3)


def _bad(name: str, wgsl: str, uses) -> Pass:
    class Bad(Pass):
        outputs = (Tex(f"{name}_out", "r32float", storage=True),)
        settings = {"value": Setting(1.0, "")}
        samplers = (Sampler("lin"),)
        programs = {"main": Compute(wgsl, uses, grid=f"{name}_out")}

    Bad.name = name
    return Bad()


def test_a_declared_binding_the_shader_does_not_use_is_an_error(renderer):
    with pytest.raises(DeclarationError, match=r"pass unused: fill\.wgsl binds 'lin' but never uses it"):
        _run(renderer, [_bad("unused", "declared/fill.wgsl", ("settings", write("unused_out", "out"), "lin"))])


def test_a_shader_binding_nothing_declares_is_an_error(renderer):
    with pytest.raises(DeclarationError, match=r"pass hand: tests/declared/hand_binding\.wgsl:3: @binding written by "
                                               r"hand|pass hand: .*hand_binding\.wgsl:3: @binding written by hand"):
        _run(renderer, [_bad("hand", "declared/hand_binding.wgsl", ("settings", write("hand_out", "out")))])


def test_a_use_the_pass_does_not_declare_is_an_error(renderer):
    with pytest.raises(DeclarationError, match="fill.wgsl uses 'nowhere', which the pass does not declare"):
        _run(renderer, [_bad("undeclared", "declared/fill.wgsl", ("settings", write("nowhere", "out")))])


def test_generated_block_lists_the_uses_in_order_and_the_settings_struct(renderer):
    from atoll.passes.ssao.ssao import SsaoPass

    g = run_passes(renderer, [SsaoPass()], {"linear_depth": (np.full((16, 16), 0.5, np.float32), "r32float")})
    bound: BoundProgram = g.programs[("ssao", "ssao")]
    block = generate_block("ssao", "ssao", bound.slots, SsaoPass.settings)
    fields = [line.split(":")[0].strip() for line in block.split("struct Settings {")[1].split("}")[0].splitlines()
              if line.strip()]
    assert fields == list(SsaoPass.settings)
    lines = [line for line in block.splitlines() if line.startswith("@group")]
    assert lines[0] == "@group(0) @binding(1) var<uniform> settings: Settings;"
    assert [line.split(":")[0].split()[-1] for line in lines][1:] == [
        "linear_depth", "ao_depth", "ssao_out", "kernel", "depth_sampler"]
    assert "texture_storage_2d<rgba8unorm, write>" in lines[3]


def test_settings_are_uploaded_only_when_they_change(renderer):
    p = _fill_then_copy("a", 0.25)
    g = _run(renderer, [p])
    ctx = g.ctx
    writes = []
    real = ctx.device.queue.write_buffer
    ctx.device.queue.write_buffer = lambda *a, **k: (writes.append(a[0]), real(*a, **k))[1]
    try:
        g.run(ctx)
        assert ctx.settings_buffer(p) not in writes            # same values: no upload
        ctx.inputs.params["a"]["value"] = 0.5
        g.run(ctx)
        assert np.all(g.capture("a_out") == 0.5)
    finally:
        del ctx.device.queue.write_buffer
