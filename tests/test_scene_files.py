"""Scene files (scene/scene_file.py): the shipped island renders as the built-in default, heightmaps
render with the heights they hold, glTF models stand where and as big as placed, and bad files
give one line naming file, key and line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from atoll.api import Renderer, Settings
from atoll.errors import UsageError
from atoll.scene.scene_file import ISLAND, load, locate, parse

from conftest import view_vectors
from gltf_cube import write_cube

SIZE = dict(width=160, height=90)
FLAT = {"ocean_waves": {"height": 0.0}}      # the water exactly on z = 0
BARE = "island_objects = false\nisland_lights = false\n"


def _scene(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "scene.toml"
    p.write_text(text)
    return p


def _positions(frame, capture):
    d = capture("linear_depth")[..., 0].astype(np.float64)
    v = view_vectors(frame.camera, d.shape[1], d.shape[0])
    hit = d < 1.0
    return np.asarray(frame.camera.eye) + v * d[..., None], hit


# ---------------------------------------------------------------- the shipped island

def test_shipped_island_file_renders_the_builtin_default(renderer):
    default = renderer.render(Settings(**SIZE)).image
    from_file = renderer.render(Settings.from_scene(ISLAND, **SIZE)).image
    assert np.array_equal(default, from_file)


def test_command_line_wins_over_the_file_and_the_file_over_defaults(tmp_path):
    from atoll.cli import _settings, build_parser

    path = _scene(tmp_path, 'camera = "beach"\n[sun]\ntime = "09:30"\nlatitude = -20.0\n'
                            '[weather]\nfog = 0.001\n')
    for argv, want in ((["render", "--scene", str(path)], ("09:30", "beach", -20.0, 0.001)),
                       (["render", "--scene", str(path), "--time", "17:00", "--camera=sea",
                         "--set", "fog.density=0.002"], ("17:00", "sea", -20.0, 0.002))):
        args = build_parser().parse_args(argv)
        args.argv = argv
        s = _settings(args)
        assert (s.time, s.camera, s.latitude, s.params["fog"]["density"]) == want
        assert s.width == 1280 and s.day_of_year == 172     # neither gives these: the defaults


# ---------------------------------------------------------------- heightmaps

CONE_PX, CONE_R = 129, 60.0          # samples per side, cone radius in samples
CONE_SIZE, LOW, HIGH, SEA = 512.0, 0.0, 100.0, 10.0


def _cone_values() -> np.ndarray:
    r = np.hypot(*np.meshgrid(np.arange(CONE_PX) - 64.0, np.arange(CONE_PX) - 64.0))
    return np.clip(1.0 - r / CONE_R, 0.0, 1.0)


def _cone_height(x, y):
    """The world height (water at 0) the cone file holds at (x, y), from its formula: row 0 is north."""
    col = (x + CONE_SIZE / 2) / CONE_SIZE * (CONE_PX - 1)
    row = (CONE_SIZE / 2 - y) / CONE_SIZE * (CONE_PX - 1)
    v = np.clip(1.0 - np.hypot(col - 64.0, row - 64.0) / CONE_R, 0.0, 1.0)
    return LOW + v * (HIGH - LOW) - SEA


def test_cone_heightmap_renders_with_its_heights(renderer, tmp_path):
    png = tmp_path / "cone.png"
    Image.fromarray(np.round(_cone_values() * 65535).astype(np.uint16)).save(png)   # 16-bit greyscale
    path = _scene(tmp_path, f'{BARE}sea_level = {SEA}\n[terrain]\nheightmap = "cone.png"\n'
                            f'size_m = {CONE_SIZE}\nheight_range = [{LOW}, {HIGH}]\n')
    renderer.render(Settings(disable=("vegetation",), **SIZE))   # another scene first, the same passes
    frame = renderer.render(Settings.from_scene(path, eye=(230.0, -210.0, 120.0), look_at=(0.0, 0.0, 25.0),
                                                params=FLAT, disable=("vegetation",), **SIZE))
    p, hit = _positions(frame, renderer.capture)
    p = p[hit]
    want = np.maximum(_cone_height(p[:, 0], p[:, 1]), 0.0)    # the sea covers what lies below 0
    err = np.abs(p[:, 2] - want)
    above = want > 1.0
    assert above.sum() > 2000, "the cone fills much of the view"
    assert p[above, 2].max() > HIGH - SEA - 15, "the summit is in view at its height"
    assert np.median(err) < 0.1 and np.percentile(err, 95) < 1.0
    # the sea level moved the terrain, not the water: the shore is where the cone crosses SEA
    assert np.abs(frame.scene.terrain.height_at(0.0, 0.0) - (HIGH - SEA)) < 0.5
    # a renderer that drew another scene before draws the same frame as a fresh one (no pass
    # keeps the last terrain's state: reflection and caustics pick their patches per terrain)
    fresh = Renderer(gpu=renderer.gpu).render(frame.settings)
    assert np.array_equal(fresh.image, frame.image)


@pytest.mark.parametrize("fmt", ["npy", "raw"])
def test_plane_heightmap_formats(renderer, tmp_path, fmt):
    values = np.full((33, 65), 0.25, np.float32)          # not square: stretched over the square
    if fmt == "npy":
        np.save(tmp_path / "plane.npy", values)
        extra = ""
    else:
        (np.full(values.shape, 16384, "<u2")).tofile(tmp_path / "plane.raw")
        extra = "raw_width = 65\nraw_height = 33\nraw_dtype = \"uint16\"\n"
    path = _scene(tmp_path, f'{BARE}[terrain]\nheightmap = "plane.{fmt}"\nsize_m = 256\n'
                            f'height_range = [-4.0, 28.0]\n{extra}')
    frame = renderer.render(Settings.from_scene(path, eye=(60.0, -90.0, 40.0), look_at=(0.0, 0.0, 0.0),
                                                params=FLAT, disable=("vegetation",), **SIZE))
    p, hit = _positions(frame, renderer.capture)
    level = -4.0 + (0.25 if fmt == "npy" else 16384 / 65535) * 32.0     # low + value / max * (high - low)
    on = hit & (np.abs(p[..., 0]) < 120) & (np.abs(p[..., 1]) < 120)
    assert on.mean() > 0.3
    assert np.abs(p[on][:, 2] - level).max() < 0.05


@pytest.mark.parametrize("make, key, why", [
    (lambda d: None, "missing.png", "no such file"),
    (lambda d: (d / "m.png").write_bytes(b"\x89PNG not really"), "m.png", "not a readable PNG"),
    (lambda d: (d / "m.tif").write_bytes(b"II*\0 not really"), "m.tif", "TIFF"),
    (lambda d: np.save(d / "m.npy", np.array([[0.0, np.nan], [0.5, 1.0]])), "m.npy", "NaN"),
    (lambda d: np.zeros(10, "<u2").tofile(d / "m.raw"), "m.raw", "20 bytes, expected 4 x 4 x 2 = 32"),
])
def test_bad_heightmaps_give_one_line(tmp_path, make, key, why):
    make(tmp_path)
    text = f'[terrain]\nheightmap = "{key}"\nheight_range = [0, 10]\nraw_width = 4\nraw_height = 4\n'
    with pytest.raises(UsageError) as e:
        parse(text, tmp_path / "s.toml")
    msg = str(e.value)
    assert "\n" not in msg and f"s.toml:2: terrain.heightmap:" in msg and why in msg


# ---------------------------------------------------------------- scene-file errors

def test_locate_finds_keys_in_tables_arrays_and_inline_tables():
    text = ('camera = "sea"\n[terrain]\nseed = 3\n[[objects]]\nkind = "crate"\n[[objects]]\n'
            'kind = "rock"\nposition = [1, 2]\n[cameras]\ncove = { eye = [1, 2, 3], look_at = [0, 0, 0] }\n')
    lines = locate(text)
    assert lines[("camera",)] == 1 and lines[("terrain", "seed")] == 3
    assert lines[("objects", 0, "kind")] == 5 and lines[("objects", 1, "position")] == 8
    assert lines[("cameras", "cove", "look_at")] == 10


@pytest.mark.parametrize("text, want", [
    ('[terrain]\nseed = 1\nsead = 2\n', "s.toml:3: terrain.sead: unknown key (expected one of: seed,"),
    ('[[objects]]\nkind = "crate"\n\n[[objects]]\nkind = "boat"\n',
     's.toml:5: objects[1].kind: expected a built-in kind (hut, barrel'),
    ('[sun]\ntime = 17\n', 's.toml:2: sun.time: expected a time "HH:MM", got an integer 17'),
    ('[cameras]\ncove = { eye = [1, 2, 3], look_at = "up" }\n', "s.toml:2: cameras.cove.look_at: expected [x, y, z]"),
    ('[passes.bloom]\nthreshhold = 1\n', "s.toml:2: passes.bloom.threshhold: unknown parameter"),
    ('[weather]\nfog = true\n', "s.toml:2: weather.fog: expected a fog density per metre 0..1, got a boolean"),
    ('camera = "cove"\n[cameras.bay]\neye = [1, 2, 3]\nlook_at = [0, 0, 0]\n',
     "s.toml:1: camera: expected a camera preset (overview, beach, summit, sea, bay), got 'cove'"),
    ('[[objects]]\nkind = "crate"\nscale = [1, 2]\n', "s.toml:3: objects[0].scale: expected a scale, or [x, y, z]"),
    ('\n[[objects]]\nkind = "crate"\n', "s.toml:2: objects[0]: needs a position"),
    ('[sun\ntime = "10:00"\n', "s.toml: invalid TOML: Expected ']' at the end of a table declaration (at line 1, column 5)"),
    ('\nquality = "ultra"\n', "s.toml:2: quality: expected a quality preset (low, medium, high, very_high), got 'ultra'"),
])
def test_scene_file_errors_name_file_line_and_key(tmp_path, text, want):
    """The file's own checks (scene/scene_file.py) and those against the passes and presets,
    which api.py makes (the scene layer imports neither)."""
    path = tmp_path / "s.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(UsageError) as e:
        Settings.from_scene(path)
    assert want in str(e.value) and "\n" not in str(e.value)


def test_the_shipped_island_file_loads_as_the_default():
    spec = load(ISLAND)
    assert spec.world_key() == type(spec)().world_key()


# ---------------------------------------------------------------- glTF models

def test_gltf_cube_renders_where_and_as_big_as_placed(renderer, tmp_path):
    # a 1 m cube under a parent node (glTF Y up: +1 along Y is up, the child scaled 2x): 2 m wide,
    # its base on the node's origin; placed at (10, 5, 1) on a flat sea floor, scaled 3 -> 6 m box
    write_cube(tmp_path / "cube.glb", nodes=[{"children": [1], "translation": [0.0, 1.0, 0.0]},
                                              {"mesh": 0, "scale": [2.0, 2.0, 2.0]}])
    np.save(tmp_path / "flat.npy", np.full((9, 9), 0.5))
    base = f'{BARE}[terrain]\nheightmap = "flat.npy"\nsize_m = 256\nheight_range = [-2.0, 0.0]\n'
    obj = '[[objects]]\ngltf = "cube.glb"\nposition = [10.0, 5.0, 1.0]\nscale = 3.0\nrotation = 0\n'
    view = dict(eye=(26.0, -12.0, 13.0), look_at=(10.0, 5.0, 3.5), params=FLAT, disable=("vegetation",), **SIZE)
    frame = renderer.render(Settings.from_scene(_scene(tmp_path, base + obj), **view))
    p, _ = _positions(frame, renderer.capture)
    empty = renderer.render(Settings.from_scene(_scene(tmp_path, base), **view))
    p0, _ = _positions(empty, renderer.capture)
    mask = np.linalg.norm(p - p0, axis=-1) > 0.05          # pixels the cube changed
    lo, hi = np.array([7.0, 2.0, 1.0]), np.array([13.0, 8.0, 7.0])
    inside = np.all((p[mask] > lo - 0.1) & (p[mask] < hi + 0.1), axis=1)
    assert mask.sum() > 200 and inside.mean() > 0.99
    # its footprint on screen is the numpy projection of the box's corners
    corners = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    clip = corners @ frame.camera.view_proj().T
    ndc = clip[:, :2] / clip[:, 3:4]
    px = (ndc[:, 0] + 1) / 2 * SIZE["width"]
    py = (1 - ndc[:, 1]) / 2 * SIZE["height"]
    ys, xs = np.nonzero(mask)
    assert abs(xs.min() - px.min()) < 1.5 and abs(xs.max() + 1 - px.max()) < 1.5
    assert abs(ys.min() - py.min()) < 1.5 and abs(ys.max() + 1 - py.max()) < 1.5
    # the material: rough, non-metal -> atoll's rock; its base-colour texture (an orange-red
    # checker with white texels) is an extra albedo layer: the same cube untextured shows neither
    kinds = [k for k in frame.scene.placement.instances if k.startswith("gltf:")]
    assert kinds == ["gltf:cube.glb#0"] and len(frame.scene.placement.albedo_layers) == 1
    write_cube(tmp_path / "plain.glb", texture=False, nodes=[{"children": [1], "translation": [0.0, 1.0, 0.0]},
                                                             {"mesh": 0, "scale": [2.0, 2.0, 2.0]}])
    plain = renderer.render(Settings.from_scene(_scene(tmp_path, base + obj.replace("cube.glb", "plain.glb")), **view))
    textured = frame.image[mask][:, :3].astype(float)
    assert textured[:, 0].mean() > 1.3 * textured[:, 2].mean(), "orange-red"
    assert _local_contrast(frame.image, mask) > 2.0 * _local_contrast(plain.image, mask), "the checker's texels show"


def _local_contrast(image, mask) -> float:
    """Mean blue-channel difference between neighbouring pixels inside the mask (white texels
    on orange differ most in blue; face-to-face lighting changes only at a few edges)."""
    b = image[..., 2].astype(float)
    pairs = [(np.abs(b[:, 1:] - b[:, :-1]), mask[:, 1:] & mask[:, :-1]),
             (np.abs(b[1:] - b[:-1]), mask[1:] & mask[:-1])]
    return float(np.concatenate([d[m] for d, m in pairs]).mean())


def _run(*args, cwd):
    return subprocess.run([sys.executable, "-m", "atoll", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=120)


def test_cli_corrupt_glb_and_unknown_key_give_one_line(tmp_path):
    glb = write_cube(tmp_path / "cube.glb").read_bytes()
    (tmp_path / "broken.glb").write_bytes(glb[: len(glb) // 2])
    bad_glb = _scene(tmp_path, '[[objects]]\ngltf = "broken.glb"\nposition = [0, 0]\n')
    unknown = tmp_path / "unknown.toml"
    unknown.write_text('[terrain]\nseed = 2\n\n[weather]\nfgo = 0.1\n')
    for scene, want in ((bad_glb, "scene.toml:2: objects[0].gltf: glTF "), (unknown, "unknown.toml:5: weather.fgo:")):
        out = tmp_path / "out.png"
        r = _run("render", "--scene", str(scene), "--width", "64", "--height", "36", "--out", str(out), cwd=tmp_path)
        assert r.returncode == 2, r.stderr
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("atoll: error: ") and want in lines[0], r.stderr
        assert "truncated" in lines[0] or scene == unknown
        assert not out.exists()


def test_gltf_nodes_compose_and_repeated_meshes_are_instances(tmp_path):
    from atoll.scene.gltf import load_gltf
    from atoll.scene.heightmap import heightmap_grid
    from atoll.scene.scene_objects import scene_placement
    from atoll.scene.terrain import build_terrain

    # one mesh under two nodes: a parent moved +2 along glTF X and turned 90 degrees about glTF Y
    # (quaternion), with two children at +1 / -1 along its X; metallic and smooth -> a metal
    q = [0.0, np.sin(np.pi / 4), 0.0, np.cos(np.pi / 4)]
    nodes = [{"translation": [2.0, 0.0, 0.0], "rotation": q, "children": [1, 2]},
             {"mesh": 0, "translation": [1.0, 0.0, 0.0]}, {"mesh": 0, "translation": [-1.0, 0.0, 0.0]}]
    path = write_cube(tmp_path / "pair.gltf", nodes=nodes, texture=False, metallic=1.0, roughness=0.3,
                      base_colour=(0.2, 0.4, 0.6, 1.0))
    m = load_gltf(path)
    assert len(m.primitives) == 1 and len(m.instances[0]) == 2
    assert m.primitives[0].material == "gun_metal" and m.primitives[0].tint == (0.2, 0.4, 0.6, 1.0)
    # glTF (x, y, z) -> atoll (x, -z, y); the turn about +Y takes the children's X onto -Z
    centres = sorted(tuple(np.round(i[:3, 3], 6)) for i in m.instances[0])
    assert centres == [(2.0, -1.0, 0.0), (2.0, 1.0, 0.0)]
    # two scene objects of the model: one kind, four instances, tints multiplied
    spec = parse(f'{BARE}[[objects]]\ngltf = "pair.gltf"\nposition = [0, 0, 5]\n'
                 f'[[objects]]\ngltf = "pair.gltf"\nposition = [10, 0, 5]\ntint = [0.5, 1, 1]\n', tmp_path / "s.toml")
    h, spacing = heightmap_grid(np.zeros((3, 3)), 256.0, -1.0, 0.0)
    placed = scene_placement(build_terrain(h, spacing, 1), spec)
    assert list(placed.instances) == ["gltf:pair.gltf#0"]
    assert len(placed.instances["gltf:pair.gltf#0"]) == 4
    assert np.allclose(placed.tints["gltf:pair.gltf#0"][2], (0.1, 0.4, 0.6, 1.0))
    assert np.allclose(placed.instances["gltf:pair.gltf#0"][2][:3, 3], (12.0, -1.0, 5.0))


def test_gltf_without_normals_or_tangents_gets_computed_ones(tmp_path):
    from atoll.scene.gltf import load_gltf

    from gltf_cube import cube_arrays, write_mesh_gltf

    pos, nrm, uv, idx = cube_arrays()
    path = write_mesh_gltf(tmp_path / "c.glb", pos, None, uv, idx, texture=False)
    v = load_gltf(path).primitives[0].vertices
    # computed normals: the faces' own (each face has its 4 vertices)
    assert np.allclose(v["normal"], nrm, atol=1e-6)
    # computed tangents: unit, perpendicular to the normal, along +u of the face
    t = v["tangent"][:, :3]
    assert np.allclose(np.linalg.norm(t, axis=1), 1, atol=1e-5) and np.allclose((t * v["normal"]).sum(1), 0, atol=1e-5)
    assert np.all(np.abs(v["tangent"][:, 3]) == 1)
