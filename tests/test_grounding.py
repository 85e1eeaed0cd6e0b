"""Objects sit on the ground (scene/grounding.py): every placed object's lowest vertex lies a small
embed below the lowest terrain height at its footprint's corners and centre, so no corner floats
over a slope and nothing sinks deeper than its embed. Checked here in numpy, with the footprint
worked out again from the world-space vertices: the island's hut, barrels, container, crates,
campfire ring and rocks, scene-file objects (built-in kinds and a glTF model) on a sloping, partly
flooded terrain, and the clutter boulders. No GPU."""

from __future__ import annotations

import numpy as np
import pytest

from atoll.scene.heightmap import heightmap_grid
from atoll.scene.objects import builtin_parts, place_objects
from atoll.scene.scene import island
from atoll.scene.scene_file import parse
from atoll.scene.scene_objects import scene_placement
from atoll.scene.terrain import build_terrain

from gltf_cube import write_cube

# how deep an object's lowest vertex lies below the lowest footprint corner: [embed_min, embed_max]
# around the embed (man-made: 5 cm; rocks: 35 % of their height), whose depth is also the base
# the footprint is taken from (the part of the object that meets the ground)
MAN_MADE = (0.02, 0.08, 0.05)   # metres: min, max, embed
ROCKY = (0.25, 0.45, 0.35)      # rocks: fractions of their height
DIP = 0.05                # metres: how far any part of the footprint may float (the terrain may dip between samples)


def _world(mats: np.ndarray, local: np.ndarray) -> np.ndarray:
    """(N, V, 3) world positions of N instances of one mesh."""
    return (mats[:, None, :3, :3].astype(np.float64) @ local.astype(np.float64)[None, :, :, None])[..., 0] \
        + mats[:, None, :3, 3].astype(np.float64)


def _footprint_check(terrain, verts: np.ndarray, axis: np.ndarray, rocky: bool):
    """verts (V, 3) world, axis (2,) the object's x in the world's xy -> (gap, embed bounds, float):
    gap: lowest corner-or-centre terrain height minus the lowest vertex; float: the most any part
    of the footprint (a 9 x 9 grid over it) lies below the object's base."""
    z = verts[:, 2]
    low, height = z.min(), z.max() - z.min()
    lo, hi, embed = np.array(ROCKY) * height if rocky else MAN_MADE
    base = verts[z <= low + max(embed, 0.02)]                    # the part that meets the ground
    a = axis / np.linalg.norm(axis)
    b = np.array([-a[1], a[0]])
    u, v = base[:, :2] @ a, base[:, :2] @ b
    cu = np.array([u.min(), u.max(), u.max(), u.min(), (u.min() + u.max()) / 2])
    cv = np.array([v.min(), v.min(), v.max(), v.max(), (v.min() + v.max()) / 2])
    pts = cu[:, None] * a + cv[:, None] * b
    gap = float(np.min(terrain.height_at(pts[:, 0], pts[:, 1])) - low)
    gu, gv = np.meshgrid(np.linspace(u.min(), u.max(), 9), np.linspace(v.min(), v.max(), 9))
    grid = gu.reshape(-1, 1) * a + gv.reshape(-1, 1) * b
    floating = float(np.max(low - terrain.height_at(grid[:, 0], grid[:, 1])))
    return gap, (lo, hi), floating


@pytest.fixture(scope="module")
def terrain():
    return island(1)


def test_every_island_object_sits_on_the_ground(terrain):
    placed = place_objects(terrain)
    parts = builtin_parts()
    counts = {k: len(m) for k, m in placed.instances.items()}
    assert counts["hut"] == 1 and counts["barrel"] == 5 and counts["container"] == 1 and counts["crate"] == 2
    small = placed.instances["rock_b"][:, 0, 0] ** 2 + placed.instances["rock_b"][:, 1, 0] ** 2 < 0.2 ** 2
    assert small.sum() == 8, "the campfire ring"
    assert counts["rock"] + counts["rock_b"] > 60
    worst = {}
    for kind, mats in placed.instances.items():
        world = _world(mats, parts[kind][0]["position"])
        for m, verts in zip(mats, world):
            gap, (lo, hi), floating = _footprint_check(terrain, verts, m[:2, 0], kind.startswith("rock"))
            assert lo <= gap <= hi, (kind, m[:3, 3], gap, lo, hi)
            assert floating <= DIP, (kind, m[:3, 3], floating)
            worst[kind] = max(worst.get(kind, -np.inf), floating)
    # the container on the sloping sand: no part of its floor more than a few cm above the sand
    # (it floated 1.8 m at its downhill end)
    assert worst["container"] < 0.05 and worst["hut"] < 0.05, worst
    # the hut's placement record is its grounded height
    assert np.isclose(placed.hut[2], placed.instances["hut"][0, 2, 3], atol=1e-4)


def test_placement_is_deterministic(terrain):
    from atoll.scene.objects import _place

    a, b = _place(terrain), _place(terrain)
    assert all(np.array_equal(a.instances[k], b.instances[k]) for k in a.instances)


def _slope_terrain():
    """A 96 m square sloping 25 % down toward -x, bumpy, crossing below the sea at x < -20 m."""
    n = 97
    x = np.linspace(-48.0, 48.0, n)
    xx, yy = np.meshgrid(x, x)
    h = 0.25 * (xx + 20.0) + 0.6 * np.sin(0.7 * xx) * np.cos(0.5 * yy)
    lo, hi = float(h.min()), float(h.max())
    values = (h - lo) / (hi - lo)
    hg, spacing = heightmap_grid(values, 96.0, lo, hi)
    return build_terrain(hg, spacing, 1)


def test_scene_file_and_gltf_objects_sit_on_the_ground(tmp_path):
    # a glTF model of two cubes (glTF Y up: the parent lifted 1 m, children 1.5 m apart, scaled 2)
    write_cube(tmp_path / "pair.glb", texture=False,
               nodes=[{"children": [1, 2], "translation": [0.0, 1.0, 0.0]},
                      {"mesh": 0, "translation": [1.5, 0.0, 0.0], "scale": [2.0, 2.0, 2.0]},
                      {"mesh": 0, "translation": [-1.5, 0.0, 0.0], "scale": [2.0, 2.0, 2.0]}])
    objs = [("kind = \"container\"", (5.0, 10.0), (0, 0, -20), 1.0),
            ("kind = \"crate\"", (12.0, -6.0), (15, 0, 40), 1.5),
            ("kind = \"barrel\"", (-21.0, 3.0), (0, 0, 0), 1.0),        # on the waterline
            ("kind = \"rock\"", (20.0, 20.0), (0, 0, 70), 2.0),
            ("gltf = \"pair.glb\"", (-5.0, -12.0), (0, 0, 35), 1.0),
            ("gltf = \"pair.glb\"", (-22.0, -20.0), (0, 0, 120), 0.8)]   # straddling the sea
    text = "island_objects = false\nisland_lights = false\n"
    for src, (x, y), (rx, ry, rz), s in objs:
        text += f"[[objects]]\n{src}\nposition = [{x}, {y}]\nrotation = [{rx}, {ry}, {rz}]\nscale = {s}\n"
    text += "[[objects]]\nkind = \"crate\"\nposition = [0.0, 0.0, 30.0]\n"   # an explicit z: kept
    terrain = _slope_terrain()
    placed = scene_placement(terrain, parse(text, tmp_path / "s.toml"))
    cube = placed.meshes.vertices["position"][slice(*_vertex_range(placed.meshes, "gltf:pair.glb#0"))]
    local = {k: v[0]["position"] for k, v in builtin_parts().items()} | {"gltf:pair.glb#0": cube}
    taken = dict.fromkeys(placed.instances, 0)   # instances come in the file's order per kind
    for src, _, (_, _, rz), _ in objs:
        name = src.split('"')[1]
        name = f"gltf:{name}#0" if name.endswith(".glb") else name
        n = 2 if name.startswith("gltf") else 1  # the model's two cubes: one object, one footprint
        mats = placed.instances[name][taken[name]:taken[name] + n]
        taken[name] += n
        axis = np.array([np.cos(np.radians(rz)), np.sin(np.radians(rz))])
        gap, (lo, hi), floating = _footprint_check(terrain, _world(mats, local[name]).reshape(-1, 3), axis,
                                                   name == "rock")
        assert lo <= gap <= hi, (src, gap, lo, hi)
        assert floating <= DIP, (src, floating)
    assert placed.instances["gltf:pair.glb#0"][-1][2, 3] < 0, "the model straddling the sea rests on the sea floor"
    kept = placed.instances["crate"][taken["crate"]:]
    assert len(kept) == 1 and np.allclose(kept[0][:3, 3], (0.0, 0.0, 30.0)), "an explicit z is taken as given"


def _vertex_range(meshes, kind):
    first, count, base = meshes.kinds[kind]
    used = meshes.indices[first:first + count]
    return base + int(used.min()), base + int(used.max()) + 1


def test_clutter_boulders_sit_on_the_ground(terrain):
    from atoll.scene.clutter import scatter

    c = scatter(terrain, 40)
    local = c.vertices["position"].reshape(c.count, c.vertex_count, 3)
    for m, verts in zip(c.matrices, local):
        gap, (lo, hi), floating = _footprint_check(terrain, _world(m[None], verts)[0], m[:2, 0], True)
        assert lo <= gap <= hi, (m[:3, 3], gap, lo, hi)
        assert floating <= DIP, (m[:3, 3], floating)
