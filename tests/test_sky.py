"""Sky, clouds and fog: the atmosphere model (numpy) and its passes on the real adapter."""

from __future__ import annotations

import math

import numpy as np
import pytest

from atoll.api import Settings, run_passes
from atoll.passes.fog.fog import FogPass
from atoll.passes.high_clouds.high_clouds import HighCloudsPass
from atoll.passes.low_clouds.low_clouds import LowCloudsPass
from atoll.passes.sky.sky import SkyPass
from atoll.scene import atmosphere as A
from atoll.scene.sun import Sun
from conftest import view_vectors

W, H = 160, 90
SKY_ONLY = np.ones((H, W, 1), np.float32)


def _sphere(n=400):
    """Midpoint quadrature over the sphere: cosines to a fixed axis and their solid angles."""
    th = (np.arange(n) + 0.5) / n * math.pi
    w = np.sin(th) * (math.pi / n) * 2 * math.pi
    return np.cos(th), w


@pytest.mark.parametrize("g", [0.0, 0.5, 0.76, 0.9])
def test_phase_functions_are_normalised(g):
    c, w = _sphere(4000)
    assert (A.phase_mie(c, g) * w).sum() == pytest.approx(1.0, rel=2e-3)
    assert (A.phase_rayleigh(c) * w).sum() == pytest.approx(1.0, rel=1e-5)
    assert A.phase_mie(1.0, g) >= A.phase_mie(-1.0, g)       # forward peak toward the light


def _sky(renderer, time, eye=(0.0, 0.0, 2.0), look=(1000.0, 0.0, 2.0), **params):
    s = Settings(time=time, eye=eye, look_at=look, params={"sky": params} if params else {})
    g = run_passes(renderer, [SkyPass()],
                   {"linear_depth": (SKY_ONLY, "r32float")}, s)
    cam = g.ctx.inputs.camera
    return g.capture("hdr_color")[..., :3].astype(np.float64), cam, g


@pytest.mark.parametrize("hours,least", [(12.0, 0.85), (6.5, 0.7), (17.5, 0.7)])
def test_model_horizon_is_haze_not_a_dark_band(hours, least):
    """With multiple scattering the sky's last degrees are its haze: toward, across and away from
    the sun the radiance at 0 degrees is at least `least` of the brightest of 1-5 degrees
    (single scattering alone: 0.78 at noon, 0.60-0.66 across and away from a sun 8 degrees up)."""
    sun = Sun(hours)
    st = A.state_for(sun)
    el = np.radians([0.0, 1.0, 2.0, 3.0, 5.0])
    for off in (0.0, math.pi / 2, math.pi):
        az = math.atan2(sun.direction()[1], sun.direction()[0]) + off
        d = np.stack([np.cos(el) * math.cos(az), np.cos(el) * math.sin(az), np.sin(el)], -1)
        lum = A.sky_radiance(st, d) @ np.array([0.2126, 0.7152, 0.0722])
        assert lum[0] >= least * lum[1:].max(), (off, lum)


def test_model_zenith_bluer_than_horizon_and_sunset_reddens():
    # Noon at 45 N on the equinox: the sun 45 degrees up, clear of the zenith (at the default
    # 12 N in June the noon sun is 11 degrees from the zenith, whose aureole whitens it).
    noon = A.state_for(Sun(12.0, 45.0, 80))
    up, flat = A.sky_radiance(noon, np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.02]]))
    assert up[2] / up[0] > 1.3 * flat[2] / flat[0]
    ratios = []
    for hours in (14.0, 16.0, 17.0, 17.75, 18.2):
        sun = Sun(hours)
        az = sun.direction()[:2] / np.linalg.norm(sun.direction()[:2])
        horizon = A.sky_radiance(A.state_for(sun), np.array([az[0], az[1], 0.02]))
        ratios.append(horizon[0] / horizon[2])
    assert all(b > a for a, b in zip(ratios, ratios[1:])), ratios
    # ... and the sun itself: the light reaching the ground reddens and dies after sunset.
    lights = [Sun(h).color() for h in (12.0, 17.0, 18.2)]
    assert lights[0][0] / lights[0][2] < lights[1][0] / lights[1][2] < lights[2][0] / lights[2][2]
    assert (Sun(19.0).color() == 0).all()


def test_gpu_sky_matches_the_model(renderer):
    # Looking away from the sun: the per-pixel phases x LUT against the numpy model itself.
    sun = Sun(12.0)
    hdr, cam, _ = _sky(renderer, "12:00", look=(0.0, -1000.0, 300.0), stars=0.0)
    dirs = view_vectors(cam, W, H)
    dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
    pick = (slice(5, H, 20), slice(5, W, 30))
    ref = A.sky_radiance(A.state_for(sun), dirs[pick])
    got = hdr[pick]
    assert np.abs(got - ref).max() / ref.max() < 0.06
    # Zenith bluer than horizon in the rendered sky too.
    top, low = hdr[2].mean(0), hdr[-3].mean(0)
    assert top[2] / top[0] > low[2] / low[0]


def test_midnight_is_far_darker_than_noon(renderer):
    noon = _sky(renderer, "12:00", look=(0.0, 1000.0, 600.0))[0]
    night = _sky(renderer, "23:00", look=(0.0, 1000.0, 600.0), moon=0.0)[0]
    lum = lambda x: (x @ [0.2126, 0.7152, 0.0722]).mean()
    assert lum(night) < 0.01 * lum(noon)
    assert lum(night) > 0                          # the moonlit sky, not black


def test_moon_shows_only_inside_its_disc(renderer):
    md, _ = Sun(23.0).moon()
    eye = np.array([0.0, 0.0, 2.0])
    look = tuple(eye + md * 1000.0)
    args = dict(eye=tuple(eye), look=look, stars=0.0, moon_glow=0.0, moon_size=8.0)
    with_moon, cam, _ = _sky(renderer, "23:00", **args)
    without, _, _ = _sky(renderer, "23:00", moon=0.0, **args)
    diff = np.abs(with_moon - without).sum(-1)
    dirs = view_vectors(cam, W, H)
    ang = np.degrees(np.arccos(np.clip((dirs / np.linalg.norm(dirs, axis=-1, keepdims=True)) @ md, -1, 1)))
    radius = math.degrees(A.MOON_RADIUS) * 8.0
    px = 60.0 / H
    assert diff[ang < radius - px].min() > 0.05, "the lit full moon fills its disc"
    assert diff[ang > radius + px].max() == 0.0, "nothing of the moon outside its disc"


# -- high clouds ------------------------------------------------------------------------------



def _run_high(renderer, rho: int, time="12:00"):
    hc = HighCloudsPass()
    size = 256
    hc.density = np.full((size, size), rho, np.uint8)
    s = Settings(time=time, eye=(0.0, 0.0, 2.0), look_at=(0.0, 1000.0, 900.0))
    g = run_passes(renderer, [hc], {}, s, size=(W, H))
    return g.capture("cloud_layer").astype(np.float64), g.capture("cloud_cover")[..., 0] / 255.0, g.ctx, hc


def test_cloud_trace_zero_density_gives_no_cloud(renderer):
    layer, cover, _, _ = _run_high(renderer, 0)
    assert layer.shape[:2] == (H // 2, W // 2)      # drawn at half size
    assert np.abs(layer).max() < 1e-6 and cover.max() == 0


def test_cloud_trace_uniform_density_matches_the_closed_form(renderer):
    rho_u8 = 153
    layer, cover, ctx, hc = _run_high(renderer, rho_u8)
    p = ctx.inputs.params["high_clouds"]
    rho = rho_u8 / 255
    st = A.state_for(ctx.inputs.scene.sun)
    key_dir, key_high = st.key_light(p["height"])
    c = 2.0 ** (-p["attenuation"] * 8 * rho)       # the 8-sample sum of a constant texture
    colour = (1 - c) * p["sky_mul"] * st.sky_light(p["height"]) + c * p["sun_mul"] * key_high
    dirs = view_vectors(ctx.inputs.camera, W // 2, H // 2)
    dz = (dirs / np.linalg.norm(dirs, axis=-1, keepdims=True))[..., 2]
    t = np.clip(dz / p["horizon_fade"], 0, 1)
    fade = t * t * (3 - 2 * t)
    alpha = rho ** p["alpha_saturation"] * fade
    assert np.abs(layer[..., :3] - colour * alpha[..., None]).max() < 2e-3 * max(1.0, colour.max())
    assert np.abs(layer[..., 3] - alpha).max() < 2e-3
    assert np.abs(cover - (1 - np.exp(-p["star_cover"] * rho)) * fade).max() < 1.5 / 255


def test_sky_lays_the_cloud_layer_over_its_radiance(renderer):
    # the sky pass's composite against numpy: sky (1 - alpha) + premultiplied cloud, per pixel,
    # from a crafted half-size layer upsampled bilinearly (a constant layer: no filter to model)
    s = Settings(time="12:00", eye=(0.0, 0.0, 2.0), look_at=(1000.0, 0.0, 300.0))
    bare = run_passes(renderer, [SkyPass()], {"linear_depth": (SKY_ONLY, "r32float")}, s).capture("hdr_color")
    layer = np.zeros((H // 2, W // 2, 4), np.float16)
    layer[...] = (0.5, 0.4, 0.3, 0.25)
    cover = np.zeros((H // 2, W // 2, 1), np.uint8)
    g = run_passes(renderer, [SkyPass()], {"linear_depth": (SKY_ONLY, "r32float"),
                                           "cloud_layer": (layer, "rgba16float"), "cloud_cover": (cover, "r8unorm")},
                   s, scales={"cloud_layer": 0.5, "cloud_cover": 0.5})
    out, ref = g.capture("hdr_color")[..., :3].astype(float), bare[..., :3].astype(float) * 0.75 + (0.5, 0.4, 0.3)
    assert np.abs(out - ref).max() < 2e-3 * max(1.0, ref.max())


# -- fog --------------------------------------------------------------------------------------

def _fog(renderer, depth, eye, look, **params):
    s = Settings(time="12:00", eye=eye, look_at=look, params={"fog": params})
    hdr = np.ones(depth.shape[:2] + (4,), np.float16)
    lut = np.zeros(depth.shape[:2] + (4,), np.float16)   # black fog colour (LUT and table): out = visibility
    g = run_passes(renderer, [FogPass()],
                   {"linear_depth": (depth, "r32float"), "hdr_color": (hdr, "rgba16float"),
                    "sky_lut": (lut, "rgba16float"), "sky_view": (lut, "rgba16float")}, s)
    return g.capture("hdr_color")[..., 0].astype(np.float64), g.capture("fog_visibility")[..., 0], g.ctx.inputs.camera


def test_fog_constant_density_matches_closed_form_and_falls_with_distance(renderer):
    depth = np.tile(np.linspace(0.001, 1.0, W, dtype=np.float32), (H, 1))[..., None]
    out, vis, cam = _fog(renderer, depth, (0.0, 0.0, 50.0), (1000.0, 0.0, 50.0), density=4e-4, falloff_height=0.0)
    L = np.linalg.norm(view_vectors(cam, W, H), axis=-1) * depth[..., 0]
    ref = np.exp(-4e-4 * L)
    assert np.abs(vis - ref).max() < 2e-3
    assert np.abs(out - ref).max() < 2e-3
    assert (np.diff(vis[H // 2]) <= 1e-4).all() and vis[H // 2, -1] < 0.1 < 0.9 < vis[H // 2, 0]


def test_fog_thinner_air_above_gives_more_visibility(renderer):
    depth = np.full((H, W, 1), 0.1, np.float32)      # 800 m, rows symmetric about the horizon
    _, vis, cam = _fog(renderer, depth, (0.0, 0.0, 50.0), (1000.0, 0.0, 50.0), density=1e-3, falloff_height=150.0)
    up, down = vis[5, W // 2], vis[H - 6, W // 2]
    assert up > down + 0.05
    v = view_vectors(cam, W, H)[[5, H - 6], W // 2] * 0.1
    c = -1 / 150.0
    tau = np.linalg.norm(v, axis=-1) * 1e-3 * math.exp(c * 50.0) * (np.exp(c * v[:, 2]) - 1) / (c * v[:, 2])
    assert [up, down] == pytest.approx(np.exp(-tau), abs=2e-3)


def _lut_model(state, dirs, g=A.MIE_G):
    """numpy of shaders/atmosphere.wgsl sky_model: the LUT (as float16, bilinear, azimuth
    repeated, v = sqrt(elevation / 90 deg) clamped half a texel inside each block) x the phases."""
    lut = state.lut.astype(np.float16).astype(np.float64)
    h, w = A.LUT_HEIGHT, A.LUT_WIDTH
    x = np.arctan2(dirs[..., 1], dirs[..., 0]) / (2 * math.pi) * w - 0.5
    t = np.clip(np.sqrt(np.arcsin(np.clip(dirs[..., 2], 0, 1)) / (0.5 * math.pi)) * h, 0.5, h - 0.5) - 0.5
    x0, y0 = np.floor(x), np.floor(t)
    fx, fy = (x - x0)[..., None], (t - y0)[..., None]
    x0 = x0.astype(int) % w
    x1, y0 = (x0 + 1) % w, y0.astype(int)
    y1 = np.minimum(y0 + 1, h - 1)
    out = 0.0
    for k, (light, phase) in enumerate([(state.sun_dir, "r"), (state.sun_dir, "m"), (state.moon_dir, "r"), (state.moon_dir, "m")]):
        b = lut[k * h:(k + 1) * h, :, :3]
        v = (b[y0, x0] * (1 - fx) + b[y0, x1] * fx) * (1 - fy) + (b[y1, x0] * (1 - fx) + b[y1, x1] * fx) * fy
        c = dirs @ light
        out = out + v * (A.phase_rayleigh(c) if phase == "r" else A.phase_mie(c, g))[..., None]
    return out


def test_sky_and_fog_tables_match_the_sky_model_per_pixel(renderer):
    # The sky and the fog take the model (LUT x phases) from per-frame hemisphere tables; each must
    # give what the model gives per pixel, the Mie glow toward a low sun included (the tables'
    # 0.35-degree texels at the horizon, not the LUT's 5.6). Fog thick enough to hide everything
    # (visibility 0 on sky pixels) leaves the fog colour itself.
    sun = Sun(17.5)
    d = sun.direction()
    look = (1000.0 * d[0], 1000.0 * d[1], 2.0 + 150.0)
    sky, cam, _ = _sky(renderer, "17:30", look=look, stars=0.0, sun_size=0.0, moon=0.0, moon_glow=0.0)
    s = Settings(time="17:30", eye=(0.0, 0.0, 2.0), look_at=look,
                 params={"fog": {"density": 1.0, "falloff_height": 0.0}})
    g = run_passes(renderer, [SkyPass(), FogPass()], {"linear_depth": (SKY_ONLY, "r32float")}, s)
    fog = g.capture("hdr_color")[..., :3].astype(np.float64)
    assert np.abs(g.capture("fog_visibility")).max() < 1e-3
    dirs = view_vectors(cam, W, H)
    dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
    up = dirs[..., 2] > 0.002
    assert up.sum() > 0.5 * W * H and (dirs[..., 2] < 0).any()
    # a fog mie_g of its own: the fog's own table (fog_colour) instead of the sky's
    s.params["fog"]["mie_g"] = 0.6
    own = run_passes(renderer, [SkyPass(), FogPass()], {"linear_depth": (SKY_ONLY, "r32float")}, s)
    fog_own = own.capture("hdr_color")[..., :3].astype(np.float64)
    for got, g_mie in ((sky[up], A.MIE_G), (fog[up], A.MIE_G), (fog_own[up], 0.6)):
        ref = _lut_model(A.state_for(sun), dirs[up], g_mie)
        err = np.abs(got - ref).max(-1) / ref.max(-1)
        assert np.percentile(err, 99) < 0.01 and err.max() < 0.03
    glow = dirs[up] @ d > math.cos(math.radians(10))
    assert glow.any() and fog[up][glow].mean() > 1.5 * fog[up].mean()      # the glow toward the sun is kept
    # the tables persist: a still sky evaluates neither again (the same image); a moving sun does
    sky_pass, fog_pass = own.passes[1], own.passes[2]
    assert (sky_pass.tables, fog_pass.tables) == (1, 1)
    own.run(own.ctx)
    assert (sky_pass.tables, fog_pass.tables) == (1, 1)
    assert np.array_equal(own.capture("hdr_color")[..., :3], fog_own)
    own.ctx.inputs.scene.sun = Sun(17.6)
    own.run(own.ctx)
    assert (sky_pass.tables, fog_pass.tables) == (2, 2)


def test_frame_renders_at_noon_dusk_and_night(render):
    means = {}
    for t in ("12:00", "18:15", "23:00"):
        frame, capture = render(camera="beach", time=t)
        hdr = capture("hdr_color").astype(np.float32)
        assert np.isfinite(hdr).all()
        sky = capture("linear_depth")[..., 0] >= 1.0
        means[t] = hdr[sky][:, :3].mean(0)
        assert 0 <= capture("fog_visibility").min() and capture("fog_visibility").max() <= 1
    assert means["18:15"][0] / means["18:15"][2] > means["12:00"][0] / means["12:00"][2]
    assert means["23:00"].sum() < 0.05 * means["12:00"].sum()


# -- low cloud impostors ----------------------------------------------------------------------

def test_impostors_render_once_and_only_past_the_thresholds(renderer):
    from atoll.passes.low_clouds.clusters import clusters

    c = clusters(1)[0].centre
    eye0 = np.array([0.0, 0.0, 40.0])

    def orbit(deg):   # rotate the eye about the cluster: the eye-to-cluster direction turns by deg
        a = math.radians(deg)
        rel = eye0 - c
        rot = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
        return tuple(c + rot @ rel)

    def frame(eye, look=tuple(c)):
        renderer.render(Settings(width=160, height=90, time="12:00", eye=tuple(eye), look_at=look))
        low = next(p for p in renderer.graph.passes if p.name == "low_clouds")
        return low, renderer.capture("cloud_impostors")

    low, atlas = frame(tuple(eye0))
    start = low.renders_by_cluster.get(0, 0)
    assert 0 in low.last_rendered and atlas[:256, :256, 3].max() > 0.3, "the cluster's slot holds a cloud"
    # a lit volume under the noon sun: its top (sun side) brighter than its base (#21 item 6)
    slot = atlas[:256, :256].astype(np.float64)
    rows = np.nonzero((slot[..., 3] > 0.5).any(1))[0]
    lum = (slot[..., :3] / np.maximum(slot[..., 3:], 1e-3)) @ [0.2126, 0.7152, 0.0722]
    solid = slot[..., 3] > 0.5
    top, base = rows[: max(len(rows) // 5, 1)], rows[-max(len(rows) // 5, 1):]
    assert lum[top][solid[top]].mean() > 1.8 * lum[base][solid[base]].mean(), "sunlit top, darker base"
    frame(tuple(eye0))
    frame(tuple(eye0), look=tuple(c + np.array([60.0, 0.0, 0.0])))      # turning in place
    assert low.renders_by_cluster[0] == start, "a still eye and sun re-render nothing"
    frame(orbit(0.1))
    assert low.renders_by_cluster[0] == start, "0.1 deg is below the 0.25 deg threshold"
    frame(orbit(0.6))
    assert low.renders_by_cluster[0] == start + 1, "0.6 deg re-renders"
    renderer.render(Settings(width=160, height=90, time="12:40", eye=orbit(0.6), look_at=tuple(c)))
    assert low.renders_by_cluster[0] == start + 2, "the sun moved by ~10 deg: re-render"


def test_cumulus_size_and_altitude():
    from atoll.passes.low_clouds.clusters import clusters

    for c in clusters(1):
        base = c.centre[2] + c.base
        width = np.ptp(c.offsets[:, 0] + 0.0, axis=0) + 2 * c.radii.mean()
        assert 1000 < base < 2000 and 300 < width < 2500, "cumulus: base 1-2 km, hundreds of m to ~2 km wide"
        assert ((c.offsets[:, 2] - c.radii * 0.5) >= c.base - 1e-6).all(), "a flat base: no puff hangs below it"


def test_impostors_fade_into_geometry(renderer):
    from atoll.passes.low_clouds.clusters import clusters

    c = clusters(1)[0].centre
    s = Settings(time="12:00", eye=(0.0, 0.0, 40.0), look_at=tuple(c))
    base = np.zeros((H, W, 4), np.float16)

    def run(depth_m):
        g = run_passes(renderer, [LowCloudsPass()],
                       {"linear_depth": (np.full((H, W, 1), depth_m / 8000.0, np.float32), "r32float"),
                        "hdr_color": (base, "rgba16float")}, s)
        return g.capture("hdr_color")[..., :3].astype(np.float64).sum()

    far, near = run(8000.0), run(50.0)
    assert far > 1.0 and near == 0.0, "geometry in front hides the cloud; open sky shows it"


def test_blue_hour_is_a_blue_sky_and_stars_come_out_with_the_dark(renderer):
    # #21 item 5: at 18:45 (the sun 5 degrees down) the sky is a deep blue, not black, and holds
    # no stars (before: as many as at night); they come out as the sky darkens
    def sky(time, stars):
        c, _, _ = _sky(renderer, time, look=(0.0, 1000.0, 900.0), stars=stars)
        return c

    counts, colours = {}, {}
    for t in ("18:45", "19:30", "21:00"):
        bare = sky(t, 0.0)
        lum = bare @ [0.2126, 0.7152, 0.0722]
        counts[t] = int((((sky(t, 1.0) - bare) @ [0.2126, 0.7152, 0.0722]) > 0.5 * lum).sum())
        colours[t] = np.median(bare.reshape(-1, 3), 0)
    assert counts["18:45"] <= 0.1 * counts["21:00"] and counts["19:30"] > 20 and counts["21:00"] > 20, counts
    blue_hour = colours["18:45"]
    assert blue_hour[2] > blue_hour[0] and blue_hour.sum() > 5 * colours["21:00"].sum(), colours


def test_cirrus_light_is_white_at_noon_and_orange_red_at_dusk():
    # #21 item 4: the high clouds are lit by the sun's light through the same atmosphere, at
    # their own height: near white at noon, orange at 18:00, red once the ground's sun has set
    light = {h: A.state_for(Sun(h)).key_light(A.HIGH_CLOUD_HEIGHT)[1] for h in (12.0, 18.0, 18.4)}
    assert light[12.0].min() / light[12.0].max() > 0.85
    assert light[18.0][2] / light[18.0][0] < 0.5 < light[18.0][1] / light[18.0][0]
    assert light[18.4][1] / light[18.4][0] < 0.3 and light[18.4][0] > 0.2 * light[12.0][0]
    assert Sun(18.4).color().max() < 1e-3, "the sun has set on the ground but lights the cirrus"


def test_cumulus_rims_glow_toward_the_sun(renderer):
    # #21 item 6, the silver lining: looking toward the low sun through a cloud its thin rims
    # (low opacity) are lit by forward scattering, brighter against its core than with the sun behind
    from atoll.passes.low_clouds.clusters import clusters

    c = clusters(1)[0].centre
    sun = Sun(17.5).direction()
    flat = np.array([sun[0], sun[1], 0.0]) / np.linalg.norm(sun[:2])
    ratios = []
    for side in (-1.0, 1.0):     # -1: the eye opposite the sun, looking toward it
        eye = c + side * 2500.0 * flat
        eye[2] = 40.0
        g = run_passes(renderer, [LowCloudsPass()],
                       {"linear_depth": (SKY_ONLY, "r32float"), "hdr_color": (np.zeros((H, W, 4), np.float16), "rgba16float")},
                       Settings(time="17:30", eye=tuple(eye), look_at=tuple(c)))
        slot = g.capture("cloud_impostors")[:256, :256].astype(np.float64)
        a = slot[..., 3]
        lum = (slot[..., :3] / np.maximum(a[..., None], 1e-3)) @ [0.2126, 0.7152, 0.0722]
        ratios.append(lum[(a > 0.03) & (a < 0.3)].mean() / lum[a > 0.8].mean())
    assert ratios[0] > 1.3 * ratios[1], ratios


def test_aerial_hazes_match_the_one_cloud_haze():
    """The clusters' haze in one numpy call (a moving eye's every frame) equals aerial_haze's."""
    from atoll.passes.low_clouds.clusters import clusters
    from atoll.passes.low_clouds.low_clouds import aerial_haze, aerial_hazes

    centres = np.array([c.centre for c in clusters(1)])
    for eye in ((0.0, 0.0, 2.0), (300.0, -450.0, 350.0)):
        t, haze = aerial_hazes(eye, centres)
        for k, c in enumerate(centres):
            t1, haze1 = aerial_haze(eye, c)
            assert np.allclose(t[k], t1, rtol=1e-12, atol=0) and np.allclose(haze[k], haze1, rtol=1e-12, atol=1e-15)
