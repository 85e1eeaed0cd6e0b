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
    from a kept descriptor (none is added) and stages its buffer writes in one queue write
    (Uploads), and terrain_ao and the vegetation replay bundles
    recorded once for every camera; the images are those the public begin_*_pass path and
    the queue's own writes draw, frame for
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
    queue = renderer.gpu.device.queue
    writes = []
    monkeypatch.setattr(queue, "write_buffer", lambda *a, _real=queue.write_buffer: (writes.append(a[0].label),
                                                                                     _real(*a))[1], raising=False)
    for f in frames[:2]:
        renderer.render(f, readback=False)
    monkeypatch.delattr(queue, "write_buffer")
    assert writes == ["atoll-uploads"] * 2   # a frame's writes (the Frame block at least) staged as one
    assert len(renderer.ctx.pass_descriptors) == kept and ao._bundles is bundles
    renderer.render(replace(s, camera="summit"), readback=False)   # other patches: the same pool
    assert ao._bundles is bundles
    assert plants and {k: v[1] for k, v in veg._bundles.items()} == plants

    monkeypatch.setattr(encoding, "_FAST", False)
    monkeypatch.setattr(encoding.Uploads, "GATHER", False)   # every buffer write to the queue, as it is made
    slow = run()
    assert len(renderer.ctx.pass_descriptors) == 0
    assert (fast[-1] == slow[-1]).all()
    renderer.reset_history()


def test_staged_writes_land_as_the_queue_writes_would(renderer):
    """gpu/encoding.py Uploads: gathered writes reach their buffers in call order (the later of two
    overlapping writes wins), an unaligned or a large one goes to the queue at once, and a frame
    given up (end) writes what it had gathered straight to the queue."""
    import numpy as np
    import wgpu

    from atoll.gpu.encoding import Uploads

    dev = renderer.gpu.device
    bufs = [dev.create_buffer(size=1 << 17, usage=wgpu.BufferUsage.COPY_DST | wgpu.BufferUsage.COPY_SRC)
            for _ in range(2)]
    u = Uploads()
    u.write(dev, bufs[0], 0, bytes([9] * 8))   # not begun: straight to the queue
    assert len(u) == 0
    u.begin()
    u.write(dev, bufs[0], 4, np.arange(4, dtype=np.uint32))
    u.write(dev, bufs[0], 8, bytes([7] * 8))          # overlaps the last 8 bytes above
    u.write(dev, bufs[1], 0, bytes([5] * (Uploads.LARGEST + 4)))   # large: to the queue
    assert len(u) == 2
    dev.queue.submit([u.finish(dev)])
    u.write(dev, bufs[1], 16, bytes([3] * 4))
    u.end(dev)                                         # given up: written as asked
    assert not u.active and len(u) == 0
    a = np.frombuffer(dev.queue.read_buffer(bufs[0], 0, 24), np.uint8)
    expect = np.zeros(24, np.uint8)
    expect[:8] = 9
    expect[4:20] = np.frombuffer(np.arange(4, dtype=np.uint32).tobytes(), np.uint8)
    expect[8:16] = 7
    assert (a == expect).all()
    b = np.frombuffer(dev.queue.read_buffer(bufs[1], 0, 24), np.uint8)
    assert (b[:16] == 5).all() and (b[16:20] == 3).all() and (b[20:] == 5).all()
