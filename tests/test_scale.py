"""The report's scale (--clutter): 2000 distinct objects, each its own mesh and its own draw,
culled per view in numpy and drawn with one multi-draw-indirect per pass."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from atoll.api import Settings
from atoll.scene.clutter import boulders, scatter
from atoll.scene.scene import build_scene

N = 2000


@pytest.fixture(scope="module")
def clutter():
    return scatter(build_scene(1).terrain, N)


def _world_vertices(c) -> np.ndarray:
    """(N, V, 3): every boulder's vertices in the world, from the mesh and its model matrix."""
    p = c.vertices["position"].reshape(c.count, c.vertex_count, 3).astype(np.float64)
    m = c.matrices.astype(np.float64)
    return np.einsum("nij,nvj->nvi", m[:, :3, :3], p) + m[:, None, :3, 3]


def _in_view(camera, world: np.ndarray) -> np.ndarray:
    """Objects with at least one vertex inside the camera's frustum (exact, by projection)."""
    h = np.concatenate([world, np.ones(world.shape[:2] + (1,))], -1) @ camera.view_proj().T
    w = h[..., 3]
    inside = (w > 0) & (np.abs(h[..., 0]) <= w) & (np.abs(h[..., 1]) <= w) & (h[..., 2] >= 0) & (h[..., 2] <= w)
    return inside.any(axis=1)


def test_boulders_are_distinct_closed_meshes():
    v, idx, radii, bottoms = boulders(16, seed=3)
    p = v["position"].reshape(16, -1, 3)
    assert len(idx) // 3 >= 1000                       # about 1000 triangles each: 2000 make 2 million
    assert not np.allclose(p[0], p[1], atol=1e-3)      # distinct shapes, not instances of one mesh
    assert np.allclose(radii, np.linalg.norm(p, axis=-1).max(axis=1))
    assert np.allclose(bottoms, p[..., 2].min(axis=1))
    n = v["normal"].reshape(16, -1, 3)
    assert np.allclose(np.linalg.norm(n, axis=-1), 1.0, atol=1e-4)
    assert (np.sum(n * p, -1) > 0).mean() > 0.99      # normals point outward


def test_clutter_scene_draws_every_visible_object(renderer, clutter):
    frame = renderer.render(Settings(width=160, height=90, clutter=N, camera="overview", quality="low"))
    objects = renderer.ctx.inputs.drawables.objects
    assert objects.clutter.count == N and objects.count == N + objects.placement.count()
    visible = int(_in_view(frame.camera, _world_vertices(clutter)).sum())
    assert visible > 0.5 * N                          # the overview sees most of the island
    draws, drawn, tris = objects.drawn["zprepass"]
    placed = objects.placement.count()
    # Distinct meshes cannot share a draw: at least one draw per visible boulder. Bounding spheres
    # are conservative, so a few boulders just outside the view may be drawn too.
    assert visible <= drawn - 0 and drawn <= visible + placed + 0.02 * N
    assert draws >= visible
    assert tris >= visible * (len(clutter.indices) // 3)
    assert frame.totals()["triangles"] > 2_000_000    # the report's scale, over the frame's passes
    assert objects.drawn["main"] == objects.drawn["zprepass"]


def test_objects_outside_the_view_are_not_drawn(renderer, clutter):
    # Far out at sea looking away from the island: no boulder is in view.
    frame = renderer.render(Settings(width=160, height=90, clutter=N, quality="low",
                                     eye=(3000.0, 0.0, 20.0), look_at=(6000.0, 0.0, 20.0)))
    assert not _in_view(frame.camera, _world_vertices(clutter)).any()
    assert renderer.ctx.inputs.drawables.objects.drawn.get("zprepass", (0, 0, 0))[1] == 0


def test_a_boulder_renders_where_it_stands(renderer, clutter):
    """The boulder standing highest out of the ground, seen from above: its top vertex's pixel
    shows the boulder at that vertex's depth, and the pixels the clutter changed fill the numpy
    projection of its vertices' bounding box."""
    terrain = build_scene(1).terrain
    world = _world_vertices(clutter)
    tops = world[..., 2].max(axis=1)
    k = int(np.argmax(tops - terrain.height_at(clutter.matrices[:, 0, 3], clutter.matrices[:, 1, 3])))
    top = world[k, np.argmax(world[k, :, 2])]
    centre = world[k].mean(axis=0)
    radius = float(np.linalg.norm(world[k] - centre, axis=1).max())
    eye = centre + np.array([0.8, 0.5, 3.0]) * radius          # from above: no hill between
    s = Settings(width=160, height=90, clutter=N, quality="low", eye=tuple(eye), look_at=tuple(centre),
                 time="12:00", disable=("vegetation",))
    frame = renderer.render(s)
    cam = frame.camera
    depth = renderer.capture("linear_depth")[..., 0] * cam.far
    renderer.render(Settings(**{**s.__dict__, "clutter": 0}))
    ground = renderer.capture("linear_depth")[..., 0] * cam.far

    def pixel(p):
        h = cam.view_proj() @ np.append(p, 1.0)
        return (h[0] / h[3] * 0.5 + 0.5) * 160, (0.5 - h[1] / h[3] * 0.5) * 90

    x, y = (int(v) for v in pixel(top))
    z_top = float((top - np.asarray(cam.eye)) @ cam.basis()[2])
    assert abs(depth[y, x] - z_top) < 0.05 * radius + 0.05, (depth[y, x], z_top)
    assert depth[y, x] < ground[y, x] - 0.05
    px = np.array([pixel(p) for p in world[k][::7]])
    x0, y0 = np.floor(px.min(axis=0)).astype(int)
    x1, y1 = np.ceil(px.max(axis=0)).astype(int)
    changed = depth < ground - 0.02
    box = changed[max(y0, 0):y1 + 1, max(x0, 0):x1 + 1]
    assert box.mean() > 0.4                                    # the boulder fills its projected box


def test_direct_draws_give_the_same_image(renderer):
    """The multi-draw-indirect paths (the objects' and the terrain patches') and one direct draw
    per record (the objects' fallback for adapters without indirect-first-instance) draw the
    same thing; so does a still camera that re-uploads nothing the second time."""
    s = Settings(width=160, height=90, clutter=300, camera="beach", quality="low")
    a = renderer.render(s).image.copy()
    assert np.array_equal(a, renderer.render(s).image)     # records kept in their slots
    d = renderer.ctx.inputs.drawables
    objects, terrain = d.objects, d.terrain
    patches = terrain.patches
    try:
        objects.indirect_first_instance = False
        terrain.patches = 0
        b = renderer.render(s).image
    finally:
        objects.indirect_first_instance = True
        terrain.patches = patches
    assert np.array_equal(a, b)


def test_bad_clutter_is_one_line():
    r = subprocess.run([sys.executable, "-m", "atoll", "render", "--clutter", "-5", "--out", "/nonexistent/x.png"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0 and "--clutter -5" in r.stderr


def test_cull_and_merge_match_brute_force():
    """DrawTable.visible against a per-object numpy check: the same objects survive, and runs of
    consecutive rows of one mesh come out as one instanced draw each. A light's pre-cull (near)
    keeps exactly the objects within its reach."""
    from atoll.draw.objects import DrawTable
    from atoll.scene.light_space import frustum_planes
    from atoll.scene.camera import Camera

    rng = np.random.default_rng(5)
    n = 600
    mesh = rng.integers(0, 3, n)                        # three meshes, objects sorted by mesh
    mesh.sort()
    records = np.column_stack([np.full(n, 36), np.ones(n), mesh * 36, mesh * 24, np.arange(n)]).astype(np.uint32)
    spheres = np.column_stack([rng.uniform(-100, 100, (n, 3)), rng.uniform(0.5, 4, n)])
    table = DrawTable(np.zeros((n, 20), np.float32), records, spheres)
    planes = frustum_planes(Camera((0.0, -150.0, 20.0), (0.0, 0.0, 0.0)).view_proj())
    inside = np.all(spheres[:, :3] @ planes[:, :3].T + planes[:, 3] >= -spheres[:, 3:4], axis=1)
    out = table.visible(planes)
    rows = np.concatenate([np.arange(r[4], r[4] + r[1]) for r in out])
    assert np.array_equal(rows, np.flatnonzero(inside))
    # every draw is a maximal run: the next visible object starts a new mesh or breaks the rows
    ends = out[:-1, 4] + out[:-1, 1]
    assert np.all((out[1:, 4] != ends) | (out[1:, 2] != out[:-1, 2]))
    assert np.all(out[:, 2] == records[out[:, 4], 2])
    centre, reach = np.array([10.0, 20.0, 5.0]), 40.0
    near = table.near(centre, reach)
    assert np.array_equal(near, np.flatnonzero(np.linalg.norm(spheres[:, :3] - centre, axis=1) <= reach + spheres[:, 3]))
    sub = table.visible(planes, near)
    rows = np.concatenate([np.arange(r[4], r[4] + r[1]) for r in sub]) if len(sub) else np.zeros(0, int)
    assert np.array_equal(rows, np.intersect1d(near, np.flatnonzero(inside)))
