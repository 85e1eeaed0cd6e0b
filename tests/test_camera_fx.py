"""Camera effects (motion blur, depth of field, chroma shift, radial blur, wet screen), snow and
the HUD, each run alone on crafted inputs (api.run_passes) and compared with what the technique
promises (crysis-techniques.md sections 22-24, 26, 27) and with numpy versions of its maths."""

from __future__ import annotations

from dataclasses import replace
from importlib import import_module

import numpy as np
import pytest

from atoll.api import Settings, run_passes
from atoll.gpu.wgsl import compile_wgsl
from atoll.scene.camera import Camera
from conftest import view_vectors

W, H = 160, 90


def _camera(w=W, h=H, eye=(0.0, 0.0, 10.0)) -> Camera:
    return Camera(eye=eye, target=(eye[0], eye[1] + 100.0, eye[2]), aspect=w / h)


def _hdr(rng, h=H, w=W, red=True) -> np.ndarray:
    c = rng.uniform(0.1, 2.0, (h, w, 3))
    if not red:
        c[..., 0] = 0.0
    return np.concatenate([c, np.ones((h, w, 1))], -1).astype(np.float16)


def _run(renderer, package, cls, inputs, settings=None, camera=None, **pass_kw):
    p = getattr(import_module(f"atoll.passes.{package}.{package}"), cls)(**pass_kw)
    return run_passes(renderer, [p], inputs, settings or Settings(), camera=camera)


# -- motion blur ---------------------------------------------------------------------------------

def _mb_inputs(rng, depth, hdr=None, weapon=None):
    d = {"hdr_color": (hdr if hdr is not None else _hdr(rng), "rgba16float"), "linear_depth": (depth, "r32float")}
    if weapon is not None:
        d["weapon_mask"] = (weapon, "r8unorm")
    return d


def _mb_settings(**kw):
    return Settings(params={"motion_blur": {"max_pixels": 4000.0}}, **kw)


def test_motion_blur_still_camera_is_identity(renderer):
    rng = np.random.default_rng(1)
    hdr = _hdr(rng)
    depth = rng.uniform(0.001, 1.0, (H, W)).astype(np.float32)
    cam = _camera()
    g = _run(renderer, "motion_blur", "MotionBlurPass", _mb_inputs(rng, depth, hdr),
             _mb_settings(camera_from=cam.eye), cam)  # the previous camera is this one
    assert np.array_equal(g.capture("hdr_color"), hdr)
    assert np.abs(g.capture("motion_vectors")).max() < 0.05
    # a single frame with no previous camera is left alone too
    g = _run(renderer, "motion_blur", "MotionBlurPass", _mb_inputs(rng, depth, hdr), Settings(), cam)
    assert np.array_equal(g.capture("hdr_color"), hdr)


def test_motion_blur_translation_parallax_inverse_to_depth(renderer):
    """Sideways translation: each pixel's motion is last frame's projection of P = cam + V d
    (numpy), so |v| ~ 1 / depth, and the near half of the screen blurs more than the far half."""
    rng = np.random.default_rng(2)
    cam = _camera()
    depth = np.empty((H, W), np.float32)
    depth[:, : W // 2] = np.linspace(0.0005, 0.002, W // 2)[None]   # 4 .. 16 m
    depth[:, W // 2:] = 0.005                                        # 40 m
    hdr = _hdr(rng)
    velocity, dt = (30.0, 0.0, 0.0), 1.0 / 30.0
    s = _mb_settings(camera_velocity=velocity)
    g = _run(renderer, "motion_blur", "MotionBlurPass", _mb_inputs(rng, depth, hdr), s, cam)
    mv = g.capture("motion_vectors").astype(np.float64)
    # numpy: reproject with the previous camera (eye - v dt, same orientation)
    prev = replace(cam, eye=(cam.eye[0] - velocity[0] * dt, cam.eye[1], cam.eye[2]),
                   target=(cam.target[0] - velocity[0] * dt, cam.target[1], cam.target[2]))
    P = np.asarray(cam.eye) + view_vectors(cam, W, H) * depth[..., None]
    clip = np.concatenate([P, np.ones((H, W, 1))], -1) @ prev.view_proj().T
    uv_prev = np.stack([0.5 + 0.5 * clip[..., 0] / clip[..., 3], 0.5 - 0.5 * clip[..., 1] / clip[..., 3]], -1)
    uv = np.stack(np.meshgrid((np.arange(W) + 0.5) / W, (np.arange(H) + 0.5) / H), -1)
    expected = (uv_prev - uv) * [W, H] * 0.5  # shutter 0.5
    assert np.abs(mv - expected).max() < 0.02 * np.abs(expected).max() + 0.01
    # parallax: |v| * depth is the same everywhere (inverse proportion), and near blurs more
    k = np.abs(mv[..., 0]) * depth
    assert k.std() / k.mean() < 0.01
    assert np.abs(mv[:, 5, 0]).mean() > 3.5 * np.abs(mv[:, -5, 0]).mean()
    out = g.capture("hdr_color").astype(np.float64)
    change = np.abs(out - hdr)[..., :3].mean(axis=(0, 2))
    assert change[10:W // 2 - 10].mean() > 2 * change[W // 2 + 10:-10].mean() > 0


def test_motion_blur_clamps_the_velocity(renderer):
    rng = np.random.default_rng(4)
    depth = np.full((H, W), 0.0002, np.float32)
    s = Settings(camera_velocity=(30.0, 0.0, 0.0), params={"motion_blur": {"max_pixels": 80.0}})
    g = _run(renderer, "motion_blur", "MotionBlurPass", _mb_inputs(rng, depth), s, _camera())
    length = np.linalg.norm(g.capture("motion_vectors").astype(np.float64), axis=-1)
    assert length.max() <= 80.0 * W / 1280 * 1.01 and length.min() > 80.0 * W / 1280 * 0.99


def test_motion_blur_weapon_stays_sharp_and_does_not_bleed(renderer):
    """A crafted weapon (mask = 1, pure red) over a red-free scene, camera panning: weapon pixels
    keep their colour exactly and no background pixel picks up red; without the mask red leaks."""
    rng = np.random.default_rng(5)
    hdr = _hdr(rng, red=False)
    weapon = np.zeros((H, W), np.uint8)
    weapon[50:, 100:140] = 255
    hdr[weapon > 0] = (4.0, 0.0, 0.0, 1.0)
    depth = np.full((H, W), 0.002, np.float32)
    depth[weapon > 0] = 0.0001
    cam = _camera()
    s = _mb_settings(camera_from=(cam.eye[0] - 3.0, cam.eye[1], cam.eye[2]))  # a pan around the target
    g = _run(renderer, "motion_blur", "MotionBlurPass", _mb_inputs(rng, depth, hdr, weapon), s, cam)
    out = g.capture("hdr_color")
    assert np.array_equal(out[weapon > 0], hdr[weapon > 0])
    assert out[weapon == 0][:, 0].max() == 0.0
    assert np.abs(out[weapon == 0] - hdr[weapon == 0]).mean() > 0.05  # the scenery did blur
    # the control: the same frame with no weapon mask smears red into the background
    g = _run(renderer, "motion_blur", "MotionBlurPass", _mb_inputs(rng, depth, hdr), s, cam)
    assert g.capture("hdr_color")[weapon == 0][:, 0].max() > 0.1


def test_sequence_blurs_from_the_last_camera(renderer):
    """Consecutive frames of a sequence (dt set) blur against the previous frame's camera; a
    single render does not, even right after another one."""
    kw = dict(width=160, height=90, camera="overview")
    renderer.render(Settings(**kw))
    renderer.render(Settings(**kw))
    assert np.abs(renderer.capture("motion_vectors")).max() == 0.0
    renderer.render(Settings(**kw, eye=(600.0, 240.0, 290.0), look_at=(0.0, 0.0, 10.0), dt=1 / 30))
    renderer.render(Settings(**kw, eye=(590.0, 262.0, 290.0), look_at=(0.0, 0.0, 10.0), dt=1 / 30))
    assert np.abs(renderer.capture("motion_vectors")).max() > 1.0


# -- depth of field ------------------------------------------------------------------------------

FOCUS = 50.0


def _dof(renderer, hdr, depth_m, **params):
    s = Settings(params={"dof": {"amount": 1.0, "focus": FOCUS, **params}})
    inputs = {"hdr_color": (hdr, "rgba16float"), "linear_depth": ((depth_m / 8000.0).astype(np.float32), "r32float"),
              "adapted_luminance": (np.broadcast_to(np.array([0.2, 1.0, 0.0, 0.0], np.float32), hdr.shape), "rgba32float")}
    return _run(renderer, "dof", "DofPass", inputs, s, _camera(hdr.shape[1], hdr.shape[0]))


def _dof_depth():
    """Depth by column: 5 m -> 50 m (near side), a 40-column band at the focus, 50 -> 400 m."""
    z = np.concatenate([np.linspace(5.0, 49.0, 60), np.full(40, FOCUS), np.linspace(51.0, 400.0, 60)])
    return np.broadcast_to(z, (H, W)).copy()


def test_dof_focus_sharp_blur_monotonic_away(renderer):
    rng = np.random.default_rng(6)
    hdr = _hdr(rng)
    z = _dof_depth()
    g = _dof(renderer, hdr, z)
    out, coc = g.capture("hdr_color"), g.capture("dof_coc")[..., 0].astype(np.float64)
    band = slice(72, 88)  # the band's middle, beyond the near field's spread
    assert np.array_equal(out[:, band], hdr[:, band])
    assert coc[:, band].max() == 0.0
    row = coc[H // 2]
    assert np.all(np.diff(row[:60]) <= 1e-3)        # grows toward the near end
    assert np.all(np.diff(row[100:]) >= -1e-3)      # and toward the far end
    assert row[0] > 0.9 and row[-1] > 0.9
    p = g.ctx.inputs.params["dof"]
    far = np.clip((z[H // 2, 100:] - FOCUS) / (FOCUS * p["far_ratio"]), 0, 1)
    assert np.abs(row[100:] - far).max() < 2e-3       # numpy's far factor (float16 storage)
    near = np.clip((FOCUS - z[H // 2, :60]) / (FOCUS * p["near_ratio"]), 0, 1)
    assert np.all(row[:60] >= near - 2e-3)            # near field: at least its own factor
    change = np.abs(out.astype(np.float64) - hdr)[..., :3].mean(axis=(0, 2))
    assert change[0] > 0.1 and change[-1] > 0.1


def test_dof_near_field_blurs_over_focused_edges(renderer):
    """A foreground edge does not stay sharp: in-focus pixels right beside near ones blur."""
    rng = np.random.default_rng(7)
    z = np.full((H, W), FOCUS)
    z[:, :80] = 5.0
    g = _dof(renderer, _hdr(rng), z)
    coc = g.capture("dof_coc")[H // 2, :, 0].astype(np.float64)
    assert coc[82] > 0.3 and coc[120] == 0.0


def test_dof_uniform_image_invariant(renderer):
    rng = np.random.default_rng(8)
    hdr = np.broadcast_to(np.array([0.7, 1.3, 0.4, 1.0], np.float16), (H, W, 4)).copy()
    z = rng.uniform(1.0, 3000.0, (H, W))
    out = _dof(renderer, hdr, z).capture("hdr_color").astype(np.float64)
    assert np.abs(out - hdr).max() < 2e-3


def test_dof_auto_focus_on_the_centre(renderer):
    rng = np.random.default_rng(9)
    z = np.full((H, W), 300.0)
    z[30:60, 60:100] = 20.0   # the centre looks at something 20 m away
    g = _dof(renderer, _hdr(rng), z, focus=0.0)
    coc = g.capture("dof_coc")[..., 0]
    assert coc[45, 80] == 0.0 and coc[5, 5] > 0.9


# -- chroma shift, radial blur, wet screen -------------------------------------------------------

ODD = (91, 161)  # odd sizes: one pixel's centre is the screen's centre


def _bilinear(img, x, y):
    """Clamp-to-edge bilinear lookup at pixel-space positions (texel centres at +0.5)."""
    h, w = img.shape
    x, y = np.clip(x - 0.5, 0, w - 1), np.clip(y - 0.5, 0, h - 1)
    x0, y0 = np.minimum(np.floor(x).astype(int), w - 2), np.minimum(np.floor(y).astype(int), h - 2)
    fx, fy = x - x0, y - y0
    return (img[y0, x0] * (1 - fx) * (1 - fy) + img[y0, x0 + 1] * fx * (1 - fy)
            + img[y0 + 1, x0] * (1 - fx) * fy + img[y0 + 1, x0 + 1] * fx * fy)


@pytest.mark.parametrize("package,cls", [("chroma_shift", "ChromaShiftPass"), ("radial_blur", "RadialBlurPass"),
                                         ("wet_screen", "WetScreenPass")])
def test_screen_effects_identity_at_zero_and_change_above(renderer, package, cls):
    rng = np.random.default_rng(10)
    hdr = _hdr(rng, *ODD)
    out = _run(renderer, package, cls, {"hdr_color": (hdr, "rgba16float")}).capture("hdr_color")
    assert np.array_equal(out, hdr)
    s = Settings(params={package: {"amount": 1.0 if package != "chroma_shift" else 4.0}})
    out = _run(renderer, package, cls, {"hdr_color": (hdr, "rgba16float")}, s).capture("hdr_color")
    assert np.abs(out.astype(np.float64) - hdr).mean() > 0.02


def test_chroma_shift_matches_numpy_and_keeps_the_centre(renderer):
    rng = np.random.default_rng(11)
    h, w = ODD
    hdr = _hdr(rng, h, w)
    s_px = 5.0
    out = _run(renderer, "chroma_shift", "ChromaShiftPass", {"hdr_color": (hdr, "rgba16float")},
               Settings(params={"chroma_shift": {"amount": s_px}})).capture("hdr_color").astype(np.float64)
    assert np.array_equal(out[h // 2, w // 2], hdr[h // 2, w // 2].astype(np.float64))
    y, x = np.mgrid[0:h, 0:w] + 0.5
    k = 2 * s_px / w
    src = hdr.astype(np.float64)
    red = _bilinear(src[..., 0], (x - w / 2) * (1 + k) + w / 2, (y - h / 2) * (1 + k) + h / 2)
    blue = _bilinear(src[..., 2], (x - w / 2) * (1 - k) + w / 2, (y - h / 2) * (1 - k) + h / 2)
    assert np.abs(out[..., 0] - red).max() < 0.02
    assert np.abs(out[..., 2] - blue).max() < 0.02
    assert np.array_equal(out[..., 1], src[..., 1])
    # the fringes widen toward the edges: red moves by (1 + k) about the centre
    fringe = np.abs(out[..., 0] - src[..., 0])
    assert fringe[:, :10].mean() > fringe[:, w // 2 - 5: w // 2 + 6].mean()


def test_radial_blur_centre_still_blur_grows_outward(renderer):
    rng = np.random.default_rng(12)
    h, w = ODD
    hdr = _hdr(rng, h, w)
    out = _run(renderer, "radial_blur", "RadialBlurPass", {"hdr_color": (hdr, "rgba16float")},
               Settings(params={"radial_blur": {"amount": 1.0}})).capture("hdr_color").astype(np.float64)
    assert np.array_equal(out[h // 2, w // 2], hdr[h // 2, w // 2].astype(np.float64))
    y, x = np.mgrid[0:h, 0:w]
    r = np.hypot((x - w // 2) / h, (y - h // 2) / h)
    change = np.abs(out - hdr)[..., :3].mean(-1)
    rings = [change[(r >= a) & (r < a + 0.15)].mean() for a in (0.02, 0.2, 0.4)]
    assert rings[0] < rings[1] < rings[2]


def test_wet_screen_fades_out(renderer):
    from atoll.passes.wet_screen.wet_screen import faded

    assert faded(1.0, 0.0, 4.0) == 1.0 and faded(1.0, 4.0, 4.0) == 0.0
    assert faded(1.0, 1.0, 4.0) > faded(1.0, 2.0, 4.0) > faded(1.0, 3.0, 4.0) > 0
    rng = np.random.default_rng(13)
    hdr = _hdr(rng, *ODD)
    changes = []
    for since in (0.0, 2.0, 4.0):
        s = Settings(params={"wet_screen": {"amount": 1.0, "since": since}})
        out = _run(renderer, "wet_screen", "WetScreenPass", {"hdr_color": (hdr, "rgba16float")}, s).capture("hdr_color")
        changes.append(np.abs(out.astype(np.float64) - hdr).mean())
    assert changes[0] > changes[1] > changes[2] == 0.0


# -- snow ----------------------------------------------------------------------------------------

SNOW_PROBE = """
#include "snow.wgsl"
struct Probe { n: vec4f, p: vec4f }   // p.w: the amount
@group(0) @binding(1) var<storage, read> probes: array<Probe>;
@group(0) @binding(2) var<storage, read_write> cover: array<f32>;
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3u) {
    if (id.x >= arrayLength(&probes)) { return; }
    let q = probes[id.x];
    cover[id.x] = snow_coverage(q.n.xyz, q.p.xyz, q.p.w);
}
"""


def _snow(renderer, tmp_path, normals, positions, amounts) -> np.ndarray:
    import wgpu

    dev = renderer.gpu.device
    path = tmp_path / "snow_probe.wgsl"
    path.write_text(SNOW_PROBE)
    data = np.zeros((len(normals), 8), np.float32)
    data[:, :3], data[:, 4:7], data[:, 7] = normals, positions, amounts
    pipe = dev.create_compute_pipeline(layout="auto", compute={"module": compile_wgsl(dev, path, label="snow"),
                                                               "entry_point": "main"})
    src = dev.create_buffer_with_data(data=data.tobytes(), usage=wgpu.BufferUsage.STORAGE)
    dst = dev.create_buffer(size=4 * len(data), usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC)
    bind = dev.create_bind_group(layout=pipe.get_bind_group_layout(0), entries=[
        {"binding": 1, "resource": {"buffer": src}}, {"binding": 2, "resource": {"buffer": dst}}])
    enc = dev.create_command_encoder()
    cp = enc.begin_compute_pass()
    cp.set_pipeline(pipe)
    cp.set_bind_group(0, bind)
    cp.dispatch_workgroups((len(data) + 63) // 64)
    cp.end()
    dev.queue.submit([enc.finish()])
    return np.frombuffer(dev.queue.read_buffer(dst), np.float32).copy()


def test_snow_coverage_by_normal_and_amount(renderer, tmp_path):
    """The shared snow function: full on up-facing surfaces, none on vertical or down-facing
    ones, growing with the amount, within the bounds the noise allows (numpy)."""
    rng = np.random.default_rng(14)
    m = 400
    pos = np.column_stack([rng.uniform(-500, 500, (m, 2)), rng.uniform(2, 300, m)])
    up, side = np.tile([0, 0, 1.0], (m, 1)), np.column_stack([np.cos(pos[:, 0]), np.sin(pos[:, 0]), np.zeros(m)])
    down = np.tile([0, 0, -1.0], (m, 1))
    for amount in (0.5, 2.0, 10.0):
        assert np.all(_snow(renderer, tmp_path, up, pos, np.full(m, amount)) == 1.0)
        assert np.all(_snow(renderer, tmp_path, side, pos, np.full(m, amount)) == 0.0)
        assert np.all(_snow(renderer, tmp_path, down, pos, np.full(m, amount)) == 0.0)
    assert np.all(_snow(renderer, tmp_path, up, pos, np.zeros(m)) == 0.0)
    # tilted normals: coverage grows with the amount, between the noise's extremes
    nz = rng.uniform(0.5, 1.0, m)
    tilted = np.column_stack([np.sqrt(1 - nz ** 2), np.zeros(m), nz])
    amounts = (0.5, 1.0, 2.0, 4.0, 8.0)
    cover = np.stack([_snow(renderer, tmp_path, tilted, pos, np.full(m, a)) for a in amounts])
    assert np.all(np.diff(cover, axis=0) >= -1e-6) and cover[-1].mean() > cover[0].mean() + 0.3
    for a, c in zip(amounts, cover):
        top = nz ** (10.0 / a)
        assert np.all(c >= np.clip((top - 0.35) * 10, 0, 1) - 1e-4)
        assert np.all(c <= np.clip((top - 0.05) * 10, 0, 1) + 1e-4)
    # none on the sea floor
    wet = pos.copy()
    wet[:, 2] = -3.0
    assert np.all(_snow(renderer, tmp_path, up, wet, np.full(m, 10.0)) == 0.0)


def test_snow_whitens_the_island(render):
    # the eye adaptation held (luminance off): the white island lowers the exposure by 7 %, which
    # darkens the sea around it in 5 % of the changed pixels, not what the snow does
    frame, _ = render(camera="overview", disable=("luminance",))
    snowy, _ = render(camera="overview", snow=8.0, disable=("luminance",))
    a, b = frame.image[..., :3].astype(float), snowy.image[..., :3].astype(float)
    changed = np.abs(b - a).max(-1) > 8
    assert changed.mean() > 0.05                                 # the island turned white...
    assert (b[changed].mean(-1) > a[changed].mean(-1)).mean() > 0.95  # ...brighter where it changed


# -- UI ------------------------------------------------------------------------------------------

TEXT = "Atoll 42: Wq,j!"


def _ui(renderer, batch=0):
    from atoll.passes.ui.hud import text_quads

    black = np.zeros((H, W, 4), np.uint8)
    black[..., 3] = 255
    layout = lambda atlas, w, h, ctx: text_quads(atlas, TEXT, 7.4, 40, (1.0, 1.0, 1.0, 1.0))  # noqa: E731
    s = Settings(params={"ui": {"batch": batch}})
    return _run(renderer, "ui", "UiPass", {"ldr_color": (black, "rgba8unorm")}, s, _camera(), layout=layout)


def test_ui_glyphs_land_where_the_atlas_metrics_put_them(renderer):
    """One string drawn white on black against a numpy rendering from the atlas metrics alone:
    the pen starts at 7.4 px, moves by each advance; each glyph's box sits at round(pen) + left,
    baseline + top. Pixel-exact (coverage within rounding)."""
    g = _ui(renderer)
    p = next(q for q in g.passes if q.name == "ui")
    atlas = p.atlas
    ref = np.zeros((H, W), np.int32)
    pen = 7.4
    glyphs = 0
    for ch in TEXT:
        gl = atlas.glyphs[ch]
        if gl.w and gl.h:
            x, y = int(round(pen)) + gl.left, 40 + gl.top
            ref[y:y + gl.h, x:x + gl.w] = np.maximum(ref[y:y + gl.h, x:x + gl.w],
                                                     atlas.pixels[gl.v:gl.v + gl.h, gl.u:gl.u + gl.w])
            glyphs += 1
        pen += gl.advance
    out = g.capture("ldr_color")[..., 0].astype(np.int32)
    assert ref.max() > 200 and (ref > 0).sum() > 100
    assert np.array_equal(out > 0, ref > 0)
    assert np.abs(out - ref).max() <= 1
    draws = next(s for s in g.stats if s.name == "ui").draws
    assert draws == glyphs                       # letter by letter
    g1 = _ui(renderer, batch=1)
    assert next(s for s in g1.stats if s.name == "ui").draws == 1
    assert np.array_equal(g1.capture("ldr_color"), g.capture("ldr_color"))


def test_hud_and_timings_draw_over_the_frame(render):
    plain, _ = render(camera="beach")
    hud, _ = render(camera="beach", params={"ui": {"hud": 1, "timings": 1}})
    diff = np.abs(hud.image.astype(int) - plain.image.astype(int)).max(-1) > 0
    assert 0.01 < diff.mean() < 0.5                    # drawn over part of the image only
    assert diff[:20].any() and diff[-20:].any()        # the compass at the top, bars at the bottom
    assert next(s for s in hud.stats if s.name == "ui").draws > 50


def test_wet_screen_starts_when_the_camera_leaves_the_water(renderer):
    """In a sequence, rising through the water level starts the drops, which then fade out."""
    from atoll.api import Settings

    base = dict(width=160, height=96, look_at=(0.0, 0.0, 5.0), dt=1 / 30)
    renderer.render(Settings(eye=(420.0, 0.0, -1.0), seconds=0.0, **base))         # under water
    renderer.render(Settings(eye=(420.0, 0.0, 1.5), seconds=1 / 30, **base))       # out
    pass_ = next(p for p in renderer.graph.passes if p.name == "wet_screen")
    assert pass_.effective > 0.9
    renderer.render(Settings(eye=(420.0, 0.0, 1.5), seconds=2.0, **base))
    mid = pass_.effective
    renderer.render(Settings(eye=(420.0, 0.0, 1.5), seconds=10.0, **base))
    assert 0.0 < mid < 0.9 and pass_.effective == 0.0
    renderer.render(Settings(eye=(420.0, 0.0, 1.5), **{**base, "dt": None}))       # a single render
    assert pass_.effective == 0.0
