"""SSAO, its leak-correcting blur and Terrain AO, on the real adapter with crafted inputs.

SSAO runs alone on synthetic linear-depth buffers (walls, creases, edges) and is compared with a
numpy version of the same formulas; the blur runs alone on a crafted raw buffer; Terrain AO runs
after the real z-prepass over the island with crafted extra geometry (horizontal plates under the
canopy, a "weapon" in front of the camera) and is compared with numpy from TerrainInfo.
"""

from __future__ import annotations


import numpy as np
import pytest

from atoll.api import Settings, run_passes, write_capture
from atoll.passes.ssao.ssao import SsaoPass
from atoll.passes.ssao_blur.ssao_blur import SsaoBlurPass
from atoll.passes.terrain_ao.terrain_ao import TerrainAoPass
from atoll.passes.zprepass.zprepass import ZPrepass
from atoll.draw.terrain import TerrainDrawable, sea_mesh, upload_mesh
from atoll.scene import terrain_info as ti
from atoll.scene.camera import Camera
from atoll.scene.scene import SEA_EXTENT, build_scene
from atoll.scene.terrain import VERTEX_DTYPE
from conftest import view_vectors

W, H = 320, 180
FAR = 8000.0
import atoll.passes.ssao.ssao as SSAO
import atoll.passes.terrain_ao.terrain_ao as TAO
BOX_HEIGHT = TAO.TerrainAoPass().defaults()["box_height"]


# -- SSAO: crafted depth -----------------------------------------------------------------------

def _camera() -> Camera:
    return Camera((0.0, 0.0, 0.0), (0.0, 1.0, 0.0), aspect=W / H, far=FAR)


def _planes_depth(kind: str) -> np.ndarray:
    """Linear depth of the two planes y = 10 -+ x (45 degrees to the view, meeting 10 m ahead in a
    vertical crease at the screen's centre column): concave keeps the nearer, convex the farther."""
    v = view_vectors(_camera(), W, H)
    da = 10.0 / np.where(v[..., 0] + v[..., 1] > 0, v[..., 0] + v[..., 1], np.nan)
    db = 10.0 / np.where(v[..., 1] - v[..., 0] > 0, v[..., 1] - v[..., 0], np.nan)
    d = np.fmin(da, db) if kind == "concave" else np.fmax(da, db)
    return np.nan_to_num(d, nan=1.0).clip(max=1.0).astype(np.float32)


def _ssao(renderer, depth, params=None, blur=True):
    """Raw (at ssao.scale, full size unless params say otherwise) and blurred AO of a crafted depth."""
    passes = [SsaoPass()] + ([SsaoBlurPass()] if blur else [])
    g = run_passes(renderer, passes, {"linear_depth": (depth, "r32float")},
                   Settings(params={"ssao": {"scale": 1.0, **(params or {})}}), camera=_camera())
    raw = g.capture("ssao_raw")[..., 0] / 255.0
    return raw, (g.capture("ao")[..., 0] / 255.0 if blur else None)


def screen_pixels(n_raw: int, n: int) -> np.ndarray:
    """The screen pixel each raw texel stands for along one axis (ssao.wgsl screen_pixel)."""
    return np.minimum(np.floor((np.arange(n_raw) + 0.5) * n / n_raw).astype(np.int64), n - 1)


def ssao_numpy(depth: np.ndarray, far: float, amount=1.0, bias=0.075, radius=1.0, radius_z=1.0, taps=16,
               filtered=True, scale=1.0):
    """The SSAO formulas of crysis-techniques.md section 2, as the pass runs them, per raw texel
    (`scale` of the screen; each stands for one screen pixel, its rotation by its own index)."""
    full = depth.astype(np.float64)
    h, w = full.shape
    h2, w2 = round(h * 0.5), round(w * 0.5)
    jj = np.minimum(2 * np.arange(h2)[:, None, None, None] + np.array([0, 1])[None, None, :, None], h - 1)
    ii = np.minimum(2 * np.arange(w2)[None, :, None, None] + np.array([0, 1])[None, None, None, :], w - 1)
    small = full[jj, ii].mean(axis=(2, 3))                             # 2x2 mean, edge clamped
    py, px = screen_pixels(round(h * scale), h), screen_pixels(round(w * scale), w)
    d = full[np.ix_(py, px)]
    y, x = np.mgrid[0:len(py), 0:len(px)]
    uv = np.stack([(px[x] + 0.5) / w, (py[y] + 0.5) / h], -1)
    dm = d * far
    s = np.stack([np.full_like(d, radius), np.full_like(d, radius), np.full_like(d, radius_z)], -1)
    s = s * (np.clip(dm / 5.3, 0, 1) * (1 + dm / 8))[..., None]
    range_scale = far / s[..., 2] * 0.85
    s[..., :2] /= dm[..., None]
    s[..., 2] *= 2 / far
    softness = 64 / s[..., 2]
    r = SSAO.ROTATIONS[(y & 3) * 4 + (x & 3)]

    def sample(p):
        size = np.array([w2, h2])
        if not filtered:                                             # nearest texel, clamped
            t = np.clip(np.floor(p * size).astype(np.int64), 0, size - 1)
            return small[t[..., 1], t[..., 0]]
        q = p * size - 0.5                                           # bilinear, clamp to edge
        i0 = np.floor(q).astype(np.int64)
        f = q - i0
        a = lambda di, dj: small[np.clip(i0[..., 1] + dj, 0, h2 - 1), np.clip(i0[..., 0] + di, 0, w2 - 1)]  # noqa: E731
        fx, fy = f[..., 0], f[..., 1]
        return (a(0, 0) * (1 - fx) + a(1, 0) * fx) * (1 - fy) + (a(0, 1) * (1 - fx) + a(1, 1) * fx) * fy

    def tap(offset):
        delta = d - (sample(uv + offset[..., :2]) + offset[..., 2])
        xs = delta * range_scale
        invalid = (np.clip(np.abs(xs), 0, 1) + np.clip(xs, 0, 1)) / 2
        access = np.clip(-delta * softness, 0, 1)
        return access + (0.55 - access) * invalid

    total = np.zeros_like(d)
    for k in SSAO.KERNEL:
        o = (k - 2 * r * (r @ k)[..., None]) * s
        total += tap(o)
        if taps == 16:
            total += tap(o * 0.5)
    ao = np.clip(0.9 + (2 * total / taps - bias - 0.9) * amount, 0, 1)
    return np.where(d >= 1.0, 1.0, ao)


def test_flat_wall_is_uniform_and_near_its_expected_value(renderer):
    wall = np.full((H, W), 10.0 / FAR, np.float32)
    raw16, ao16 = _ssao(renderer, wall)
    raw8, _ = _ssao(renderer, wall, {"taps": 8})
    inner = (slice(8, -8), slice(8, -8))
    # crysis-techniques.md: before bias the raw mean is 0.84 (16 taps) / 0.91 (8 taps); bias 0.075.
    assert abs(raw16[inner].mean() - (0.84 - 0.075)) < 0.02
    assert abs(raw8[inner].mean() - (0.91 - 0.075)) < 0.02
    assert 0.72 <= ao16[inner].mean() <= 0.86
    assert ao16[inner].std() < 0.01, "the blurred wall is uniform"


def test_concave_crease_darkens_near_the_edge_and_recovers(renderer):
    flat = _ssao(renderer, np.full((H, W), 10.0 / FAR, np.float32))[1][60:120, 40:-40].mean()
    _, ao = _ssao(renderer, _planes_depth("concave"))
    rows = ao[60:120]
    c = W // 2
    near = rows[:, c - 3:c + 3].mean()
    away = np.r_[rows[:, c - 100:c - 60].ravel(), rows[:, c + 60:c + 100].ravel()].mean()
    assert near < flat - 0.1, (near, flat)
    assert away > near + 0.1 and abs(away - flat) < 0.08, (away, near, flat)
    # Recovers monotonically (in 8-pixel steps) going away from the crease.
    profile = [rows[:, c + k:c + k + 8].mean() for k in range(0, 48, 8)]
    assert all(b >= a - 0.01 for a, b in zip(profile, profile[1:])), profile


def test_convex_edge_is_not_darker_than_the_flat_wall(renderer):
    flat = _ssao(renderer, np.full((H, W), 10.0 / FAR, np.float32))[1][60:120, 40:-40].mean()
    _, ao = _ssao(renderer, _planes_depth("convex"))
    c = W // 2
    assert ao[60:120, c - 4:c + 4].mean() >= flat - 0.02


def test_noise_repeats_every_4_pixels_and_the_blur_removes_it(renderer):
    wall = np.full((H, W), 10.0 / FAR, np.float32)
    raw, ao = _ssao(renderer, wall)
    inner = raw[16:-16, 16:-16]
    assert np.allclose(inner[:-4], inner[4:], atol=1e-6) and np.allclose(inner[:, :-4], inner[:, 4:], atol=1e-6)
    assert inner[:4, :4].std() > 0.05, "within one period the 16 rotations differ"
    assert ao[16:-16, 16:-16].std() < 0.1 * inner.std(), "the blur removes the pattern"


@pytest.mark.parametrize("filtered, scale", [(1, 1.0), (0, 1.0), (1, 0.5)])
def test_raw_ssao_matches_numpy(renderer, filtered, scale):
    if filtered and not renderer.gpu.has("float32-filterable"):
        pytest.skip("no float32-filterable: the pass takes nearest texels")
    depth = _planes_depth("concave")
    depth[100:150, 40:120] = 4.0 / FAR      # a foreground block in front of the crease
    depth[:20] = 1.0                          # sky along the top
    raw, _ = _ssao(renderer, depth, {"filtered": filtered, "scale": scale}, blur=False)
    assert raw.shape == (round(H * scale), round(W * scale))
    ref = ssao_numpy(depth, FAR, filtered=bool(filtered), scale=scale)
    err = np.abs(raw - ref)
    # On lavapipe all pixels agree within 8-bit rounding. Allowed: float32 vs float64 and a sampler's
    # sub-texel precision (8 bits on many GPUs) can flip a ray end lying right at a surface (the
    # depth test ramps over 1/32 of the radius); one tap of 16 moves the result by at most 2/16.
    assert np.mean(err <= 0.5 / 255 + 1e-4) > 0.995, f"{np.mean(err > 0.5 / 255 + 1e-4):.4f} of pixels differ"
    assert err.max() <= 0.13
    assert (raw[:round(20 * scale) - 1] == 1.0).all(), "sky reads 1"


def test_raw_target_carries_the_centre_depth_for_the_blur(renderer):
    """At the default half size: each raw texel holds the depth of the screen pixel it stands for."""
    depth = _planes_depth("concave")
    depth[:20] = 1.0
    g = run_passes(renderer, [SsaoPass()], {"linear_depth": (depth, "r32float")}, camera=_camera())
    _, stored = unpack_raw(g.capture("ssao_raw"))
    assert stored.shape == (H // 2, W // 2)
    want = depth[np.ix_(screen_pixels(H // 2, H), screen_pixels(W // 2, W))]
    assert np.abs(stored - want).max() <= 0.6 / 16777215 + 1e-7 * depth.max()


def test_foreground_object_does_not_darken_the_background(renderer):
    # A near block (4 m) over a far wall (60 m): the wall beside the block keeps its flat value
    # (no halo: out-of-range taps count 0.55, near ones lose range twice as fast).
    depth = np.full((H, W), 60.0 / FAR, np.float32)
    depth[60:120, 120:200] = 4.0 / FAR
    _, ao = _ssao(renderer, depth)
    far_wall = ao[10:40, 10:100].mean()
    beside = np.r_[ao[60:120, 104:118].ravel(), ao[60:120, 202:216].ravel(), ao[44:58, 120:200].ravel()]
    assert beside.min() >= far_wall - 0.05, (beside.min(), far_wall)


def pack_raw(ao: np.ndarray, depth: np.ndarray) -> np.ndarray:
    """ssao_raw's layout (rgba8unorm): R = AO, G B A = depth as 24-bit fixed point, high byte first."""
    q = np.round(np.clip(depth, 0, 1) * 16777215).astype(np.int64)
    return np.stack([np.round(ao * 255), q >> 16, (q >> 8) & 255, q & 255], -1).astype(np.uint8)


def unpack_raw(raw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    b = raw.astype(np.int64)
    return b[..., 0] / 255.0, (b[..., 1] * 65536 + b[..., 2] * 256 + b[..., 3]) / 16777215.0


def blur_numpy(raw: np.ndarray, depth: np.ndarray | None = None, falloff: float = 35.0) -> np.ndarray:
    """The blur's maths per screen pixel: a 4x4 window of raw texels (pixels -2..+1 when the raw
    is full size, else the 4 texels around the pixel each way), weights by the depth difference
    from the pixel's plane (its linear depth `depth`, slopes from the smoother side of each axis)
    relative to its depth; a window wholly across an edge takes the nearest raw texel."""
    a, dr = unpack_raw(raw)
    d = dr if depth is None else depth.astype(np.float64)
    h, w = d.shape
    rh, rw = a.shape
    y, x = np.mgrid[0:h, 0:w]

    def at(dy, dx):
        return d[np.clip(y + dy, 0, h - 1), np.clip(x + dx, 0, w - 1)]

    def one_sided(before, after):
        back, fwd = d - before, after - d
        return np.where(np.abs(back) < np.abs(fwd), back, fwd)

    gx, gy = one_sided(at(0, -1), at(0, 1)), one_sided(at(-1, 0), at(1, 0))
    ky, kx = rh / h, rw / w
    qy, qx = (y + 0.5) * ky - 0.5, (x + 0.5) * kx - 0.5
    same = (rh, rw) == (h, w)
    fy, fx = (y - 2, x - 2) if same else (np.floor(qy).astype(np.int64) - 1, np.floor(qx).astype(np.int64) - 1)
    total, weight = np.zeros_like(d), np.zeros_like(d)
    for oy in range(4):
        for ox in range(4):
            ty, tx = fy + oy, fx + ox
            yy, xx = np.clip(ty, 0, rh - 1), np.clip(tx, 0, rw - 1)
            sy, sx = np.floor((ty + 0.5) / ky), np.floor((tx + 0.5) / kx)   # the pixel the texel stands for
            wgt = np.clip(1 - falloff * np.abs(dr[yy, xx] - (d + (sx - x) * gx + (sy - y) * gy)) / d, 0, 1)
            total += wgt * a[yy, xx]
            weight += wgt
    nearest = a[np.clip(np.round(qy).astype(np.int64), 0, rh - 1), np.clip(np.round(qx).astype(np.int64), 0, rw - 1)]
    out = np.where(weight > 1e-3, total / np.maximum(weight, 1e-9), nearest)
    return np.where(d >= 1.0, 1.0, out)


@pytest.mark.parametrize("scale", [1.0, 0.5])
def test_blur_matches_numpy_and_never_leaks_across_a_depth_edge(renderer, scale):
    """Full size: the CE5-style 4x4 blur. Half size (ssao.scale 0.5): the same window over the raw
    texels around each pixel, weighed against the pixel's own depth (the upsample keeps the edge)."""
    rng = np.random.default_rng(11)
    ao = rng.uniform(0.0, 1.0, (H, W))
    depth = np.full((H, W), 50.0 / FAR)
    depth[:, : W // 2] = 5.0 / FAR                                   # foreground on the left half
    ao[:, : W // 2] = rng.uniform(0.0, 0.3, (H, W // 2))             # dark foreground
    ao[:, W // 2:] = rng.uniform(0.7, 1.0, (H, W - W // 2))          # light background
    depth[H // 2:, W // 2:] *= 1.0 + 0.02 * np.arange(H - H // 2)[:, None]   # a grazing plane's rows
    depth[:10] = 1.0
    pick = np.ix_(screen_pixels(round(H * scale), H), screen_pixels(round(W * scale), W))
    raw = pack_raw(ao[pick], depth[pick])                           # what the SSAO pass leaves
    g = run_passes(renderer, [SsaoBlurPass()], {"linear_depth": (depth.astype(np.float32), "r32float"),
                                                "ssao_raw": (raw, "rgba8unorm")}, scales={"ssao_raw": scale})
    out = g.capture("ao").astype(np.float64) / 255
    assert out.shape[:2] == (H, W)
    assert np.abs(out[..., 0] - blur_numpy(raw, depth)).max() <= 1 / 255 + 1e-3
    assert (out[..., 1:] == 1.0).all(), "G, B, A start open (1)"
    edge_bg = out[10:, W // 2:W // 2 + 2, 0]
    assert edge_bg.min() >= 0.7 - 1 / 255, "the background beside the edge takes no foreground AO"
    assert out[10:, W // 2 - 2:W // 2, 0].max() <= 0.3 + 1 / 255



@pytest.mark.parametrize("scale", [1.0, 0.5])
def test_blur_matches_numpy_at_an_odd_size(renderer, scale):
    """The blur runs one invocation per 2x2 block of pixels: at an odd size the last column and
    row (half blocks) must still be written, each pixel from its own window."""
    h, w = 17, 33   # 16 + 1, 32 + 1: the last row and column are a block of their own
    rng = np.random.default_rng(5)
    ao = rng.uniform(0.0, 1.0, (h, w))
    depth = np.where(np.arange(w)[None, :] < 17, 5.0 / FAR, 50.0 / FAR) * (1.0 + 0.01 * np.arange(h)[:, None])
    depth[:3] = 1.0
    pick = np.ix_(screen_pixels(round(h * scale), h), screen_pixels(round(w * scale), w))
    raw = pack_raw(ao[pick], depth[pick])
    g = run_passes(renderer, [SsaoBlurPass()], {"linear_depth": (depth.astype(np.float32), "r32float"),
                                                "ssao_raw": (raw, "rgba8unorm")}, scales={"ssao_raw": scale})
    out = g.capture("ao").astype(np.float64) / 255
    assert np.abs(out[..., 0] - blur_numpy(raw, depth)).max() <= 1 / 255 + 1e-3

# -- Terrain AO ---------------------------------------------------------------------------------

def _plates(centres_heights, half: float = 1.5, normal=(0, 0, 1)) -> tuple[np.ndarray, np.ndarray]:
    """Double-sided horizontal squares (x, y, z) of side 2*half: crafted geometry for the prepass."""
    v = np.zeros(4 * len(centres_heights), VERTEX_DTYPE)
    idx = []
    for n, (x, y, z) in enumerate(centres_heights):
        v["position"][4 * n:4 * n + 4] = [(x - half, y - half, z), (x + half, y - half, z),
                                          (x + half, y + half, z), (x - half, y + half, z)]
        b = 4 * n
        idx += [b, b + 1, b + 2, b, b + 2, b + 3, b, b + 2, b + 1, b, b + 3, b + 2]
    v["normal"] = normal
    v["material"] = (0, 255, 0, 0)
    return v, np.array(idx, np.uint32)


def _quad(corners) -> tuple[np.ndarray, np.ndarray]:
    v = np.zeros(4, VERTEX_DTYPE)
    v["position"] = corners
    v["normal"] = (0, 0, 1)
    v["material"] = (0, 0, 255, 0)
    return v, np.array([0, 1, 2, 0, 2, 3, 0, 2, 1, 0, 3, 2], np.uint32)


@pytest.fixture(scope="module")
def island_scene():
    return build_scene(1)


@pytest.fixture(scope="module")
def terrain_mesh(renderer, island_scene):
    t = island_scene.terrain
    return upload_mesh(renderer.gpu.device, t.vertices, t.indices, "test-terrain")


def _terrain_ao(renderer, scene, terrain_mesh, extra, camera, params=None, size=(W, H)):
    """Feed an open AO target, then the real z-prepass (terrain + `extra` mesh) and Terrain AO."""
    mesh = upload_mesh(renderer.gpu.device, *extra, "test-extra")
    ones = np.full((size[1], size[0], 4), 255, np.uint8)
    g = run_passes(renderer, [ZPrepass(), TerrainAoPass()],
                   {"ao": (ones, "rgba8unorm")}, Settings(params={"terrain_ao": params or {}}),
                   camera=camera, scene=scene, terrain=TerrainDrawable(terrain_mesh, mesh))
    return g


def _grove(scene):
    """A flat spot under a closed palm canopy (from the same density rule the bake used)."""
    t = scene.terrain
    m = ti.static_maps(t)
    ok = (m["veg_height"] > 10.5) & (t.normals[..., 2] > 0.97)
    j, i = np.argwhere(ok)[len(np.argwhere(ok)) // 2]
    x, y = t.origin[0] + i * t.spacing, t.origin[1] + j * t.spacing
    return float(x), float(y), float(t.height_at(x, y))


def _patch_arrays(scene):
    p = scene.terrain.patches
    return np.array([q.aabb_min for q in p]), np.array([q.aabb_max for q in p])


def _sample_info(scene, k, x, y) -> tuple[np.ndarray, np.ndarray]:
    """numpy of the shader's bilinear TerrainInfo0/1 lookup, patch k (per point) at world (x, y)."""
    info = scene.terrain.info
    lo, hi = _patch_arrays(scene)
    k = np.asarray(k)
    uv = np.clip((np.stack([x, y], -1) - lo[k, :2]) / (hi[k, :1] - lo[k, :1]), 0, 1)
    t = info.tiles[k] + uv * (ti.TILE - 1)
    i0 = np.clip(np.floor(t).astype(np.int64), 0, ti.ATLAS - 2)
    f = t - i0
    out = []
    for atlas in (info.info0.astype(np.float64) / 255, info.info1.astype(np.float64)):
        a = lambda di, dj: atlas[i0[..., 1] + dj, i0[..., 0] + di]  # noqa: E731
        fx, fy = f[..., :1], f[..., 1:]
        out.append((a(0, 0) * (1 - fx) + a(1, 0) * fx) * (1 - fy) + (a(0, 1) * (1 - fx) + a(1, 1) * fx) * fy)
    return out[0], out[1]


def _patch_at(scene, x, y) -> np.ndarray:
    t = scene.terrain
    grid = np.full((16, 16), -1)
    for k, p in enumerate(t.patches):
        b, c = p.i0 // 64, p.cells // 64
        grid[p.j0 // 64:p.j0 // 64 + c, b:b + c] = k
    i = np.clip(((np.asarray(x) - t.origin[0]) // 64).astype(int), 0, 15)
    j = np.clip(((np.asarray(y) - t.origin[1]) // 64).astype(int), 0, 15)
    return grid[j, i]


def _expected_g(scene, k, world, dist_m, params):
    lo, hi = _patch_arrays(scene)
    s0, s1 = _sample_info(scene, k, world[..., 0], world[..., 1])
    zt = s1[..., 3] * (hi[k, 2] - lo[k, 2]) + lo[k, 2]
    zv = zt + ti.VEG_UNIT_M * s1[..., 1]
    return ti.shade_terrain_ao(world[..., 2], zt, zv, s0[..., 3], dist_m, params["canopy_darkening"],
                               params["fade_distance"], params["strength"])


def test_terrain_ao_under_the_canopy_darker_the_deeper_and_open_above(renderer, island_scene, terrain_mesh):
    x, y, zt = _grove(island_scene)
    cam = Camera((x, y + 0.5, zt + 60.0), (x, y, zt), aspect=W / H, far=FAR)
    params = dict(TAO.TerrainAoPass().defaults())
    k = int(_patch_at(island_scene, x, y))
    values = {}
    for above in (13.0, 8.0, 5.0, 2.5):   # canopy top is about 11 m above the ground here
        g = _terrain_ao(renderer, island_scene, terrain_mesh, _plates([(x, y, zt + above)]), cam)
        centre = (slice(H // 2 - 2, H // 2 + 2), slice(W // 2 - 2, W // 2 + 2))
        top = island_scene.terrain.patches[k].aabb_max[2] + g.passes[-1].reach[k]   # where its AO turns open
        marked = g.capture("terrain_ao_mask")[centre] == 255
        if zt + above < top:
            assert marked.all(), "the plate is inside the patch box"
        else:   # over the canopy the box has ended: nothing there to darken
            assert above == 13.0 and not marked.any()
        values[above] = g.capture("ao")[centre][..., 1].mean() / 255
        dist = g.capture("linear_depth")[centre][..., 0].mean() * FAR
        ref = _expected_g(island_scene, k, np.array([x, y, zt + above]), dist, params)
        assert abs(values[above] - ref) < 0.02, (above, values[above], ref)
    assert values[13.0] == 1.0, "above the canopy: open"
    assert values[8.0] < 1.0 and values[8.0] > values[5.0] > values[2.5], values


def test_terrain_ao_fades_out_beyond_the_fade_distance(renderer, island_scene, terrain_mesh):
    x, y, zt = _grove(island_scene)
    cam = Camera((x, y + 0.5, zt + 60.0), (x, y, zt), aspect=W / H, far=FAR)
    plate = _plates([(x, y, zt + 4.0)])
    centre = (slice(H // 2 - 2, H // 2 + 2), slice(W // 2 - 2, W // 2 + 2))
    near = _terrain_ao(renderer, island_scene, terrain_mesh, plate, cam).capture("ao")[centre][..., 1]
    faded = _terrain_ao(renderer, island_scene, terrain_mesh, plate, cam,
                        {"fade_distance": 40.0}).capture("ao")[centre][..., 1]   # the plate is 56 m away
    assert near.max() < 255 * 0.9
    assert (faded == 255).all()


@pytest.mark.parametrize("batched", [0, 1])
def test_weapon_in_front_of_the_patch_boxes_is_not_marked(renderer, island_scene, terrain_mesh, batched):
    cam = island_scene.camera("overview", aspect=W / H)
    top = max(p.aabb_max[2] for p in island_scene.terrain.patches) + BOX_HEIGHT
    assert cam.eye[2] > top, "the camera is outside every box"
    r, u, f = cam.basis()
    e = np.asarray(cam.eye)
    c = e + 1.5 * f + 0.45 * r - 0.2 * u          # lower right, 1.5 m ahead: the weapon
    quad = _quad([c - 0.3 * r - 0.2 * u, c + 0.3 * r - 0.2 * u, c + 0.3 * r + 0.2 * u, c - 0.3 * r + 0.2 * u])
    g = _terrain_ao(renderer, island_scene, terrain_mesh, quad, cam, {"batched": batched})
    d = g.capture("linear_depth")[..., 0] * FAR
    mask = g.capture("terrain_ao_mask")[..., 0]
    weapon = d < 3.0
    assert weapon.sum() > 500
    assert (mask[weapon] == 0).all(), "the weapon is in front of the boxes' front faces: reset to 0"
    assert (g.capture("ao")[weapon][..., 1] == 255).all()
    z = cam.eye[2] + view_vectors(cam, W, H)[..., 2] * g.capture("linear_depth")[..., 0]
    land = (d > 3.0) & (d < FAR) & (z > 0.0)
    assert land.sum() > 5000 and (mask[land] == 255).mean() > 0.98, "the island behind it is marked"


@pytest.mark.parametrize("batched", [0, 1])
def test_stencil_mask_and_terrain_ao_match_numpy_on_the_island(renderer, island_scene, terrain_mesh, batched):
    """Patch by patch and batched (one instanced draw of boxes counting in the stencil, one of
    rectangles): the same mask and the same G where the surface lies inside a drawn box."""
    cam = island_scene.camera("beach", aspect=W / H)
    sea = sea_mesh(SEA_EXTENT)
    g = _terrain_ao(renderer, island_scene, terrain_mesh, sea, cam, {"batched": batched})
    d = g.capture("linear_depth")[..., 0].astype(np.float64)
    mask = g.capture("terrain_ao_mask")[..., 0] == 255
    ao_g = g.capture("ao")[..., 1] / 255
    world = np.asarray(cam.eye) + view_vectors(cam, W, H) * d[..., None]
    k = _patch_at(island_scene, world[..., 0], world[..., 1])
    drawn = set(g.passes[-1].patches_drawn(g.ctx))
    p = island_scene.terrain.patches
    lo = np.array([p[i].aabb_min[2] for i in range(len(p))])[k]
    tall = np.array([p[i].aabb_max[2] for i in range(len(p))])[k] + BOX_HEIGHT
    # each box reaches only where its AO turns open (over its canopy, 2 m over its ground)
    hi = np.minimum(tall, (np.array([p[i].aabb_max[2] for i in range(len(p))]) + g.passes[-1].reach)[k])
    inside = (d < 1.0) & np.isin(k, list(drawn)) & (world[..., 2] >= lo) & (world[..., 2] <= hi)
    assert mask.sum() > 0.2 * (d < 1.0).sum()
    assert (mask == inside).mean() > 0.995, "the stencil marks exactly where the surface is inside a drawn box"
    assert (ao_g[~mask] == 1.0).all(), "outside the mask G stays open"
    params = dict(TAO.TerrainAoPass().defaults())
    # where the boxes stop short of box_height, the AO is open at every texel of the patch's tile
    info, reach = island_scene.terrain.info, g.passes[-1].reach
    for i, q in enumerate(p):
        tx, ty = info.tiles[i]
        t = info.info1[ty:ty + ti.TILE, tx:tx + ti.TILE].astype(np.float64)
        zt = t[..., 3] * (q.aabb_max[2] - q.aabb_min[2]) + q.aabb_min[2]
        top = np.full(zt.shape, q.aabb_max[2] + reach[i])
        a = ti.shade_terrain_ao(top, zt, zt + ti.VEG_UNIT_M * t[..., 1], info.info0[ty:ty + ti.TILE, tx:tx + ti.TILE, 3] / 255,
                             0.0, params["canopy_darkening"], params["fade_distance"])
        assert (a == 1.0).all(), f"patch {i}: AO below 1 at its box's top"
    ref = _expected_g(island_scene, k[mask], world[mask], d[mask] * FAR, params)
    err = np.abs(ao_g[mask] - ref)
    assert (ao_g >= 0).all() and (ao_g <= 1).all() and (ref >= 0).all() and (ref <= 1).all()
    assert ao_g[mask].min() < 0.9, "the view holds some terrain AO"
    assert (err < 0.02).mean() > 0.99, f"{(err >= 0.02).mean():.4f} of pixels differ from numpy"


# -- the frame ----------------------------------------------------------------------------------

@pytest.mark.parametrize("disabled", [("ssao",), ("ssao_blur",), ("terrain_ao",), ("ssao", "ssao_blur", "terrain_ao")])
def test_each_ao_pass_can_be_disabled_and_the_frame_renders(render, disabled):
    frame, capture = render(camera="beach", disable=disabled)
    ao = capture("ao")
    img = frame.image[..., :3]
    assert img.mean() > 30 and np.isfinite(capture("hdr_color").astype(np.float32)).all()
    if {"ssao", "ssao_blur"} & set(disabled):
        assert (ao[..., 0] == 255).all(), "SSAO off: R = 1"
    if "terrain_ao" in disabled:
        assert (ao[..., 1] == 255).all(), "Terrain AO off: G = 1"
        assert (capture("terrain_ao_mask") == 0).all()


def test_main_pass_darkens_only_where_ao_is_below_one(render):
    # The ocean off in both: its refraction draws neighbouring pixels (whose AO differs) over the floor.
    lit, capture = render(camera="beach", disable=("ocean",))
    ao = capture("ao")
    hdr = capture("hdr_color")[..., :3].astype(np.float32)
    geometry = capture("linear_depth")[..., 0] < 1.0
    _, capture_off = render(camera="beach", disable=("ocean", "ssao", "ssao_blur", "terrain_ao"))
    hdr_off = capture_off("hdr_color")[..., :3].astype(np.float32)
    occ = np.minimum(ao[..., 0], ao[..., 1])
    open_ = geometry & (occ == 255)
    dark = geometry & (occ < 128)
    assert dark.sum() > 50
    assert np.allclose(hdr[open_], hdr_off[open_], rtol=2e-3, atol=1e-4)
    assert (hdr[dark].sum(-1) < hdr_off[dark].sum(-1)).all()


def test_capture_holds_the_ao_buffers(renderer, render, tmp_path):
    frame, _ = render(camera="beach")
    write_capture(renderer, frame, tmp_path)
    for name in ("ssao_raw", "ao", "ao_depth", "terrain_info0", "terrain_info1", "terrain_ao_mask"):
        assert (tmp_path / f"{name}.npy").exists() and (tmp_path / f"{name}.png").exists(), name
    info1 = np.load(tmp_path / "terrain_info1.npy")
    assert info1.shape == (ti.ATLAS, ti.ATLAS, 4) and info1[..., 1].max() > 0.2   # canopies ~11 m / 32 m
