"""Shadows: sun cascades, the point-light cube atlas, terrain VSM and the deferred shadow mask.

Crafted scenes (a plane with floating boxes, a room around a lamp) go through the real passes on
the real adapter; the expected shadows come from ray-box intersection in numpy, the cascade
choice from the captured light tables, the VSM bound from the same formula in numpy, and the
island's shadows from a ray march over its heightmap.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pytest
import wgpu

from atoll.api import Settings, run_passes
from atoll.frame.frame import build_passes
from atoll.draw.terrain import TerrainDrawable, upload_mesh
from atoll.gpu.wgsl import compile_wgsl
from atoll.scene.camera import Camera
from atoll.scene.light_space import fit_cascades, major_face, scene_bounds
from atoll.scene.lights import PointLight
from atoll.scene.scene import Scene
from atoll.scene.sun import Sun
from atoll.scene.terrain import VERTEX_DTYPE, Patch

from conftest import view_vectors

W, H = 320, 180
import atoll.passes.sun_shadows.sun_shadows as SUN_PASS
import atoll.passes.shadow_mask.shadow_mask as MASK_PASS
SHADOW_PASSES = ("sun_shadows", "point_shadows", "terrain_vsm", "zprepass", "shadow_mask")


# -- crafted scenes ---------------------------------------------------------------------------------

class FixedSun(Sun):
    def __init__(self, direction):
        super().__init__()
        self._d = np.asarray(direction, dtype=np.float64) / np.linalg.norm(direction)

    def direction(self):
        return self._d


def box_mesh(lo, hi, inward: bool = False):
    """A closed box, counter-clockwise seen from outside (or from inside when `inward`)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    size = hi - lo
    verts, idx = [], []
    for a in range(3):
        for s in (-1.0, 1.0):
            u, v = np.eye(3)[(a + 1) % 3], np.eye(3)[(a + 2) % 3]   # u x v = +axis
            if (s < 0) != inward:
                u, v = v, u
            n = np.eye(3)[a] * s * (-1.0 if inward else 1.0)
            start = lo.copy()
            start[a] = hi[a] if s > 0 else lo[a]
            du, dv = u * size, v * size
            k = len(verts)
            verts += [(c, n) for c in (start, start + du, start + du + dv, start + dv)]
            idx += [k, k + 1, k + 2, k, k + 2, k + 3]
    return verts, idx


def plane_mesh(half: float, z: float = 0.0):
    n = np.array([0.0, 0.0, 1.0])
    corners = [(-half, -half, z), (half, -half, z), (half, half, z), (-half, half, z)]
    return [(np.array(c), n) for c in corners], [0, 1, 2, 0, 2, 3]


def merge(parts):
    verts, idx = [], []
    for v, i in parts:
        idx += [k + len(verts) for k in i]
        verts += v
    a = np.zeros(len(verts), VERTEX_DTYPE)
    a["position"] = [p for p, _ in verts]
    a["normal"] = [n for _, n in verts]
    a["material"] = (255, 0, 0, 0)
    return a, np.array(idx, np.uint32)


@dataclass
class CraftedTerrain:
    """The slice of Terrain the shadow passes use: patches with AABBs and LOD ranges, select_draws."""
    count: int
    lo: tuple
    hi: tuple
    patches: list = field(default_factory=list)

    def __post_init__(self):
        self.patches = [Patch(0, 0, 1, self.lo, self.hi, [(0, self.count)] * 5)]

    def select_draws(self, eye, planes, lod_distance: float = 96.0):
        return [(0, self.count)]


def crafted(renderer, parts, sun_dir=(0.35, 0.25, 0.9), lights=()):
    v, i = merge(parts)
    lo, hi = v["position"].min(0), v["position"].max(0)
    sea_v, sea_i = merge([plane_mesh(1.0, -500.0)])
    dev = renderer.gpu.device
    gpu = TerrainDrawable(upload_mesh(dev, v, i, "crafted"), upload_mesh(dev, sea_v, sea_i, "crafted-sea"))
    scene = Scene(terrain=CraftedTerrain(len(i), tuple(lo), tuple(hi)), sun=FixedSun(sun_dir), lights=list(lights))
    return scene, gpu


def run(renderer, scene, gpu, camera, params=None, disable=(), shadow_pass=None):
    ps = [p for p in build_passes() if p.name in SHADOW_PASSES]
    if shadow_pass is not None:
        ps = [shadow_pass if p.name == "sun_shadows" else p for p in ps]
    # the crafted occluders are drawn as the terrain: the cascades must draw it
    params = {**(params or {}), "sun_shadows": {"terrain": 1, **(params or {}).get("sun_shadows", {})}}
    return run_passes(renderer, ps, {}, Settings(params=params), camera=camera, scene=scene,
                      terrain=gpu, size=(W, H), disable=disable)


def world_points(graph, camera):
    d = graph.capture("linear_depth")[..., 0].astype(np.float64)
    p = np.asarray(camera.eye) + view_vectors(camera, W, H) * d[..., None]
    return p, d


def ray_hits_boxes(points, direction, boxes, t_max=np.inf):
    """Whether the ray from each point along `direction` meets any (lo, hi) box (slab test),
    within t_max lengths of `direction` (1: the segment to a lamp)."""
    hit = np.zeros(points.shape[:-1], bool)
    inv = 1.0 / np.where(np.abs(direction) < 1e-12, 1e-12, direction)
    for lo, hi in boxes:
        t0 = (np.asarray(lo) - points) * inv
        t1 = (np.asarray(hi) - points) * inv
        tmin = np.minimum(t0, t1).max(-1)
        tmax = np.maximum(t0, t1).min(-1)
        hit |= (tmax >= np.maximum(tmin, 0.0)) & (np.maximum(tmin, 0.0) <= t_max)
    return hit


def robust_truth(points, direction, boxes, margin):
    """(shadowed, lit) masks of points whose answer holds within `margin` metres sideways."""
    margin = np.asarray(margin, dtype=np.float64)[..., None]
    ring = [(0.0, 0.0)] + [(np.cos(a), np.sin(a)) for a in np.arange(16) * np.pi / 8]
    votes = np.stack([ray_hits_boxes(points + margin * np.array([dx, dy, 0.0]), direction, boxes) for dx, dy in ring])
    return votes.all(0), ~votes.any(0)


# -- sun cascades --------------------------------------------------------------------------------

PLATE = ((-6.0, -6.0, 5.0), (6.0, 6.0, 5.5))


@pytest.fixture(scope="module")
def plate_scene(renderer):
    return crafted(renderer, [plane_mesh(60.0), box_mesh(*PLATE)])


def test_occluder_shadow_on_plane_is_its_projection(renderer, plate_scene):
    scene, gpu = plate_scene
    cam = Camera((0.0, -30.0, 22.0), (0.0, 0.0, 0.0), aspect=W / H)
    g = run(renderer, scene, gpu, cam, disable=("terrain_vsm",))
    mask = g.capture("shadow_mask").astype(np.float64) / 255
    p, d = world_points(g, cam)
    plane = (np.abs(p[..., 2]) < 0.01) & (d < 1.0)
    shadowed, lit = robust_truth(p, scene.sun.direction(), [PLATE], margin=0.3)
    inside, outside = plane & shadowed, plane & lit
    assert inside.sum() > 800 and outside.sum() > 10000
    assert mask[..., 0][inside].max() < 0.15, "light leaks into the occluder's shadow"
    assert mask[..., 0][outside].min() > 0.9, "acne or a misplaced shadow on the lit plane"
    assert (mask[..., 1:] == 1.0).all(), "channels of absent lights must stay lit"


def test_cascades_leave_the_terrain_to_the_vsm(renderer, plate_scene):
    """sun_shadows.terrain 0 (every preset): the cascades draw no terrain, so a scene that is all
    terrain (the VSM off) casts no sun shadow at all; 1 draws it."""
    scene, gpu = plate_scene
    cam = Camera((0.0, -30.0, 22.0), (0.0, 0.0, 0.0), aspect=W / H)
    for terrain, drawn in ((0, False), (1, True)):
        g = run(renderer, scene, gpu, cam, {"sun_shadows": {"terrain": terrain}}, ("terrain_vsm",))
        sun = g.capture("shadow_mask")[..., 0]
        assert ((sun < 64).sum() > 800) == drawn and ((sun < 255).any() == drawn), f"terrain {terrain}"


PCF_DISC = np.array([(0.2500, 0.0000), (-0.3193, 0.2925), (0.0489, -0.5569), (0.4024, 0.5249),
                     (-0.7385, -0.1306), (0.6996, -0.4450), (-0.2340, 0.8705), (-0.4463, -0.8593)])


def slope_normal_bias(n, sun, texel, params):
    """numpy of shaders/shadow_sampling.wgsl slope_normal_bias: (offset of P, depth bias in metres)."""
    c = np.clip(np.dot(n, np.asarray(sun, np.float64) / np.linalg.norm(sun)), 0.05, 1.0)
    s = np.sqrt(1.0 - c * c)
    return n * params["normal_offset"] * texel * s, params["slope_bias"] * texel * min(s / c, 8.0)


def numpy_sun_pcf(g, cam, p, pixels, params, sun):
    """The sun's shadow term straight from the captured cascade maps and table, in numpy: the
    smallest cascade, the rotated 8-tap disc of 2x2 bilinear comparisons, the same biases.
    Returns (value, unblended) per pixel; blended seam pixels are left to the other tests."""
    table = g.capture("sun_cascades").astype(np.float64)
    maps = [g.capture("sun_shadow_maps", k)[..., 0].astype(np.float64) for k in range(table.shape[0])]
    res = maps[0].shape[0]
    n = np.array([0.0, 0.0, 1.0])
    dist = np.linalg.norm(p - np.asarray(cam.eye), axis=-1)
    value, done = np.full(len(p), np.nan), np.zeros(len(p), bool)
    margin = 2.0 * (params["pcf_radius"] + 1.5) / res
    px = pixels.astype(np.float64)
    a = 2 * np.pi * np.modf(52.9829189 * np.modf(px @ np.array([0.06711056, 0.00583715]))[0])[0]
    rot = np.stack([np.cos(a), np.sin(a)], -1)
    unblended = np.zeros(len(p), bool)
    for k in range(table.shape[0]):
        texel, depth_range = table[k, 4, 1], table[k, 4, 2]
        offset, slope = slope_normal_bias(n, sun, texel, params)
        q = p + offset
        c = np.concatenate([q, np.ones((len(q), 1))], 1) @ table[k, :4]   # rows: columns -> c = M q
        e = np.maximum(np.abs(c[:, 0]), np.abs(c[:, 1]))
        here = ~done & (e <= 1 - margin) & (c[:, 2] >= 0) & (c[:, 2] <= 1)
        ref = c[:, 2] - (params["receiver_bias"] * texel + slope + params["sun_bias_per_m"] * dist) / depth_range
        uv = np.stack([0.5 + 0.5 * c[:, 0], 0.5 - 0.5 * c[:, 1]], -1)
        taps = np.zeros((len(PCF_DISC), len(p)))
        for i, t in enumerate(PCF_DISC):
            off = np.stack([t[0] * rot[:, 0] - t[1] * rot[:, 1], t[0] * rot[:, 1] + t[1] * rot[:, 0]], -1)
            x = (uv + off * params["pcf_radius"] / res) * res - 0.5
            i0 = np.floor(x).astype(int)
            f = x - i0
            for dx, dy in ((0, 0), (1, 0), (0, 1), (1, 1)):
                ix = np.clip(i0[:, 0] + dx, 0, res - 1)
                iy = np.clip(i0[:, 1] + dy, 0, res - 1)
                w = (f[:, 0] if dx else 1 - f[:, 0]) * (f[:, 1] if dy else 1 - f[:, 1])
                taps[i] += w * (ref <= maps[k][iy, ix])
        used = taps if k < params["far_cascade"] else taps[::2]   # far cascades: every other tap
        value = np.where(here, used.mean(0), value)
        unblended |= here & (e / (1 - margin) < 1 - params["blend"])
        done |= here
    return value, unblended


def test_mask_equals_the_shadow_term_computed_in_numpy(renderer, plate_scene):
    scene, gpu = plate_scene
    cam = Camera((0.0, -30.0, 22.0), (0.0, 0.0, 0.0), aspect=W / H)
    g = run(renderer, scene, gpu, cam, disable=("terrain_vsm",))
    mask = g.capture("shadow_mask")[..., 0].astype(np.float64) / 255
    p, d = world_points(g, cam)
    plane = (np.abs(p[..., 2]) < 0.01) & (d < 1.0)
    # Pixels whose four neighbours are plane too: there the mask's depth normal is exactly up.
    inner = plane.copy()
    inner[1:-1, 1:-1] &= plane[:-2, 1:-1] & plane[2:, 1:-1] & plane[1:-1, :-2] & plane[1:-1, 2:]
    inner[[0, -1], :] = inner[:, [0, -1]] = False
    yy, xx = np.nonzero(inner)
    want, unblended = numpy_sun_pcf(g, cam, p[yy, xx], np.stack([xx, yy], -1), MASK_PASS.ShadowMaskPass().defaults(),
                                     scene.sun.direction())
    got = mask[yy, xx]
    penumbra = unblended & (want > 0.02) & (want < 0.98)
    assert penumbra.sum() > 40, "the sample should include the filtered shadow edge"
    diff = np.abs(got - want)[unblended]
    assert unblended.sum() > 10000
    assert diff.mean() < 0.01 and (diff < 0.07).mean() > 0.98, f"mean {diff.mean():.4f}, max {diff.max():.3f}"
    edge = np.abs(got - want)[penumbra]
    assert edge.mean() < 0.05, f"on the filtered edge the mask is {edge.mean():.3f} off the numpy PCF"


LONG_BAR = ((-20.0, -50.0, 20.0), (20.0, 400.0, 20.5))


@pytest.fixture(scope="module")
def bar_run(renderer):
    """A long bar whose shadow runs from beside the camera through every cascade."""
    scene, gpu = crafted(renderer, [plane_mesh(800.0), box_mesh(*LONG_BAR)], sun_dir=(0.5, 0.1, 0.86))
    cam = Camera((-11.6, -60.0, 4.0), (-11.6, 250.0, 0.0), aspect=W / H)
    g = run(renderer, scene, gpu, cam, params={"shadow_mask": {"show_cascade": 1}}, disable=("terrain_vsm",))
    return scene, cam, g


def expected_cascades(g, points, params, sun, res):
    """numpy: the smallest cascade whose box (less the kernel margin) holds each point."""
    table = g.capture("sun_cascades").astype(np.float64)        # (5, 8, 4)
    out = np.full(points.shape[:-1], -1)
    margin = 2.0 * (params["pcf_radius"] + 1.5) / res
    for k in range(table.shape[0] - 1, -1, -1):
        m = table[k, :4].T                                       # columns -> matrix
        q = points + slope_normal_bias(np.array([0.0, 0.0, 1.0]), sun, table[k, 4, 1], params)[0]
        c = np.einsum("ij,...j->...i", m, np.concatenate([q, np.ones(q.shape[:-1] + (1,))], -1))
        inside = (np.maximum(np.abs(c[..., 0]), np.abs(c[..., 1])) <= 1 - margin) & (c[..., 2] >= 0) & (c[..., 2] <= 1)
        out = np.where(inside, k, out)
    return out


def test_each_pixel_uses_the_smallest_cascade_and_none_is_missing(bar_run):
    scene, cam, g = bar_run
    RESOLUTION = SUN_PASS.RESOLUTION
    mask = g.capture("shadow_mask").astype(np.int64)
    p, d = world_points(g, cam)
    plane = (np.abs(p[..., 2]) < 0.01) & (d < 1.0)
    used = np.round(mask[..., 3] / 255 * 8).astype(int) - 1
    params = MASK_PASS.ShadowMaskPass().defaults()
    want = expected_cascades(g, p, params, scene.sun.direction(), RESOLUTION)
    assert set(np.unique(used[plane])) >= {0, 1, 2, 3, 4}, "the view should cross every cascade"
    agree = (used == want)[plane].mean()
    assert agree > 0.999, f"cascade choice differs from the smallest containing box on {1 - agree:.2%}"
    dist = np.linalg.norm(p - np.asarray(cam.eye), axis=-1)
    assert (used[plane & (dist < 400)] >= 0).all(), "a gap: receivers within range with no cascade"


def test_shadow_continues_across_cascade_seams(bar_run):
    scene, cam, g = bar_run
    mask = g.capture("shadow_mask").astype(np.float64) / 255
    p, d = world_points(g, cam)
    plane = (np.abs(p[..., 2]) < 0.01) & (d < 1.0)
    dist = np.linalg.norm(p - np.asarray(cam.eye), axis=-1)
    used = np.round(mask[..., 3] * 8).astype(int) - 1
    # The margin grows with distance: a pixel's footprint and the cascade texels both do.
    margin = 0.05 + 0.008 * dist
    shadowed, lit = robust_truth(p, scene.sun.direction(), [LONG_BAR], margin)
    inside = plane & shadowed & (dist < 420)
    outside = plane & lit & (dist < 420)
    for k in range(5):
        assert (inside & (used == k)).sum() > 10, f"cascade {k} should hold part of the stripe"
    assert mask[..., 0][inside].max() < 0.2, "the stripe's shadow breaks somewhere along its length"
    assert mask[..., 0][outside].min() > 0.85


def test_subtexel_camera_move_leaves_mask_unchanged(renderer, plate_scene):
    """Cascades fitted to a camera moved by a fraction of a texel give the same mask; without
    snapping the same move changes it (the shimmer that snapping prevents)."""
    CASCADES, RESOLUTION, SunShadowPass = SUN_PASS.CASCADES, SUN_PASS.RESOLUTION, SUN_PASS.SunShadowPass
    scene, gpu = plate_scene
    cam = Camera((0.0, -30.0, 22.0), (0.0, 0.0, 0.0), aspect=W / H)
    defaults = SunShadowPass().defaults()
    fit = lambda c, snap: fit_cascades(c, scene.sun.direction(), scene_bounds(scene), RESOLUTION,  # noqa: E731
                                       defaults["first_split"], defaults["split_ratio"], CASCADES, snap)
    texel = fit(cam, True)[0].texel
    base = [c.view_proj for c in fit(cam, True)]
    for step in np.linspace(0.1, 0.4, 7):  # a move that stays within the same texel in every cascade
        moved = Camera(tuple(np.asarray(cam.eye) + np.array([1.0, 0.7, 0.3]) * step * texel),
                       tuple(np.asarray(cam.target) + np.array([1.0, 0.7, 0.3]) * step * texel), aspect=W / H)
        if all(np.array_equal(a, b.view_proj) for a, b in zip(base, fit(moved, True))):
            break
    else:
        pytest.fail("no sub-texel move kept every cascade on its texel grid")
    masks = {}
    for snap in (1, 0):
        params = {"sun_shadows": {"snap": snap}}
        a = run(renderer, scene, gpu, cam, params, ("terrain_vsm",), SunShadowPass(focus=cam)).capture("shadow_mask")
        b = run(renderer, scene, gpu, cam, params, ("terrain_vsm",), SunShadowPass(focus=moved)).capture("shadow_mask")
        masks[snap] = (a, b)
    assert np.array_equal(*masks[1]), "snapped cascades: a sub-texel camera move changed the shadow"
    assert not np.array_equal(*masks[0]), "unsnapped cascades should shimmer under the same move"


# -- terrain VSM ---------------------------------------------------------------------------------

def test_vsm_lit_shadowed_and_penumbra_grows_with_blur(renderer, plate_scene):
    scene, gpu = plate_scene
    cam = Camera((0.0, -30.0, 22.0), (0.0, 0.0, 0.0), aspect=W / H)
    out = {}
    for radius in (1, 6):
        g = run(renderer, scene, gpu, cam, {"terrain_vsm": {"blur_radius": radius}}, disable=("sun_shadows",))
        out[radius] = g.capture("shadow_mask")[..., 0].astype(np.float64) / 255
    p, d = world_points(g, cam)
    plane = (np.abs(p[..., 2]) < 0.01) & (d < 1.0)
    deep, far = robust_truth(p, scene.sun.direction(), [PLATE], margin=3.0)
    assert (plane & deep).sum() > 150 and (plane & far).sum() > 5000
    for r, m in out.items():
        assert m[plane & deep].max() < 0.05, f"blur {r}: the umbra should read 0"
        assert m[plane & far].min() > 0.97, f"blur {r}: far from the occluder the plane should read 1"
    penumbra = {r: ((m > 0.05) & (m < 0.95) & plane).sum() for r, m in out.items()}
    assert penumbra[6] > 1.5 * penumbra[1], f"penumbra pixels {penumbra}: should widen with the blur"


def _run_kernel(renderer, tmp_path, body: str, bindings: list, n: int) -> np.ndarray:
    (tmp_path / "k.wgsl").write_text('#include "shadow_sampling.wgsl"\n' + body)
    dev = renderer.gpu.device
    module = compile_wgsl(dev, tmp_path / "k.wgsl", label="test")
    pipe = dev.create_compute_pipeline(layout="auto", compute={"module": module, "entry_point": "main"})
    out = dev.create_buffer(size=n * 16, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC)
    bg = dev.create_bind_group(layout=pipe.get_bind_group_layout(0),
                               entries=[{"binding": 0, "resource": {"buffer": out}}] + bindings)
    enc = dev.create_command_encoder()
    cp = enc.begin_compute_pass()
    cp.set_pipeline(pipe)
    cp.set_bind_group(0, bg)
    cp.dispatch_workgroups((n + 63) // 64)
    cp.end()
    dev.queue.submit([enc.finish()])
    return np.frombuffer(dev.queue.read_buffer(out), np.float32).reshape(n, 4)


def test_vsm_chebyshev_matches_numpy_and_is_monotonic(renderer, tmp_path):
    rng = np.random.default_rng(4)
    n = 4096
    mean = rng.uniform(0.2, 0.8, n)
    var = rng.uniform(0, 1e-3, n)
    z = mean + rng.uniform(-0.02, 0.1, n)
    data = np.stack([mean, mean * mean + var, z, np.zeros(n)], -1).astype(np.float32)
    dev = renderer.gpu.device
    src = dev.create_buffer_with_data(data=data.tobytes(), usage=wgpu.BufferUsage.STORAGE)
    got = _run_kernel(renderer, tmp_path, """
@group(0) @binding(0) var<storage, read_write> out: array<vec4f>;
@group(0) @binding(1) var<storage, read> inp: array<vec4f>;
@compute @workgroup_size(64) fn main(@builtin(global_invocation_id) id: vec3u) {
    if (id.x >= arrayLength(&inp)) { return; }
    let m = inp[id.x];
    out[id.x] = vec4f(chebyshev_upper_bound(m.xy, m.z, 1e-6), vsm_visibility(m.xy, m.z, 1e-6, 0.3), 0.0, 0.0);
}""", [{"binding": 1, "resource": {"buffer": src}}], n)
    m1, m2, zz = (data[:, k].astype(np.float64) for k in range(3))
    v = np.maximum(m2 - m1 * m1, 1e-6)
    p = np.where(zz <= m1, 1.0, v / (v + (zz - m1) ** 2))
    assert np.abs(got[:, 0] - p).max() < 2e-3
    assert np.abs(got[:, 1] - np.clip((p - 0.3) / 0.7, 0, 1)).max() < 3e-3
    # Monotonic: deeper receivers behind the same moments never get more light.
    # One set of moments (mean 0.5, sigma 0.01), a sweep of receiver depths through it.
    sweep = np.stack([np.full(256, 0.5), np.full(256, 0.25 + 1e-4), np.linspace(0.45, 0.7, 256), np.zeros(256)],
                     -1).astype(np.float32)
    src2 = dev.create_buffer_with_data(data=sweep.tobytes(), usage=wgpu.BufferUsage.STORAGE)
    got2 = _run_kernel(renderer, tmp_path, """
@group(0) @binding(0) var<storage, read_write> out: array<vec4f>;
@group(0) @binding(1) var<storage, read> inp: array<vec4f>;
@compute @workgroup_size(64) fn main(@builtin(global_invocation_id) id: vec3u) {
    if (id.x >= arrayLength(&inp)) { return; }
    let m = inp[id.x];
    out[id.x] = vec4f(vsm_visibility(m.xy, m.z, 1e-6, 0.2), 0.0, 0.0, 0.0);
}""", [{"binding": 1, "resource": {"buffer": src2}}], 256)
    assert (np.diff(got2[:, 0]) <= 1e-6).all() and got2[0, 0] == 1.0 and got2[-1, 0] < 0.01


# -- point lights: the cube atlas ---------------------------------------------------------------

LAMP = (0.0, 0.0, 5.0)
# Occluders toward +X, -Y and +Z only (so a face mix-up shows), and one across the +X/+Y edge.
CUBE_BLOCKERS = [((1.5, -0.6, 4.4), (2.0, 0.6, 5.6)), ((-0.6, -2.0, 4.4), (0.6, -1.5, 5.6)),
                 ((-0.6, -0.6, 6.5), (0.6, 0.6, 7.0)), ((1.2, 1.2, 4.2), (1.6, 1.6, 5.0))]
ROOM = ((-4.0, -4.0, 1.0), (4.0, 4.0, 9.0))


@pytest.fixture(scope="module")
def lamp_room(renderer):
    parts = [box_mesh(*ROOM, inward=True)] + [box_mesh(*b) for b in CUBE_BLOCKERS]
    scene, gpu = crafted(renderer, parts, lights=[PointLight(LAMP, radius=12.0)])
    cam = Camera((3.5, -3.5, 8.5), (0.0, 0.0, 3.0), aspect=W / H)
    g = run(renderer, scene, gpu, cam, disable=("terrain_vsm", "sun_shadows"))
    return scene, cam, g


def _cube_lookup(renderer, tmp_path, g, points, faces):
    """cube_atlas_shadow (the mask's lookup) at world points through the given faces."""
    ShadowMaskPass = MASK_PASS.ShadowMaskPass
    dev = renderer.gpu.device
    table = g.capture("point_shadow_lights")[0].astype(np.float32)   # light 0: (32, 4)
    data = np.concatenate([np.asarray(points, np.float32), np.asarray(faces, np.float32)[:, None]], 1)
    src = dev.create_buffer_with_data(data=data.tobytes(), usage=wgpu.BufferUsage.STORAGE)
    tab = dev.create_buffer_with_data(data=table.tobytes(), usage=wgpu.BufferUsage.STORAGE)
    cmp = dev.create_sampler(compare="less-equal", mag_filter="linear", min_filter="linear")
    p = ShadowMaskPass().defaults()
    body = """
@group(0) @binding(0) var<storage, read_write> out: array<vec4f>;
@group(0) @binding(1) var<storage, read> inp: array<vec4f>;
@group(0) @binding(2) var<storage, read> tab: array<vec4f>;
@group(0) @binding(3) var atlas: texture_depth_2d;
@group(0) @binding(4) var cmp: sampler_comparison;
@compute @workgroup_size(64) fn main(@builtin(global_invocation_id) id: vec3u) {
    if (id.x >= arrayLength(&inp)) { return; }
    let q = inp[id.x];
    let face = u32(q.w);
    let m = mat4x4f(tab[4u * face], tab[4u * face + 1u], tab[4u * face + 2u], tab[4u * face + 3u]);
    let f = cube_atlas_shadow(atlas, cmp, m, tab[24], tab[25].yw, 0, face, q.xyz, BIAS, RADIUS, vec2f(1.0, 0.0), 8);
    out[id.x] = vec4f(f, f32(cube_face(q.xyz - tab[24].xyz)), 0.0, 0.0);
}""".replace("BIAS", f"{p['point_bias_m']:.4f} + {p['point_bias_per_m']:.4f} * distance(q.xyz, tab[24].xyz)")
    body = body.replace("RADIUS", f"{p['pcf_radius']:.4f}")
    return _run_kernel(renderer, tmp_path, body, [
        {"binding": 1, "resource": {"buffer": src}}, {"binding": 2, "resource": {"buffer": tab}},
        {"binding": 3, "resource": g.ctx.view("point_shadow_atlas")}, {"binding": 4, "resource": cmp}], len(points))


def test_cube_receivers_on_each_axis_read_their_own_face(renderer, tmp_path, lamp_room):
    scene, cam, g = lamp_room
    axes = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    walls = np.asarray(LAMP) + axes * 3.9
    got = _cube_lookup(renderer, tmp_path, g, walls, major_face(axes))
    assert (got[:, 1] == np.arange(6)).all(), "cube_face must pick the major axis in +X -X +Y -Y +Z -Z order"
    np.testing.assert_array_equal(np.round(got[:, 0]), [0, 1, 1, 0, 0, 1])
    # Everywhere on the walls: the lookup equals the ray test against the blockers, off edges.
    rng = np.random.default_rng(7)
    d = rng.normal(size=(3000, 3))
    d /= np.abs(d).max(1, keepdims=True)
    pts = np.asarray(LAMP) + d * 3.9
    face = major_face(d)
    got = _cube_lookup(renderer, tmp_path, g, pts, face)[:, 0]
    to_lamp = np.asarray(LAMP) - pts
    votes = [ray_hits_boxes(pts + o, to_lamp, CUBE_BLOCKERS, t_max=1.0)
             for o in np.array([[0, 0, 0], [.08, 0, 0], [-.08, 0, 0], [0, .08, 0], [0, -.08, 0], [0, 0, .08], [0, 0, -.08]])]
    sure_dark, sure_lit = np.all(votes, 0), ~np.any(votes, 0)
    assert sure_dark.sum() > 50 and sure_lit.sum() > 1000
    assert got[sure_dark].max() < 0.15 and got[sure_lit].min() > 0.85


def test_cube_edge_reads_the_same_from_both_faces(renderer, tmp_path, lamp_room):
    scene, cam, g = lamp_room
    z = np.linspace(-0.6, 0.6, 241)
    pts = np.stack([np.full_like(z, 3.0), np.full_like(z, 3.0), LAMP[2] + z * 3.0], 1)  # on the +X/+Y edge
    fx = _cube_lookup(renderer, tmp_path, g, pts, np.zeros(len(z)))[:, 0]
    fy = _cube_lookup(renderer, tmp_path, g, pts, np.full(len(z), 2))[:, 0]
    assert fx.min() < 0.1 and fx.max() > 0.9, "the edge line should cross the edge blocker's shadow"
    # Within a texel: the two faces' answers differ only where the edge of the shadow sits.
    assert np.abs(fx - fy).mean() < 0.03 and np.abs(fx - fy).max() < 0.6
    step = 3.0 * (z[1] - z[0])
    texel = 2 * 3.0 * np.sqrt(2) / 256
    shift = abs(np.argmin(np.abs(fx - 0.5)) - np.argmin(np.abs(fy - 0.5))) * step
    assert shift <= 2 * texel


def test_lamp_room_mask_channel(lamp_room):
    """The mask's lamp channel on the walls the camera sees equals the ray test; the sun stays lit."""
    scene, cam, g = lamp_room
    mask = g.capture("shadow_mask").astype(np.float64) / 255
    p, d = world_points(g, cam)
    lo, hi = np.asarray(ROOM[0]), np.asarray(ROOM[1])
    on_wall = (d < 1.0) & (np.min(np.minimum(np.abs(p - lo), np.abs(p - hi)), -1) < 0.01)
    to_lamp = np.asarray(LAMP) - p
    votes = [ray_hits_boxes(p + o, to_lamp, CUBE_BLOCKERS, t_max=1.0) for o in
             np.array([[0, 0, 0], [.1, 0, 0], [-.1, 0, 0], [0, .1, 0], [0, -.1, 0], [0, 0, .1], [0, 0, -.1]])]
    dark, lit = on_wall & np.all(votes, 0), on_wall & ~np.any(votes, 0)
    assert dark.sum() > 200 and lit.sum() > 2000
    assert mask[..., 1][dark].max() < 0.15 and mask[..., 1][lit].min() > 0.85
    assert (mask[..., 0][d < 1] == 1.0).all() and (mask[..., 2:] == 1.0).all()


# -- the island ----------------------------------------------------------------------------------

def _heightfield_sun(terrain, points, sun, step=0.5, reach=700.0):
    """Ray march over the bilinear heightmap from its surface below each point toward the sun:
    (clearly lit, clearly shadowed). Rays that skim the ground are neither: there the answer
    hangs on the mesh's LOD and the bilinear heightmap alike."""
    start = points.copy()
    start[:, 2] = terrain.height_at(points[:, 0], points[:, 1])
    t = np.arange(4 * step, reach, step)
    lit, dark = np.zeros(len(points), bool), np.zeros(len(points), bool)
    for chunk in np.array_split(np.arange(len(points)), max(1, len(points) // 256)):
        q = start[chunk, None, :] + t[None, :, None] * sun
        above = q[..., 2] - np.nan_to_num(terrain.height_at(q[..., 0], q[..., 1]), nan=-1e9)
        lit[chunk] = (above > 0.1 + 0.01 * t).all(1)
        dark[chunk] = (above < -(1.0 + 0.01 * t)).any(1)
    return lit, dark


@pytest.mark.parametrize("camera,time,reach,min_dark", [("beach", "16:30", 300.0, 300), ("sea", "08:00", 700.0, 5),
                                                        ("overview", "16:00", 1000.0, 50)])
def test_island_mask_matches_a_heightfield_ray_march(render, camera, time, reach, min_dark):
    """Sun shadows on the island agree with a ray march over the heightmap: no acne on lit
    ground, no light leaking into the cliff's and hills' shadows."""
    # The ocean off: the mask is computed on the opaque scene, which the water would cover.
    frame, capture = render(camera=camera, time=time, disable=("ocean", "vegetation"))  # the heightfield alone
    mask = capture("shadow_mask")[..., 0].astype(np.float64) / 255
    d = capture("linear_depth")[..., 0].astype(np.float64)
    cam = frame.camera
    p = np.asarray(cam.eye) + view_vectors(cam, W, H) * d[..., None]
    terrain = frame.scene.terrain
    sun = frame.scene.sun.direction()
    h = terrain.height_at(p[..., 0], p[..., 1])
    dist = np.linalg.norm(p - np.asarray(cam.eye), axis=-1)
    ground = (d < 1) & (np.abs(p[..., 2] - np.nan_to_num(h, nan=1e9)) < 0.5) & (p[..., 2] > 0.05) & (dist < reach)
    ii = np.stack(np.nonzero(ground), 1)
    pick = ii[np.random.default_rng(1).choice(len(ii), size=min(2500, len(ii)), replace=False)]
    pts = p[pick[:, 0], pick[:, 1]]
    gx, gy = np.gradient(terrain.heights, terrain.spacing)
    n = np.stack([-gx, -gy, np.ones_like(gx)], -1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    ij = np.clip(np.round((pts[:, :2] - np.asarray(terrain.origin)) / terrain.spacing).astype(int), 0,
                 terrain.heights.shape[0] - 1)
    facing = n[ij[:, 1], ij[:, 0]] @ sun > 0.25      # clearly sunward ground (the main pass lights it)
    lit, dark = _heightfield_sun(terrain, pts, sun)
    got = mask[pick[:, 0], pick[:, 1]]
    lit_ok = (got[facing & lit] > 0.5).mean()
    dark_ok = (got[facing & dark] < 0.5).mean()
    assert (facing & lit).sum() > 150 and (facing & dark).sum() >= min_dark
    assert lit_ok > 0.97, f"{1 - lit_ok:.1%} of sunlit ground reads shadowed (acne)"
    assert dark_ok > 0.85, f"{1 - dark_ok:.1%} of shadowed ground reads lit"


def test_capture_writes_cascade_layers_and_light_matrices(renderer, tmp_path):
    import json

    from atoll.api import write_capture

    frame = renderer.render(Settings(width=160, height=90, camera="beach"))
    write_capture(renderer, frame, tmp_path)
    report = json.loads((tmp_path / "frame.json").read_text())
    info = next(p for p in report["passes"] if p["name"] == "sun_shadows")["info"]
    assert info["splits_m"] == pytest.approx([0.25, 6, 18, 54, 162, 486])
    assert len(info["cascades"]) == 5 and np.shape(info["cascades"][0]["view_proj"]) == (4, 4)
    lamp = next(p for p in report["passes"] if p["name"] == "point_shadows")["info"]["lights"][0]
    assert np.shape(lamp["faces_view_proj"]) == (6, 4, 4)
    for k in range(5):
        assert (tmp_path / f"sun_shadow_maps.layer{k}.png").exists()
    for name in ("point_shadow_atlas", "terrain_vsm_moments", "terrain_vsm", "shadow_mask"):
        assert (tmp_path / f"{name}.png").exists()
    assert np.load(tmp_path / "sun_shadow_maps.npy").shape == (5, 1024, 1024, 1)


def test_main_pass_darkens_sunlight_by_the_mask(render):
    # The ocean off: the water drawn over the sea floor would hide the main pass's own pixels.
    frame, capture = render(camera="beach", time="16:30", disable=("ocean", "vegetation"))
    mask = capture("shadow_mask").astype(np.float64) / 255
    shadow = mask[..., 0]
    lit_hdr = capture("hdr_color")[..., :3].astype(np.float64).sum(-1)
    d = capture("linear_depth")[..., 0]
    frame2, capture2 = render(camera="beach", time="16:30", disable=("shadow_mask", "ocean", "vegetation"))
    plain = capture2("hdr_color")[..., :3].astype(np.float64).sum(-1)
    ground = d < 1
    # the mask's depth test rejects sky pixels: they keep the target's clear, lit
    assert (~ground).sum() > 500 and (mask[~ground] == 1).all()
    # "lit": every channel 1 (the sun and the lamps, which the hut now shadows near the beach)
    dark, lit = ground & (shadow < 0.05), ground & (mask.min(-1) > 0.999)
    assert dark.sum() > 500 and lit.sum() > 500
    brighter = plain[dark] > lit_hdr[dark] * 1.05   # sunward pixels lose their sun; others had none
    assert brighter.mean() > 0.3
    assert (lit_hdr[dark] <= plain[dark] * 1.001 + 1e-3).all(), "a shadow never adds light"
    same = np.isclose(lit_hdr[lit], plain[lit], rtol=2e-3, atol=1e-3)
    assert same.mean() > 0.999, "where the mask is 1 the main pass must not change"


def test_beach_lamp_lights_the_sand_at_night(render):
    from atoll.scene.scene import build_scene

    lamp = build_scene(1).lights[0]
    eye = (lamp.position[0] + 9.0, lamp.position[1] - 9.0, lamp.position[2] + 3.0)
    frame, capture = render(time="23:00", eye=eye, look_at=(lamp.position[0], lamp.position[1], lamp.position[2] - 2.4))
    hdr = capture("hdr_color")[..., :3].astype(np.float64).sum(-1)
    d = capture("linear_depth")[..., 0].astype(np.float64)
    cam = frame.camera
    p = np.asarray(cam.eye) + view_vectors(cam, W, H) * d[..., None]
    r = np.linalg.norm(p - np.asarray(lamp.position), axis=-1)
    ground = d < 1
    near, far = ground & (r < 4.0), ground & (r > lamp.radius + 2)
    assert near.sum() > 200 and far.sum() > 200
    assert np.median(hdr[near]) > 8 * np.median(hdr[far]), "the lamp should light the sand around it"
    assert np.median(capture("shadow_mask")[..., 1][near]) == 255, "the open sand by the lamp is unshadowed"



@pytest.mark.parametrize("disabled", [("sun_shadows",), ("point_shadows",), ("terrain_vsm",), ("shadow_mask",),
                                      ("sun_shadows", "point_shadows", "terrain_vsm")])
def test_each_shadow_pass_can_be_disabled(render, disabled):
    """The frame still renders; a disabled pass's maps and tables read as lit."""
    frame, capture = render(camera="beach", time="16:30", width=160, height=90, disable=disabled)
    assert np.isfinite(capture("hdr_color").astype(np.float32)).all()
    mask = capture("shadow_mask")
    if "shadow_mask" in disabled or {"sun_shadows", "terrain_vsm"} <= set(disabled):
        assert (mask[..., 0] == 255).all(), "no sun shadow maps: the sun's channel reads lit"
    if "sun_shadows" in disabled:
        assert (capture("sun_cascades") == 0).all() and (capture("sun_shadow_maps", 4) == 1.0).all()


def test_cascades_draw_only_the_plants_that_shadow_their_pixels(renderer):
    """sun_shadows.cull_receivers: toward a low sun the beach's near cascades look across the
    island; the plants whose shadow ends before the pixels a cascade serves are left out of it,
    and the mask is what drawing all of them gives."""
    def run(cull):
        renderer.render(Settings(width=160, height=90, camera="beach", time="17:30",
                                 params={"sun_shadows": {"cull_receivers": cull, "far_refresh": 5}}))
        return renderer.capture("shadow_mask"), renderer.ctx.get("vegetation_batches").report()

    all_mask, all_info = run(0)
    mask, info = run(1)
    every, culled = all_info["shadow_instances_per_view"], info["shadow_instances_per_view"]
    assert len(culled) == 5 and culled[4] == every[4], "the last cascade serves every pixel past it"
    assert culled[1] * 4 < every[1] and culled[2] < every[2], (culled, every)
    assert (mask == all_mask).all()


def test_far_cascades_standing_still_are_redrawn_in_turn(renderer):
    """sun_shadows.far_refresh: with the camera and the sun still, cascades 3 and 4 are redrawn
    one a frame and the mask stays what a full redraw gives; a moved camera, or the pass back
    from being disabled, redraws every cascade. Likewise the lamps' atlas is kept while nothing
    it depends on moves, and equals a full redraw."""
    def skipped():
        return next(p for p in renderer.graph.passes if p.name == "sun_shadows").skipped

    def lamps_kept():
        return next(p for p in renderer.graph.passes if p.name == "point_shadows").kept

    # static casters only (no wind), so a kept layer must equal a redrawn one exactly
    still = Settings(width=160, height=90, camera="beach", time="16:30", disable=("vegetation",))
    renderer.render(Settings(width=160, height=90, camera="summit", time="16:30", disable=("vegetation",)))
    renderer.render(still)
    assert skipped() == [] and not lamps_kept(), "a moved camera redraws every cascade and the lamps' atlas"
    first, atlas = renderer.capture("shadow_mask"), renderer.capture("point_shadow_atlas")
    kept = []
    for _ in range(2):
        renderer.render(still)
        kept.append(list(skipped()))
        assert lamps_kept()
        assert (renderer.capture("shadow_mask") == first).all()
    assert sorted(kept) == [[3], [4]], kept
    assert (renderer.capture("point_shadow_atlas") == atlas).all()
    renderer.render(Settings(width=160, height=90, camera="beach", time="16:30",
                             disable=("vegetation", "sun_shadows", "point_shadows")))
    renderer.render(still)
    assert skipped() == [] and not lamps_kept(), "the maps were cleared while the passes were off"
    assert (renderer.capture("shadow_mask") == first).all()
    assert (renderer.capture("point_shadow_atlas") == atlas).all()
    full = renderer.render(Settings(width=160, height=90, camera="beach", time="16:30", disable=("vegetation",),
                                    params={"sun_shadows": {"far_refresh": 5}}))
    assert skipped() == [] and full is not None
