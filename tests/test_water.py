"""Water (crysis-techniques.md sections 4, 7, 8): the reflection pass, the FFT ocean, the ocean
surface's depth and optics, and the caustics."""

from __future__ import annotations

from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest
import wgpu

from atoll.api import Settings, run_passes
from atoll.passes.reflection.reflection import ReflectionPass
from atoll.draw.terrain import TerrainDrawable, upload_mesh
from atoll.gpu.wgsl import compile_wgsl
from atoll.scene.camera import Camera
from atoll.scene.ocean_spectrum import N, TILE, OceanSpectrum
from atoll.scene.scene import build_scene
from atoll.scene.terrain import VERTEX_DTYPE
from conftest import view_vectors

FLAT = {"ocean_waves": {"height": 0.0}}
SHORE = dict(eye=(381.9, -146.4, 1.8), look_at=(360.0, -138.0, -2.0))  # beach preset, looking down at the shallows


def positions(frame, d):
    v = view_vectors(frame.camera, d.shape[1], d.shape[0])
    return np.asarray(frame.camera.eye) + v * d[..., None].astype(np.float64)


# -- the FFT spectrum -------------------------------------------------------------------------

def test_wave_heights_have_the_spectrum_variance():
    spectra = [OceanSpectrum(seed, rms_height=0.3) for seed in range(40)]
    expected = spectra[0].expected_variance()  # sum_k P(k) + P(-k), independent of the seed
    assert expected == pytest.approx(0.09, rel=1e-9)
    for t in (0.0, 7.3):
        var = np.array([(s.fields(t).displacement[..., 2] ** 2).mean() for s in spectra])
        # The mean of 40 independent realisations within 4 standard errors of the expectation.
        assert abs(var.mean() - expected) < 4 * var.std() / np.sqrt(len(var)) + 1e-12
    assert np.abs(spectra[0].fields(0.0).displacement[..., 2].mean()) < 1e-9  # no k = 0 term


def test_surface_tiles_without_seams_and_moves_with_time():
    f = OceanSpectrum(3).fields(2.0)
    for a in (f.displacement[..., 2], f.slope[..., 0], f.hessian[..., 0]):
        inner = np.abs(np.diff(a, axis=1)).max()
        wrap = np.abs(a[:, 0] - a[:, -1]).max()          # across the tile's edge
        assert wrap <= 1.05 * inner and np.abs(a[0] - a[-1]).max() <= 1.05 * np.abs(np.diff(a, axis=0)).max()
    # The slopes are the height's derivative: a central difference of the field agrees.
    h = f.displacement[..., 2]
    dx = (np.roll(h, -1, axis=1) - np.roll(h, 1, axis=1)) / (2 * TILE / N)
    assert np.corrcoef(dx.ravel(), f.slope[..., 0].ravel())[0, 1] > 0.9
    assert np.abs(OceanSpectrum(3).fields(2.5).displacement - f.displacement).max() > 0.01


def test_wave_textures_hold_this_frames_spectrum(render):
    frame, capture = render(width=96, height=54, seconds=4.0, params={"ocean_waves": {"height": 0.3}})
    a, b = OceanSpectrum(frame.settings.seed, rms_height=0.3).fields(4.0).textures()
    gpu_a, gpu_b = capture("wave_displacement").astype(np.float64), capture("wave_slope").astype(np.float64)
    assert np.abs(gpu_a - a).max() < 2e-3 * np.abs(a).max() + 1e-4
    assert np.abs(gpu_b - b).max() < 2e-3 * np.abs(b).max() + 1e-4


# -- the surface's depth ------------------------------------------------------------------------

@pytest.mark.parametrize("camera", ["beach", "sea", "overview"])
def test_flat_water_depth_lies_on_the_plane(render, camera):
    frame, capture = render(camera=camera, params=FLAT)
    d = capture("linear_depth")[..., 0]
    behind = capture("scene_depth")[..., 0]
    water = d < behind                                  # the ocean drew these pixels
    assert water.mean() > 0.15
    p = positions(frame, d)[water]
    dist = np.linalg.norm(p - np.asarray(frame.camera.eye), axis=1)
    # float32 depth: a relative error of a few 1e-7 of the distance
    assert np.all(np.abs(p[:, 2]) < 1e-3 + 2e-6 * dist)


def test_waves_move_the_surface_off_the_plane(render):
    frame, capture = render(camera="beach", params={"ocean_waves": {"height": 0.3}})
    d, behind = capture("linear_depth")[..., 0], capture("scene_depth")[..., 0]
    p = positions(frame, d)[d < behind]
    near = np.linalg.norm(p - np.asarray(frame.camera.eye), axis=1) < 200
    assert np.abs(p[near, 2]).max() > 0.1 and np.abs(p[near, 2]).max() < 3.0


def test_grid_rows_above_the_horizon_are_one_strip_and_change_nothing(render, renderer, monkeypatch):
    """The projected grid's rows wholly above the horizon are drawn as one strip (ocean.py
    clamped_rows): far fewer triangles from the beach, the same picture and depth as all rows."""
    import atoll.passes.ocean.ocean as ocean_module

    frames = []
    for skip in (True, False):
        if not skip:
            monkeypatch.setattr(ocean_module, "clamped_rows", lambda *a: 0)
            ocean._rows_key = None      # the rows are kept per camera: ask again
        frame, capture = render(width=160, height=90, camera="beach")
        ocean = next(p for p in renderer.graph.passes if p.name == "ocean")
        tris = next(s.triangles for s in frame.stats if s.name == "ocean")
        frames.append((tris, capture("hdr_color"), capture("linear_depth")))
    ocean._rows_key = None
    (t_skip, hdr_skip, d_skip), (t_all, hdr_all, d_all) = frames
    assert t_skip < 0.6 * t_all
    assert np.array_equal(hdr_skip, hdr_all) and np.array_equal(d_skip, d_all)


def test_camera_under_water_renders(render):
    frame, capture = render(eye=(381.9, -146.4, -0.8), look_at=(330.0, -126.0, 0.5))
    hdr = capture("hdr_color").astype(np.float64)
    assert np.isfinite(hdr).all()
    assert hdr[..., 2].mean() > hdr[..., 0].mean()      # tinted by the water's red absorption


@pytest.mark.parametrize("name", ["reflection", "ocean_waves", "caustics", "ocean"])
def test_each_water_pass_can_be_disabled(render, name):
    frame, capture = render(width=96, height=54, camera="beach", disable=(name,))
    assert np.isfinite(capture("hdr_color").astype(np.float64)).all()
    assert frame.image.std() > 5


def test_capture_holds_the_water_resources(render):
    frame, capture = render(width=64, height=36)
    for name in ("reflection", "wave_displacement", "refraction", "caustics"):
        assert np.isfinite(capture(name).astype(np.float64)).all()


# -- the reflection pass on a crafted scene ---------------------------------------------------

def _wall(x0, x1, y, z0, z1):
    """A vertical quad, both windings (seen from either side)."""
    v = np.zeros(4, VERTEX_DTYPE)
    v["position"] = [(x0, y, z0), (x1, y, z0), (x1, y, z1), (x0, y, z1)]
    v["normal"] = (0, -1, 0)
    v["material"] = (255, 0, 0, 0)
    return v, np.array([0, 1, 2, 0, 2, 3, 0, 2, 1, 0, 3, 2], np.uint32)


def _stub_terrain(count):
    patch = SimpleNamespace(aabb_min=(-1e4, -1e4, -50.0), aabb_max=(1e4, 1e4, 50.0), lod_ranges=[(0, count)])
    return SimpleNamespace(patches=[patch], select_draws=lambda eye, planes, lod_distance=96.0: [(0, count)])


def _project(camera, pts, w, h):
    c = (camera.view_proj() @ np.c_[pts, np.ones(len(pts))].T).T
    ndc = c[:, :2] / c[:, 3:4]
    return np.c_[(ndc[:, 0] * 0.5 + 0.5) * w, (0.5 - ndc[:, 1] * 0.5) * h]


def _inside(poly, px, margin):
    """Pixel centres px (M, 2) at least `margin` pixels inside the convex polygon (CCW or CW)."""
    e = np.roll(poly, -1, axis=0) - poly
    cross = (e[None, :, 0] * (px[:, None, 1] - poly[None, :, 1]) - e[None, :, 1] * (px[:, None, 0] - poly[None, :, 0]))
    cross /= np.linalg.norm(e, axis=1)[None]
    s = np.sign(cross.sum(axis=1, keepdims=True))
    return (cross * s).min(axis=1)


def test_reflection_shows_mirror_images_and_nothing_below_the_plane(renderer):
    above = _wall(-6.0, 6.0, 0.0, 1.0, 8.0)
    below = _wall(9.0, 16.0, 0.0, -8.0, -1.0)
    verts = np.concatenate([above[0], below[0]])
    idx = np.concatenate([above[1], below[1] + 4])
    gpu = TerrainDrawable(upload_mesh(renderer.gpu.device, verts, idx, "test-walls"), None)
    base = build_scene(1, Settings().sun())
    scene = replace(base, terrain=_stub_terrain(len(idx)))
    camera = Camera(eye=(4.0, -25.0, 10.0), target=(4.0, 0.0, -3.0), aspect=2.0)
    graph = run_passes(renderer, [ReflectionPass()], {}, camera=camera, scene=scene,
                       terrain=gpu, size=(240, 120))
    depth = graph.capture("reflection_depth")[..., 0]
    color = graph.capture("reflection").astype(np.float64)
    h, w = depth.shape
    assert (w, h) == (120, 60)                                          # half size
    assert np.isfinite(color).all()
    px = np.stack(np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5), -1).reshape(-1, 2)
    drawn = depth.ravel() < 1.0

    def mirror(wall):
        q = wall[0]["position"].astype(np.float64).copy()
        q[:, 2] *= -1.0                                                  # z -> 2 level - z, level 0
        return _project(camera, q, w, h)

    a = _inside(mirror(above), px, 0)
    assert drawn[a > 1.0].all() and a.max() > 3                         # the mirror image is there
    assert not drawn[a < -1.0].any()                                     # and nothing else
    b = _inside(mirror(below), px, 0)
    assert b.max() > 3 and not drawn[b > -1.0].any()                     # the wall under water: gone
    assert (color.reshape(-1, 4)[~drawn][:, :3] > 0).all()               # sky where no geometry


# -- water optics (WGSL against numpy) ----------------------------------------------------------

def _run_optics(renderer, tmp_path, body: str, count: int) -> np.ndarray:
    from pathlib import Path

    import atoll.passes.ocean as ocean_pkg

    src = Path(ocean_pkg.__file__).parent / "water_optics.wgsl"
    (tmp_path / "water_optics.wgsl").write_text(src.read_text())
    (tmp_path / "k.wgsl").write_text(
        '#include "water_optics.wgsl"\n'
        "@group(0) @binding(0) var<storage, read_write> out: array<vec4f>;\n"
        "@compute @workgroup_size(64) fn main(@builtin(global_invocation_id) id: vec3u) {\n"
        f"    if (id.x >= {count}u) {{ return; }}\n    let i = id.x;\n    let x = f32(i) / {count - 1}.0;\n"
        f"{body}\n}}\n")
    dev = renderer.gpu.device
    module = compile_wgsl(dev, tmp_path / "k.wgsl", label="test")
    pipe = dev.create_compute_pipeline(layout="auto", compute={"module": module, "entry_point": "main"})
    buf = dev.create_buffer(size=count * 16, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC)
    bg = dev.create_bind_group(layout=pipe.get_bind_group_layout(0), entries=[{"binding": 0, "resource": {"buffer": buf}}])
    enc = dev.create_command_encoder()
    cp = enc.begin_compute_pass()
    cp.set_pipeline(pipe)
    cp.set_bind_group(0, bg)
    cp.dispatch_workgroups((count + 63) // 64)
    cp.end()
    dev.queue.submit([enc.finish()])
    return np.frombuffer(dev.queue.read_buffer(buf), np.float32).reshape(count, 4)


def test_fresnel_is_minimal_looking_down_and_rises_to_grazing(renderer, tmp_path):
    out = _run_optics(renderer, tmp_path, "    out[i] = vec4f(water_fresnel(x, 0.9), water_fresnel(x, 0.5), 0.0, 0.0);", 101)
    c = np.linspace(0, 1, 101)
    for col, gloss in ((0, 0.9), (1, 0.5)):
        ref = 0.02 + 0.98 * (1 - c) ** 5 / (40 - 39 * gloss)
        assert np.abs(out[:, col] - ref).max() < 1e-5
    f = out[:, 0]
    assert f[-1] == pytest.approx(0.02, abs=1e-6) and f[0] == pytest.approx(0.02 + 0.98 / 4.9, abs=1e-5)
    assert (np.diff(f) <= 1e-7).all() and f.min() == f[-1]                # falls toward N.V = 1


def test_refraction_channels_coincide_for_a_flat_normal_and_split_for_a_bent_one(renderer, tmp_path):
    body = ("    let m = refraction_uvs(vec2f(0.5, 0.25), vec2f(x * 0.1, -x * 0.05));\n"
            "    out[i] = vec4f(m[0].x, m[1].x, m[2].x, m[0].y - m[2].y);")
    out = _run_optics(renderer, tmp_path, body, 11)
    assert out[0, 0] == out[0, 1] == out[0, 2] == 0.5 and out[0, 3] == 0.0   # flat: one position
    bent = out[1:]
    assert (bent[:, 0] > bent[:, 1]).all() and (bent[:, 1] > bent[:, 2]).all()  # R, G, B spread apart
    off = np.linspace(0, 1, 11)[1:] * 0.1
    assert np.abs(bent[:, 0] - (0.5 + 1.025 * off)).max() < 1e-6 and np.abs(bent[:, 2] - (0.5 + 0.985 * off)).max() < 1e-6


def test_refraction_mask_falls_back_for_nearer_taps(renderer, tmp_path):
    body = ("    let tap = vec2f(0.7, 0.2);\n"
            "    let t = masked_tap(vec2f(0.5, 0.5), tap, x, 0.5);\n"
            "    out[i] = vec4f(t, x, 0.0);")
    out = _run_optics(renderer, tmp_path, body, 11)
    nearer = out[:, 2] < 0.5
    assert (out[nearer, :2] == (0.5, 0.5)).all() and (np.abs(out[~nearer, :2] - (0.7, 0.2)) < 1e-7).all()


def test_refraction_mask_acts_only_on_water_next_to_nearer_things(render):
    """Mask on vs off in a frame: they differ, and only at water pixels within the largest tap
    offset of a pixel nearer than that water (the beach, objects standing in front)."""
    base = {"ocean_waves": {"height": 0.4}, "ocean": {"refraction_bump": 0.3, "density": 0.0}}
    view = dict(eye=(358.56, -137.45, 1.5), look_at=(325.88, -124.92, 1.0), width=160, height=90)
    out = {}
    for m in (1.0, 0.0):
        params = {**base, "ocean": {**base["ocean"], "refraction_mask": m}}
        _, capture = render(params=params, **view)
        out[m] = capture("hdr_color").astype(np.float64)[..., :3]
    d, behind = capture("linear_depth")[..., 0], capture("scene_depth")[..., 0]
    changed = np.abs(out[1.0] - out[0.0]).max(-1) > 1e-3
    assert changed.sum() >= 5 and (d < behind)[changed].all()
    r = (int(0.31 * 160) + 1, int(0.31 * 90) + 1)             # |N.xy| <= 1, x bump 0.3 x 1.025
    for y, x in np.argwhere(changed):
        win = behind[max(0, y - r[1]):y + r[1] + 1, max(0, x - r[0]):x + r[0] + 1]
        assert (win < d[y, x]).any()


# -- caustics -----------------------------------------------------------------------------------

def _caustic_frame(render, **kw):
    frame, capture = render(width=240, height=135, **SHORE, **kw)
    c = capture("caustics").astype(np.float64)[..., :3]
    p = positions(frame, capture("scene_depth")[..., 0])
    t = frame.scene.terrain
    n = t.heights.shape[0]
    i = np.clip(np.round((p[..., 0] - t.origin[0]) / t.spacing).astype(int), 0, n - 1)
    j = np.clip(np.round((p[..., 1] - t.origin[1]) / t.spacing).astype(int), 0, n - 1)
    return frame, c, p, t.normals[j, i].astype(np.float64)


def test_caustics_only_under_water_and_on_sunlit_faces(render):
    frame, c, p, nrm = _caustic_frame(render, time="12:00")
    assert np.isfinite(c).all() and (c >= 0).all()
    lit = c.sum(-1) > 0
    under = p[..., 2] < -0.2
    assert lit[under].mean() > 0.5                                       # they are there
    dry_up = (p[..., 2] > 0.1) & (nrm[..., 2] > 0.35)
    assert dry_up.sum() > 100 and not lit[dry_up].any()                  # none above the water on upward faces
    ch = c[under & lit]
    assert np.abs(ch[:, 0] - ch[:, 2]).max() > 1e-3                      # per-channel refraction


def test_caustics_none_on_faces_turned_from_the_sun(render):
    """The shadow mask left open (disabled: lit everywhere), so only N.L can gate: at 16:00 the
    near sea floor faces the sun and has caustics; at 18:10 the sun is low behind the island, the
    same floor (sloping down toward the camera) faces away from it, and has none."""
    frame, c, p, n = _caustic_frame(render, time="16:00", disable=("shadow_mask",))
    sun = np.asarray(frame.scene.sun.direction())
    facing = ((n @ sun) > 0.1) & (p[..., 2] < -0.3)
    assert facing.sum() > 1000 and (c.sum(-1)[facing] > 0).mean() > 0.9
    frame, c, p, n = _caustic_frame(render, time="18:10", disable=("shadow_mask",))
    sun = np.asarray(frame.scene.sun.direction())
    assert sun[2] > 0                                                    # the sun is still up
    away = ((n @ sun) < -0.1) & (p[..., 2] < -0.2)
    assert np.isfinite(c).all() and (c >= 0).all()
    assert away.sum() > 1000 and not (c.sum(-1)[away] > 0).any()


def test_caustics_draw_only_triangles_that_can_catch_them(render, renderer, monkeypatch):
    """caustics.py lit_triangles: the wet patches' triangles wholly dry and flat (or too high,
    or too deep) are left out of the draw: fewer triangles, the same picture and capture."""
    import atoll.passes.caustics.caustics as caustics_module

    frames = []
    for cut in (True, False):
        if not cut:
            monkeypatch.setattr(caustics_module, "lit_triangles", lambda z, nz, deepest: np.ones(len(z), bool))
            pass_._lit_key = None      # the triangles are kept per terrain: pick them again
        frame, capture = render(width=160, height=90, time="12:00", **SHORE)
        pass_ = next(p for p in renderer.graph.passes if p.name == "caustics")
        tris = next(s.triangles for s in frame.stats if s.name == "caustics")
        frames.append((tris, capture("hdr_color"), capture("caustics")[..., :3]))
    pass_._lit_key = None
    (t_cut, hdr_cut, c_cut), (t_all, hdr_all, c_all) = frames
    assert t_cut < 0.8 * t_all and c_cut.any()
    assert np.array_equal(hdr_cut, hdr_all) and np.array_equal(c_cut, c_all)


def _blur3(a):
    p = np.pad(a, 1, mode="edge")
    return sum(p[i:i + a.shape[0], j:j + a.shape[1]] for i in range(3) for j in range(3)) / 9.0


def test_caustics_are_anchored_to_the_world(render):
    """A sideways camera move leaves the caustics where they are on the sea floor."""
    frame_a, ca, pa, _ = _caustic_frame(render, time="12:00")
    shift = 0.5  # metres sideways: several caustic cells' worth of pixels on the near floor
    eye_b = (SHORE["eye"][0], SHORE["eye"][1] + shift, SHORE["eye"][2])
    look_b = (SHORE["look_at"][0], SHORE["look_at"][1] + shift, SHORE["look_at"][2])
    frame_b, capture = render(width=240, height=135, eye=eye_b, look_at=look_b, time="12:00")
    cb = _blur3(capture("caustics").astype(np.float64)[..., :3].sum(-1))
    ca = _blur3(ca.sum(-1))
    h, w = cb.shape
    # Floor within 25 m, where the cells span several pixels: a 3x3 blur on both sides keeps
    # nearest-pixel resampling of the sharp pattern from hiding the match.
    near = np.linalg.norm(pa - np.asarray(frame_a.camera.eye), axis=-1) < 25.0
    sel = (pa[..., 2] < -0.3) & (ca > 0) & near
    uv = _project(frame_b.camera, pa[sel], w, h)
    x, y = np.floor(uv[:, 0]).astype(int), np.floor(uv[:, 1]).astype(int)
    ok = (x >= 0) & (x < w) & (y >= 0) & (y < h)
    a = ca[sel][ok]
    r_world = np.corrcoef(a, cb[y[ok], x[ok]])[0, 1]       # the same world point in view B
    r_pixel = np.corrcoef(a, cb[sel][ok])[0, 1]            # the same screen pixel in view B
    assert ok.sum() > 1000 and r_world > 0.6 and r_world > r_pixel + 0.3
