"""The HDR chain (issue [hdr-post]): shared WGSL against numpy, then bloom, luminance and eye
adaptation, the tone-map resolve and the sun shafts, each on crafted inputs, then the frame."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
import wgpu

from atoll.api import Settings, run_passes
from atoll.errors import UsageError
from atoll.passes.bloom.bloom import BloomPass
from atoll.passes.luminance.luminance import LuminancePass
from atoll.passes.sun_shafts.sun_shafts import SunShaftsPass
from atoll.passes.tonemap.tonemap import TonemapPass
from atoll.gpu.wgsl import compile_wgsl
from atoll.scene.camera import Camera
from atoll.scene.scene import build_scene
from hdr_reference import LUMA, auto_exposure, bilinear_up, filmic, grade, resolve, scene_key, soft_light, srgb

N = 4096  # values per WGSL kernel run


def run_kernel(renderer, tmp_path, include: str, inputs: np.ndarray, body: str) -> np.ndarray:
    """Evaluate `body` (WGSL giving `r: vec4f` from `v: vec4f`) on the GPU for each row of inputs."""
    (tmp_path / "k.wgsl").write_text(
        f'#include "{include}"\n'
        "@group(0) @binding(0) var<storage, read> inp: array<vec4f>;\n"
        "@group(0) @binding(1) var<storage, read_write> out: array<vec4f>;\n"
        "@compute @workgroup_size(64) fn main(@builtin(global_invocation_id) id: vec3u) {\n"
        "    if (id.x >= arrayLength(&inp)) { return; }\n"
        f"    let v = inp[id.x];\n    var r = vec4f(0.0);\n    {body}\n    out[id.x] = r;\n}}\n")
    dev = renderer.gpu.device
    pipe = dev.create_compute_pipeline(layout="auto", compute={
        "module": compile_wgsl(dev, tmp_path / "k.wgsl", label="test"), "entry_point": "main"})
    data = np.ascontiguousarray(inputs, np.float32)
    src = dev.create_buffer_with_data(data=data.tobytes(), usage=wgpu.BufferUsage.STORAGE)
    dst = dev.create_buffer(size=data.nbytes, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC)
    bg = dev.create_bind_group(layout=pipe.get_bind_group_layout(0), entries=[
        {"binding": 0, "resource": {"buffer": src}}, {"binding": 1, "resource": {"buffer": dst}}])
    enc = dev.create_command_encoder()
    cp = enc.begin_compute_pass()
    cp.set_pipeline(pipe)
    cp.set_bind_group(0, bg)
    cp.dispatch_workgroups((len(data) + 63) // 64)
    cp.end()
    dev.queue.submit([enc.finish()])
    return np.frombuffer(dev.queue.read_buffer(dst), np.float32).reshape(-1, 4).astype(np.float64)


# -- shared WGSL ------------------------------------------------------------------------------

def test_soft_light_properties_and_numpy(renderer, tmp_path):
    a, b = np.meshgrid(np.linspace(0, 1, 64), np.linspace(0, 1, 64), indexing="ij")  # a along axis 0
    inp = np.stack([a.ravel(), b.ravel(), np.zeros(N), np.zeros(N)], 1)
    f = run_kernel(renderer, tmp_path, "soft_light.wgsl", inp,
                   "r = vec4f(soft_light(vec3f(v.x), vec3f(v.y)), 0.0);")[:, 0].reshape(64, 64)
    assert np.abs(f - soft_light(a, b)).max() < 1e-6
    g = run_kernel(renderer, tmp_path, "soft_light.wgsl", np.stack([np.linspace(0, 1, N), np.full(N, 0.5),
                                                                     np.zeros(N), np.zeros(N)], 1),
                   "r = vec4f(soft_light(vec3f(v.x), vec3f(v.y)), 0.0);")[:, 0]
    assert np.abs(g - np.linspace(0, 1, N)).max() < 1e-6        # b = 0.5 is the identity
    assert np.abs(f[0]).max() < 1e-7 and np.abs(f[-1] - 1).max() < 1e-6  # f(0, b) = 0, f(1, b) = 1
    assert (np.diff(f, axis=0) >= -1e-7).all()                   # monotonic in a for every b
    assert (f[32, 40:] > a[32, 0]).all() and (f[32, :20] < a[32, 0]).all()  # b > .5 brightens, < .5 darkens


def test_filmic_curve_monotonic_in_unit_range_and_numpy(renderer, tmp_path):
    x = np.concatenate([[0.0], np.logspace(-4, 3, N - 1)])
    white = 11.2
    out = run_kernel(renderer, tmp_path, "tonemap_curves.wgsl", np.stack([x, x, x, np.full(N, white)], 1),
                     "r = vec4f(filmic(v.xyz, v.w), 0.0);")[:, 0]
    ref = filmic(x, white)
    assert np.abs(out - ref).max() < 2e-6
    assert out.min() >= 0.0 and out.max() <= 1.0 and out[0] < 1e-6  # black stays black (f32 rounding)
    assert (np.diff(out) >= 0).all() and (np.diff(ref[x < white]) > 0).all()  # strictly rising below white
    assert out[x >= white].min() == 1.0


def test_scene_key_and_exposure_match_numpy_and_fall_with_luminance(renderer, tmp_path):
    lum = np.logspace(-3, 3, N)
    out = run_kernel(renderer, tmp_path, "exposure.wgsl", np.stack([lum, np.zeros(N), np.zeros(N), np.zeros(N)], 1),
                     "r = vec4f(scene_key(v.x), auto_exposure(v.x, 0.0, 1e9), auto_exposure(v.x, 0.05, 8.0), 0.0);")
    assert np.allclose(out[:, 0], scene_key(lum), rtol=1e-5, atol=1e-6)
    assert np.allclose(out[:, 1], auto_exposure(lum, 0.0, 1e9), rtol=1e-5)
    assert np.allclose(out[:, 2], auto_exposure(lum, 0.05, 8.0), rtol=1e-5)
    assert (np.diff(out[:, 1]) < 0).all()        # exposure falls as the average luminance rises
    assert (np.diff(out[:, 0]) > 0).all()        # while the key (the target grey) rises
    specials = np.array([[np.nan, 0, 0, 0], [np.inf, 0, 0, 0], [-np.inf, 0, 0, 0], [1.5, 0, 0, 0], [0.0, 0, 0, 0]])
    fin = run_kernel(renderer, tmp_path, "exposure.wgsl", specials, "r = vec4f(select(0.0, 1.0, is_finite(v.x)));")
    assert fin[:, 0].tolist() == [0, 0, 0, 1, 1]


# -- bloom ------------------------------------------------------------------------------------

def _rgba(rgb: np.ndarray, dtype=np.float16) -> np.ndarray:
    return np.concatenate([rgb, np.ones(rgb.shape[:2] + (1,))], -1).astype(dtype)


def _adapted(h: int, w: int, exposure: float = 1.0) -> tuple[np.ndarray, str]:
    """A crafted adapted_luminance (read at texel 0 only): exposure in G."""
    return np.broadcast_to(np.array([0.2, exposure, 0.2, 0.2], np.float32), (h, w, 4)).copy(), "rgba32float"


def _bloom(renderer, hdr_rgb, exposure=1.0, **params):
    h, w = hdr_rgb.shape[:2]
    s = Settings(params={"bloom": params} if params else {})
    return run_passes(renderer, [BloomPass()],
                      {"hdr_color": (_rgba(hdr_rgb), "rgba16float"), "adapted_luminance": _adapted(h, w, exposure)}, s)


def test_blur_weights_sum_to_one():
    from atoll.passes.bloom.bloom import gaussian_weights as weights
    for sigma in (0.5, 1.0, 2.0, 3.7, 8.0, 20.0):
        w = weights(sigma).astype(np.float64)
        assert abs(w.sum() - 1) < 1e-6 and np.allclose(w, w[::-1]) and w.argmax() == len(w) // 2
        assert (np.diff(w[len(w) // 2:]) < 0).all()


def test_bloom_of_constant_bright_image_is_its_bright_part(renderer):
    """Weights summing to 1 on the GPU too (edges clamped): a constant image blooms constant."""
    c = np.array([3.0, 2.0, 1.0])
    g = _bloom(renderer, np.broadcast_to(c, (90, 160, 3)), exposure=0.8)
    bloom = g.capture("bloom")[..., :3].astype(np.float64)
    x = c * 0.8
    y = x @ LUMA
    ref = x * (y - g.ctx.inputs.params["bloom"]["threshold"]) / y
    assert np.abs(bloom - ref).max() < 2e-3 * ref.max()


def test_bloom_below_threshold_is_zero(renderer):
    rng = np.random.default_rng(5)
    rgb = rng.uniform(0, 1, (90, 160, 3))
    rgb *= (0.99 / np.maximum(rgb @ LUMA, 0.99))[..., None]       # every pixel's luminance < 1
    g = _bloom(renderer, rgb)
    assert g.ctx.inputs.params["bloom"]["threshold"] >= 0.99
    assert np.abs(g.capture("bloom")[..., :3]).max() == 0.0
    hot = rgb.copy()
    hot[40:44, 80:84] = 5.0                                        # one patch above it does bloom
    assert _bloom(renderer, hot).capture("bloom")[..., 0].max() > 0.01


def test_one_bright_texel_makes_a_symmetric_monotonic_halo(renderer):
    """One bright texel of the 1/8 grid (an 8x8 block of the scene, on that grid so that the 1/4
    and 1/8 levels share its centre) spreads into a halo that is mirror-symmetric in x and y,
    the same along both axes, falling off monotonically, and much wider than the spot."""
    h, w = 512, 768
    rgb = np.zeros((h, w, 3))
    rgb[256:264, 384:392] = 20.0
    bloom = _bloom(renderer, rgb).capture("bloom")[..., 0].astype(np.float64)   # 1/4 size: 128 x 192
    cy, cx = 64, 96                        # the spot covers quarter texels 64..65 x 96..97
    peak = bloom[cy, cx]
    assert bloom.argmax() in [np.ravel_multi_index(p, bloom.shape) for p in [(64, 96), (64, 97), (65, 96), (65, 97)]]
    k = np.arange(0, 44)
    right, left = bloom[cy, cx + 1 + k], bloom[cy, cx - k]
    down, up = bloom[cy + 1 + k, cx], bloom[cy - k, cx]
    tol = 2e-3 * peak                      # rgba16float storage
    assert np.abs(right - left).max() < tol and np.abs(down - up).max() < tol
    assert np.abs(right - down).max() < tol                       # the same along x and y
    diag = bloom[cy + 1 + k[:40], cx + 1 + k[:40]]
    for ray in (right, down, diag):
        assert (np.diff(ray) <= 1e-3 * peak).all()                # monotonic falloff (f16 steps)
    assert right[20] > 0.01 * peak and right[20] < 0.5 * peak    # a wide halo: 80 scene pixels away


def test_a_moving_highlight_does_not_flicker(renderer):
    """The bright pass boxes every scene pixel (no point sampling): a one-pixel highlight moving
    pixel by pixel across a whole 4x4 block keeps the bloom's total energy (no pulsing)."""
    totals = []
    for x in range(96, 101):
        rgb = np.zeros((128, 256, 3))
        rgb[61, x] = 40.0
        totals.append(float(_bloom(renderer, rgb).capture("bloom")[..., 0].astype(np.float64).sum()))
    assert max(totals) - min(totals) < 0.01 * np.mean(totals) and min(totals) > 0


# -- luminance and eye adaptation -------------------------------------------------------------

def _lum_graph(renderer, hdr_rgb, dt=None, **params):
    s = Settings(dt=dt, params={"luminance": params} if params else {})
    return run_passes(renderer, [LuminancePass()], {"hdr_color": (_rgba(hdr_rgb), "rgba16float")}, s)


def _gray(h, w, y):
    return np.broadcast_to(np.full(3, y), (h, w, 3)).copy()      # luminance y (the weights sum to 1)


@pytest.mark.parametrize("y", [1e-3, 0.18, 5.0, 300.0])
def test_constant_image_average_is_its_luminance(renderer, y):
    g = _lum_graph(renderer, _gray(97, 150, y))                   # a size no power of 2 divides
    y16 = float(np.float16(y)) * LUMA.sum()
    avg = float(g.capture("avg_luminance")[0, 0, 0])
    assert abs(avg - (y16 + 1e-6)) < 2e-5 * y16
    adapted = g.capture("adapted_luminance")[0, 0]
    assert abs(adapted[0] - avg) < 1e-6 * avg                    # a single render starts converged


def test_two_valued_image_gives_the_geometric_mean(renderer):
    rng = np.random.default_rng(7)
    mask = rng.uniform(size=(97, 150)) < 0.3
    img = np.where(mask[..., None], 0.05, 4.0) * np.ones(3)
    img[0, :5] = np.inf                                           # non-finite pixels are left out
    img[1, :3] = np.nan
    g = _lum_graph(renderer, img)
    y = (img.astype(np.float16).astype(np.float64) @ LUMA)
    ok = np.isfinite(y)
    ref = math.exp(np.log(y[ok] + 1e-6).mean())
    avg = float(g.capture("avg_luminance")[0, 0, 0])
    assert abs(avg - ref) < 1e-4 * ref
    half = np.zeros((96, 150, 3))
    half[:48], half[48:] = 0.05, 4.0
    avg2 = float(_lum_graph(renderer, half).capture("avg_luminance")[0, 0, 0])
    assert abs(avg2 - math.sqrt(float(np.float16(0.05)) * 4.0)) < 1e-4


def test_adaptation_error_decays_as_exp_minus_speed_t(renderer):
    y1, y2 = 0.1, 2.0
    g = _lum_graph(renderer, _gray(64, 96, y1), speed=1.5)
    start = float(g.capture("adapted_luminance")[0, 0, 0])       # converged on y1
    feed = g.passes[0]
    feed.arrays["hdr_color"] = _rgba(_gray(64, 96, y2))
    target = float(np.float16(y2)) + 1e-6
    dt, t = 0.1, 0.0
    for _ in range(12):
        g.ctx.inputs.settings = replace(g.ctx.inputs.settings, dt=dt)
        g.run(g.ctx)
        t += dt
        a = g.capture("adapted_luminance")[0, 0]
        err = (a[0] - target) / (start - target)
        assert abs(err - math.exp(-1.5 * t)) < 1e-4
        p = g.ctx.inputs.params["luminance"]
        assert abs(a[1] - auto_exposure(a[0], p["min_exposure"], p["max_exposure"])) < 1e-5 * a[1]
        assert abs(a[2] - scene_key(a[0])) < 1e-5
    g.ctx.inputs.settings = replace(g.ctx.inputs.settings, dt=None)             # a single render: converged at once
    g.run(g.ctx)
    assert abs(g.capture("adapted_luminance")[0, 0, 0] - target) < 1e-5 * target


def test_frame_average_matches_numpy_of_captured_hdr(render):
    frame, capture = render(camera="beach", time="17:30")
    hdr = capture("hdr_color")[..., :3].astype(np.float64)
    ref = math.exp(np.log(np.maximum(hdr @ LUMA, 0) + 1e-6).mean())
    assert abs(float(capture("avg_luminance")[0, 0, 0]) - ref) < 1e-3 * ref


# -- tone-map resolve -------------------------------------------------------------------------

def _resolve_chain(renderer, hdr_rgb, exposure=1.0):
    """luminance + tonemap on a crafted scene (no bloom): the automatic exposure end to end."""
    h, w = hdr_rgb.shape[:2]
    return run_passes(renderer, [LuminancePass(), TonemapPass()],
                      {"hdr_color": (_rgba(hdr_rgb), "rgba16float"), "bloom": (np.zeros((h, w, 4)), "rgba16float")},
                      Settings(exposure=exposure))


def test_resolve_is_monotonic_and_exposure_falls_as_average_rises(renderer):
    h, w = 64, 128
    ramp = np.logspace(-3, 2, w)                                  # a probe row: luminance 1e-3 .. 100
    outs, exposures = [], []
    for background in (0.02, 0.2, 2.0, 20.0):
        img = _gray(h, w, background)
        img[:8] = ramp[None, :, None]
        g = _resolve_chain(renderer, img)
        out = g.capture("ldr_color")[:8, :, 0].astype(np.int32)
        assert (np.diff(out, axis=1) >= 0).all() and out[:, -1].max() <= 255   # monotonic in the input
        outs.append(out[0])
        exposures.append(float(g.capture("adapted_luminance")[0, 0, 1]))
    assert all(a > b for a, b in zip(exposures, exposures[1:]))   # a brighter scene, a lower exposure
    mid = w // 2
    assert all(a[mid] > b[mid] for a, b in zip(outs, outs[1:]))   # the same pixel shown darker


def test_uniform_image_maps_to_the_scene_key(renderer):
    """Adapted to a uniform image of luminance L, the resolve shows L as the key k(L) through the
    curve and the grade: sRGB(grade(filmic(bias * k(L) * --exposure))) (grey: saturation leaves it)."""
    for y, manual in ((0.05, 1.0), (0.5, 1.0), (4.0, 0.5)):
        g = _resolve_chain(renderer, _gray(32, 48, y), exposure=manual)
        p = g.ctx.inputs.params["tonemap"]
        lum = float(np.float16(y)) + 1e-6
        k = scene_key(lum) * manual if auto_exposure(lum, 0.05, 8.0) < 8.0 else None
        assert k is not None
        ref = srgb(grade(filmic(p["bias"] * k * (float(np.float16(y)) / lum), p["white"]), p["contrast"]))
        out = g.capture("ldr_color")[..., 0].astype(np.float64) / 255
        assert np.abs(out - ref).max() <= 0.5 / 255 + 1e-3


# -- sun shafts -------------------------------------------------------------------------------

SW, SH = 320, 180


def _sun_camera(toward_sun: bool = True) -> Camera:
    sun = Settings().sun().direction()
    eye = np.array([0.0, 0.0, 10.0])
    target = eye + (sun if toward_sun else -sun) * 100.0
    return Camera(tuple(eye), tuple(target), aspect=SW / SH)


def _shafts(renderer, depth, hdr_rgb=None, camera=None, disable=(), **params):
    hdr_rgb = np.full((SH, SW, 3), 0.3) if hdr_rgb is None else hdr_rgb
    s = Settings(params={"sun_shafts": params} if params else {})
    return run_passes(renderer, [TonemapPass(), SunShaftsPass()], {
        "hdr_color": (_rgba(hdr_rgb), "rgba16float"), "bloom": (np.zeros((SH, SW, 4)), "rgba16float"),
        "adapted_luminance": _adapted(SH, SW), "linear_depth": (depth.astype(np.float32), "r32float")},
        s, camera=camera or _sun_camera(), disable=disable)


def _resolved(renderer, depth, hdr_rgb=None, camera=None) -> np.ndarray:
    """The resolve's image the shafts start from (what their composite reads as ldr_color_before)."""
    return _shafts(renderer, depth, hdr_rgb, camera, disable=("sun_shafts",)).capture("ldr_color")


def test_all_sky_mask_gives_the_closed_form_gain(renderer):
    """atten = 1: each radial pass is 2 (1 + sum_{i=1..7} (1 - i/8)) / 8 = 1.125 times its input."""
    g = _shafts(renderer, np.ones((SH, SW)), attenuation=0.0)
    assert not g.passes[-1].info["skipped"]
    mask = g.capture("shafts_mask")[..., :3].astype(np.float64)
    scene = _resolved(renderer, np.ones((SH, SW)))[..., :3].astype(np.float64) / 255
    assert np.allclose(mask[..., 0], (scene @ LUMA).mean(), rtol=1e-3) and (mask[..., 1] == 1).all()
    gain = 2 * (1 + sum(1 - i / 8 for i in range(1, 8))) / 8
    assert gain == 1.125
    for n, name in enumerate(("shafts_1", "shafts_2", "shafts"), 1):
        out = g.capture(name)[..., :3].astype(np.float64)
        assert np.allclose(out, gain ** n * mask, rtol=2e-3, atol=1e-4), name


def _occluder_depth(centre, radius):
    y, x = np.mgrid[0:SH, 0:SW]
    depth = np.ones((SH, SW))
    depth[(x - centre[0]) ** 2 + (y - centre[1]) ** 2 <= radius ** 2] = 0.01
    return depth


def test_occluder_casts_a_dark_streak_radiating_from_the_sun(renderer):
    g = _shafts(renderer, _occluder_depth((SW / 2 + 24, SH / 2), 8))
    info = g.passes[-1].info
    assert np.allclose(info["sun_uv"], 0.5, atol=1e-3)            # the camera looks straight at the sun
    vis = g.capture("shafts")[..., 1].astype(np.float64)
    out = g.capture("ldr_color")[..., :3].astype(np.float64) @ LUMA
    sun = np.array([SW / 2, SH / 2])
    for r in (36, 48, 60):                                        # beyond the occluder, on its ray
        on = sun + [r, 0]
        others = [sun + [-r, 0], sun + [0, r], sun + [0, -r]]       # the same distance, other rays
        q = lambda p: (int(p[1] / 4), int(p[0] / 4))              # 1/4-size texel
        assert all(vis[q(on)] < 0.85 * vis[q(o)] for o in others), r
        px = lambda p: (int(p[1]), int(p[0]))
        assert all(out[px(on)] < out[px(o)] - 2 for o in others), r  # darker in the final image
    # between the sun and the occluder there is (almost) no streak: the shadow points away
    row = int(sun[1] / 4)
    loss = lambda d: 1 - vis[row, int((sun[0] + d) / 4)] / vis[row, int((sun[0] - d) / 4)]
    assert loss(8) < 0.25 * loss(48)


def test_composite_matches_numpy_soft_light_on_captured_inputs(renderer):
    y, x = np.mgrid[0:SH, 0:SW] / np.array([SH, SW])[:, None, None]
    hdr = np.stack([0.1 + 0.6 * x, 0.2 + 0.4 * y, 0.3 + 0.2 * x * y], -1)
    depth = _occluder_depth((SW / 2 - 30, SH / 2 + 10), 8)
    g = _shafts(renderer, depth, hdr_rgb=hdr)
    p, info = g.ctx.inputs.params["sun_shafts"], g.passes[-1].info
    a = _resolved(renderer, depth, hdr)[..., :3].astype(np.float64) / 255
    s = bilinear_up(g.capture("shafts")[..., :3], SH, SW)
    tint = np.array(info["tint"])
    lit = np.clip(a + p["rays"] * info["fade"] * s[..., :1] * tint * (1 - a), 0, 1)
    b = np.clip(0.5 + 0.5 * p["amount"] * info["fade"] * (s[..., 1:2] * tint - s[..., 2:3]), 0, 1)
    ref = soft_light(lit, b)
    out = g.capture("ldr_color")[..., :3].astype(np.float64) / 255
    err = np.abs(out - ref)
    assert err.max() <= 1.5 / 255 and err.mean() < 0.3 / 255
    assert (out > a + 2 / 255).any() and (out < a - 2 / 255).any()   # some regions brighten, others darken


def test_no_shafts_with_the_sun_behind(renderer):
    depth, behind = _occluder_depth((SW / 2, SH / 2), 8), _sun_camera(toward_sun=False)
    g = _shafts(renderer, depth, camera=behind)
    assert g.passes[-1].info["skipped"] and g.passes[-1].info["facing"] < 0
    assert (g.capture("ldr_color") == _resolved(renderer, depth, camera=behind)).all()
    with pytest.raises(UsageError):   # nothing ran: the shafts' (pooled) scratch was never written
        g.capture("shafts")
    # in front but 70 degrees aside: off screen beyond the attenuation's reach, skipped as well
    sun = Settings().sun().direction()
    side = np.cross(sun, [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    look = math.cos(math.radians(70)) * sun + math.sin(math.radians(70)) * side
    eye = np.array([0.0, 0.0, 10.0])
    aside = Camera(tuple(eye), tuple(eye + look * 100), aspect=SW / SH)
    g = _shafts(renderer, np.ones((SH, SW)), camera=aside)
    info = g.passes[-1].info
    assert info["facing"] == pytest.approx(math.cos(math.radians(70)), abs=1e-3) and info["skipped"]
    assert (g.capture("ldr_color") == _resolved(renderer, np.ones((SH, SW)), camera=aside)).all()


# -- the frame --------------------------------------------------------------------------------

def test_every_hdr_stage_is_captured_and_can_be_disabled(renderer, render):
    from atoll.api import frame_report

    frame, capture = render(camera="beach", time="17:30")
    report = frame_report(renderer, frame)
    for name in ("avg_luminance", "adapted_luminance", "bloom_bright", "bloom", "shafts_mask",
                 "shafts_1", "shafts_2", "shafts", "ldr_color"):
        assert name in report["resources"]
    passes = {p["name"]: p for p in report["passes"]}
    assert passes["sun_shafts"]["info"]["skipped"] is False and capture("shafts")[..., 1].max() > 0.1
    assert capture("bloom")[..., :3].max() > 0                   # the sun's reflection on the sea blooms
    full = frame.image.astype(np.float64)
    for name in ("luminance", "bloom", "sun_shafts"):
        f, cap = render(camera="beach", time="17:30", disable=(name,))
        img = f.image.astype(np.float64)
        assert 20 < img[..., :3].mean() < 235 and np.abs(img - full).max() > 0, name
        if name == "luminance":
            assert cap("adapted_luminance")[0, 0].tolist() == [0.0, 1.0, 0.0, 0.0]  # exposure: manual only
        if name == "bloom":
            assert cap("bloom").max() == 0
    with pytest.raises(UsageError):
        render(disable=("tonemap",))


def test_disabled_shafts_leave_the_resolves_image(renderer, render):
    from conftest import SMALL

    kw = dict(camera="beach", time="17:30")
    renderer.prepare(Settings(**SMALL, **kw)).snapshot_after = {"tonemap": ("ldr_color",)}
    try:
        _, capture = render(**kw)
        before = renderer.graph.capture("ldr_color", after="tonemap")   # the resolve's image
    finally:
        renderer.graph.snapshot_after = {}
    assert (capture("ldr_color") != before).any()
    frame, _ = render(**kw, disable=("sun_shafts",))
    assert (frame.image == before).all()


def test_sequence_adapts_in_time_single_renders_converge(render):
    _, capture = render(camera="beach", time="17:30")
    start = float(capture("adapted_luminance")[0, 0, 0])
    assert start == pytest.approx(float(capture("avg_luminance")[0, 0, 0]), rel=1e-6)
    _, capture = render(camera="overview", time="12:00", dt=0.5)     # the next frame of a sequence
    target = float(capture("avg_luminance")[0, 0, 0])
    assert abs(target - start) > 0.2 * start
    now = float(capture("adapted_luminance")[0, 0, 0])
    assert now == pytest.approx(start + (target - start) * (1 - math.exp(-0.5)), rel=1e-4)
    _, capture = render(camera="overview", time="12:00")              # a single render again
    assert float(capture("adapted_luminance")[0, 0, 0]) == pytest.approx(target, rel=1e-6)
