"""The frame graph's contract: reads need earlier writers, one creator per resource, passes
switch off cleanly, timings and counts are recorded."""

from __future__ import annotations

import pytest

from atoll.errors import UsageError
from atoll.frame.frame import build_passes
from atoll.graph import FrameGraph, GraphError, Pass, Tex


class _P(Pass):
    def __init__(self, name, reads=(), creates=(), modifies=()):
        self.name, self.inputs, self.outputs, self.modifies = name, reads, creates, modifies


def test_read_without_writer_is_refused():
    with pytest.raises(GraphError, match="'b' reads 'x', which no earlier pass writes"):
        FrameGraph([_P("a", creates=(Tex("y", "r32float"),)), _P("b", reads=("x",))])


def test_read_before_its_writer_is_refused():
    with pytest.raises(GraphError, match="no earlier pass"):
        FrameGraph([_P("b", reads=("x",)), _P("a", creates=(Tex("x", "r32float"),))])


def test_modify_needs_a_creator_and_creators_are_unique():
    with pytest.raises(GraphError):
        FrameGraph([_P("a", modifies=("x",))])
    with pytest.raises(GraphError, match="already created"):
        FrameGraph([_P("a", creates=(Tex("x", "r32float"),)), _P("b", creates=(Tex("x", "r32float"),))])


def test_the_frame_is_consistent_and_in_order():
    g = FrameGraph(build_passes())
    names = [p["name"] for p in g.describe()]
    assert names.index("zprepass") < names.index("main") < names.index("tonemap")
    # The high clouds' layer comes first; the sky creates the HDR target under it, the main pass
    # shades geometry, low clouds blend over, fog last.
    assert names.index("high_clouds") < names.index("sky")
    assert g.writers["hdr_color"][0] == "sky" and "main" in g.writers["hdr_color"]
    w = g.writers["hdr_color"]
    assert w.index("main") < w.index("low_clouds") < w.index("fog")


def test_unknown_or_required_pass_cannot_be_disabled():
    with pytest.raises(UsageError, match="unknown pass"):
        FrameGraph(build_passes(), {"nope"})
    with pytest.raises(UsageError, match="cannot be disabled"):
        FrameGraph(build_passes(), {"tonemap"})


def test_every_pass_is_timed_and_counted(render):
    frame, _ = render(camera="beach")
    stats = {s.name: s for s in frame.stats}
    assert all(s.cpu_ms >= 0 for s in stats.values())
    if frame.adapter["features"] and "timestamp-query" in frame.adapter["features"]:
        # Passes may skip their GPU work on a frame (a cached table): >= 0, and > 0 for geometry.
        assert all(s.gpu_ms is not None and s.gpu_ms >= 0 for s in stats.values())
        assert stats["zprepass"].gpu_ms > 0 and stats["main"].gpu_ms > 0
    assert stats["zprepass"].draws == stats["main"].draws > 1
    assert stats["zprepass"].triangles == stats["main"].triangles > 1000


def test_resources_have_declared_formats_and_sizes(renderer, render):
    render()
    res = renderer.resources()
    assert res["linear_depth"]["format"] == "r32float"
    assert res["hdr_color"]["format"] == "rgba16float"
    assert res["depth"]["format"] in ("depth32float-stencil8", "depth24plus-stencil8")
    # each at its declared size: the screen's, a fraction of it (bloom, shafts) or fixed (1x1)
    assert all(r["size"] == list(renderer.graph.size_of(n, 320, 180)) for n, r in res.items())
    assert res["linear_depth"]["size"] == res["hdr_color"]["size"] == [320, 180]


class _BrokenDraw(Pass):
    """Dispatches a compute pass with no pipeline set: a GPU validation error inside encode()."""

    name = "broken"
    reads = ("linear_depth",)

    def encode(self, ctx, encoder):
        cp = ctx.compute_pass(encoder)
        cp.dispatch_workgroups(1, 1, 1)
        cp.end()


def test_gpu_error_during_a_frame_names_the_pass(renderer):
    import numpy as np

    from atoll.api import run_passes
    from atoll.graph import PassError

    depth = np.ones((8, 8), np.float32)
    with pytest.raises(PassError, match=r"^pass broken \(encode\): ") as e:
        run_passes(renderer, [_BrokenDraw()], {"linear_depth": (depth, "r32float")})
    assert "\n" not in str(e.value)


def test_frames_without_readback_never_wait_for_their_own_timestamps(renderer):
    from atoll.api import Settings

    s = Settings(width=160, height=90, camera="beach")
    renderer.render(s)
    timer = renderer.ctx.timer
    if timer is None:
        pytest.skip("the adapter has no timestamp queries")
    waits = timer.waits
    for _ in range(timer.ring + 1):
        frame = renderer.render(s, readback=False)
        assert frame.image is None and all(st.gpu_ms is None for st in frame.stats)
    assert timer.waits == waits                     # no frame mapped its own queries
    assert timer.read_age == timer.ring - 1         # the slot read was mapped ring - 1 frames before
    assert renderer.ctx.last_gpu_ms.get("zprepass", 0) > 0   # an earlier frame's, read from the ring
    for _ in range(timer.ring):   # waited-for frames again: the slots whose maps nobody read are freed
        assert renderer.render(s).image is not None


def test_a_steady_loop_reuses_its_pass_descriptors_and_draws_the_same_image(renderer, monkeypatch):
    """gpu/encoding.py: once the timestamp ring has gone round, a still frame begins every pass
    from a kept descriptor (none is added), and terrain_ao and the vegetation replay bundles
    recorded once for every camera; the images are those the public begin_*_pass path draws, frame for
    frame from the same fresh history. (Every cascade drawn every frame: with far_refresh's turn the passes' timestamp
    slots cycle over more frames.)"""
    from dataclasses import replace

    from atoll.api import Settings
    from atoll.gpu import encoding

    s = Settings(width=64, height=36, camera="beach", preset="medium", params={"sun_shadows": {"far_refresh": 5}})
    ring = renderer.ctx.timer.ring if renderer.ctx is not None and renderer.ctx.timer else 3
    frames = [replace(s, seconds=i / 30) for i in range(ring + 2)]

    def run():
        renderer.reset_history()
        return [renderer.render(f, readback=i > ring).image for i, f in enumerate(frames)]

    fast = run()
    assert len(renderer.ctx.pass_descriptors) > 0
    kept = len(renderer.ctx.pass_descriptors)
    ao = next(p for p in renderer.graph.passes if p.name == "terrain_ao")
    bundles = ao._bundles
    veg = renderer.ctx.objects["vegetation_batches"]
    plants = {k: v[1] for k, v in veg._bundles.items()}   # the plants' views' bundles
    for f in frames[:2]:
        renderer.render(f, readback=False)
    assert len(renderer.ctx.pass_descriptors) == kept and ao._bundles is bundles
    renderer.render(replace(s, camera="summit"), readback=False)   # other patches: the same pool
    assert ao._bundles is bundles
    assert plants and {k: v[1] for k, v in veg._bundles.items()} == plants

    monkeypatch.setattr(encoding, "_FAST", False)
    slow = run()
    assert len(renderer.ctx.pass_descriptors) == 0
    assert (fast[-1] == slow[-1]).all()
    renderer.reset_history()
