"""The island and the sun: generation from a seed, patches and AABBs, solar geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from atoll.errors import UsageError
from atoll.scene.camera import Camera
from atoll.scene.scene import island
from atoll.scene.sun import Sun, parse_time


@pytest.fixture(scope="module")
def terrain():
    return island(1)


def test_island_size_and_spacing(terrain):
    assert terrain.size_m >= 1000 and terrain.spacing <= 1.0
    h = terrain.heights
    assert h[0].max() < 0 and h[-1].max() < 0 and h[:, 0].max() < 0 and h[:, -1].max() < 0, "sea all around"
    land = (h > 0).mean()
    assert 0.15 < land < 0.7


def test_island_has_beaches_hills_and_a_cliff(terrain):
    h, n, m = terrain.heights, terrain.normals, terrain.materials
    sand = (m[..., 0] > 128) & (h > 0)
    assert sand.mean() > 0.005, "beaches"
    assert h.max() > 60, "hills"
    slope_deg = np.degrees(np.arccos(np.clip(n[..., 2], -1, 1)))
    assert (slope_deg[h > 2] > 55).sum() > 500, "a cliff"
    assert ((m[..., 2] > 128) == (m[..., 2] > 128)).all()
    assert (m[..., 2][slope_deg > 55] > 128).mean() > 0.9, "steep ground is rock"
    assert np.abs(m[..., :3].astype(int).sum(-1) - 255).max() <= 2


def test_patches_tile_the_grid_once_with_true_aabbs(terrain):
    cells = terrain.heights.shape[0] - 1
    cover = np.zeros((cells, cells), int)
    for p in terrain.patches:
        cover[p.j0:p.j0 + p.cells, p.i0:p.i0 + p.cells] += 1
        block = terrain.heights[p.j0:p.j0 + p.cells + 1, p.i0:p.i0 + p.cells + 1]
        assert p.aabb_min[2] == pytest.approx(block.min()) and p.aabb_max[2] == pytest.approx(block.max())
        assert p.aabb_max[0] - p.aabb_min[0] == p.cells * terrain.spacing
    assert (cover == 1).all()
    assert len({p.cells for p in terrain.patches}) >= 2, "patches of several sizes"


def test_generation_is_deterministic_and_seeded():
    from atoll.scene.terrain import island_heights

    a, _ = island_heights(5, 257, 4.0)
    b, _ = island_heights(5, 257, 4.0)
    c, _ = island_heights(6, 257, 4.0)
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_frustum_culling_and_lod(terrain):
    cam = Camera((0.0, -300.0, 30.0), (0.0, 0.0, 20.0))
    draws = terrain.select_draws(cam.eye, cam.frustum_planes())
    assert 0 < len(draws) < len(terrain.patches)
    behind = Camera((0.0, -300.0, 30.0), (0.0, -1000.0, 20.0))  # looking away from the island
    assert len(terrain.select_draws(behind.eye, behind.frustum_planes())) < len(draws)
    # Level of detail: the patch under the camera at full resolution, far ones coarser.
    by_range = {r: p for p in terrain.patches for r in p.lod_ranges}
    levels = {by_range[d].lod_ranges.index(d) for d in draws}
    near = next(p for p in terrain.patches if p.aabb_min[0] <= 0 < p.aabb_max[0] and p.aabb_min[1] <= -300 < p.aabb_max[1])
    assert near.lod_ranges[0] in draws
    assert max(levels) >= 3


def test_select_draws_kept_halves_match_a_fresh_selection(terrain):
    """The frustum test kept per planes and the LOD levels kept per eye answer what one
    uncached selection would: views sharing planes or an eye, in any order."""
    from atoll.scene.terrain import Terrain

    cams = [Camera((x, -300.0, 30.0), (0.0, 0.0, 20.0)) for x in (0.0, 40.0)]
    views = [(c.eye, c.frustum_planes()) for c in cams] + [(cams[1].eye, cams[0].frustum_planes()),
                                                           (cams[0].eye, cams[1].frustum_planes())]
    for eye, planes in views:
        fresh = Terrain.__new__(Terrain)
        fresh.__dict__.update({k: v for k, v in terrain.__dict__.items() if not k.startswith("_")})
        assert terrain.select_draws(eye, planes) == fresh.select_draws(eye, planes)


def test_gpu_terrain_buffers_draw_the_same_triangles_in_cache_sized_ranges(terrain):
    """draw/terrain.py terrain_buffers renumbers each draw range's vertices for lavapipe's vertex
    cache: a 64-cell range's index positions name the same vertex data in the same order, a
    256-cell one (drawn in strips) the same triangles, and a range's indices stay its own."""
    from atoll.draw.terrain import terrain_buffers

    v, i = terrain_buffers(terrain)
    assert len(i) == len(terrain.indices)
    words = lambda a: np.ascontiguousarray(a).view(np.uint32).reshape(len(a), -1)   # records compare slowly
    every = slice(None, None, 11)   # a sample of the positions (all 9M: seconds)
    small = np.concatenate([np.arange(f, f + c) for p in terrain.patches if p.cells == 64 for f, c in p.lod_ranges])
    assert np.array_equal(words(v)[i[small[every]]], words(terrain.vertices)[terrain.indices[small[every]]])

    def triangles(w):   # a range's triangles as sorted byte strings
        return np.sort(w.reshape(-1, 3 * w.shape[1]).view(np.dtype((np.void, 12 * w.shape[1]))).ravel())

    wide = next(p for p in terrain.patches if p.cells == 256)
    first, count = wide.lod_ranges[0]
    part = i[first:first + count].astype(np.int64)
    assert np.array_equal(triangles(words(v)[part]), triangles(words(terrain.vertices)[terrain.indices[first:first + count]]))
    assert len(np.unique(part)) == part.max() - part.min() + 1 == 257 * 257 + 4 * 256


def test_views_draw_only_the_skirts_that_hide_cracks(renderer):
    """draw/terrain.py SkirtTable: a skirt is left out where every neighbour along its side is
    drawn at the same LOD step (no crack there). The prepass sees the same depth at every pixel
    (the skirts it drops were hidden), the ranges' grids are all drawn, and fewer triangles."""
    from atoll.api import Settings

    s = Settings(width=160, height=90, camera="beach")
    frame = renderer.render(s)
    drawable = renderer.ctx.inputs.drawables.terrain
    table = drawable.skirts
    assert table is not None
    views = renderer.ctx.inputs.drawables.camera.patches
    fc = np.asarray(views, np.int64)
    rows = table.records(fc)
    grid = table.ranges[np.searchsorted(table.firsts, fc[:, 0])][:, 2]
    covered = [any(f <= first and first + g <= f + c for f, c in rows) for (first, _), g in zip(fc, grid)]
    assert all(covered), "every range's grid is drawn whole"
    assert (rows[:, 1].sum() < fc[:, 1].sum()) and len(rows) <= 3 * len(fc)
    depth = renderer.capture("linear_depth")
    tris = next(p.triangles for p in frame.stats if p.name == "zprepass")
    try:
        drawable.skirts, drawable._kept_records = None, {}
        full = renderer.render(s)
        assert np.array_equal(renderer.capture("linear_depth"), depth), "the dropped skirts were hidden"
        assert next(p.triangles for p in full.stats if p.name == "zprepass") > tris
    finally:
        drawable.skirts, drawable._kept_records = table, {}


@pytest.mark.parametrize("lat,day", [(12.0, 172), (-33.0, 355), (50.0, 80)])
def test_noon_sun_elevation(lat, day):
    sun = Sun(12.0, lat, day)
    decl = -23.44 * math.cos(2 * math.pi * (day + 10) / 365)
    assert sun.elevation_deg() == pytest.approx(90 - abs(lat - decl), abs=1e-6)


def test_sun_rises_east_sets_west_and_reddens():
    morning, evening, noon = Sun(7.0), Sun(17.5), Sun(12.0)
    assert morning.direction()[0] > 0.5 and evening.direction()[0] < -0.5
    r_over_b = lambda s: s.color()[0] / s.color()[2]
    assert r_over_b(evening) > r_over_b(noon) * 1.5
    assert (Sun(23.0).color() == 0).all()


def test_time_parsing():
    assert parse_time("17:30") == 17.5
    for bad in ("25:00", "7", "ab:cd", "12:60"):
        with pytest.raises(UsageError):
            parse_time(bad)


def test_camera_depth_convention():
    cam = Camera((1.0, 2.0, 3.0), (11.0, 2.0, 3.0), near=0.5, far=1000.0)
    p = np.array([51.0, 2.0, 3.0, 1.0])  # 50 m ahead
    clip = cam.view_proj() @ p
    assert -(cam.view() @ p)[2] == pytest.approx(50.0)
    assert 0 < clip[2] / clip[3] < 1
    near = cam.view_proj() @ np.array([1.5, 2.0, 3.0, 1.0])
    assert near[2] / near[3] == pytest.approx(0.0, abs=1e-9)
    corners = cam.far_corners()
    ndc = cam.view_proj() @ np.append(np.asarray(cam.eye) + corners[0], 1.0)
    assert ndc[:3] / ndc[3] == pytest.approx([-1.0, 1.0, 1.0])
