"""Bad input files, fuzzed (issue 14 item 4): scene files, camera paths, heightmaps and glTF.

Two ways per kind:
- in-process, cheap, many cases: hypothesis mutates valid documents (or generates arrays) and
  feeds them to the loader; each either loads, and then holds only finite, in-range values, or
  raises UsageError with one line naming the file and key; never another exception.
- in subprocesses, a few cases: truncated and bit-flipped copies of valid files through
  `atoll render --scene` / `atoll sequence` (tests/fuzzing.py check_corrupted_copies: renders, or
  one `atoll: error:` line, no traceback, no partial output).

ATOLL_FUZZ_EXAMPLES=N runs N in-process examples per test (default 200) and, when N is above
the default, every corrupted copy (8 per file) instead of the few picked ones.
"""

from __future__ import annotations

import copy
import json
import math
import os
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st
from hypothesis.extra import numpy as hnp

from atoll.api import Settings
from atoll.errors import UsageError
from atoll.scene import gltf as G, heightmap as H, scene_file
from atoll.sequence.path import KEYS as PATH_KEYS, load_path
from fuzzing import (RICH_SCENE, TALLY, check_corrupted_copies, heightmap_scene, toml_text, write_heightmaps,
                     write_rich_scene)
from gltf_cube import write_cube

DEFAULT_EXAMPLES = 200
EXAMPLES = int(os.environ.get("ATOLL_FUZZ_EXAMPLES", str(DEFAULT_EXAMPLES)))
ALL_COPIES = EXAMPLES > DEFAULT_EXAMPLES
fuzz = settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
                                       HealthCheck.data_too_large])
ROOT = Path(__file__).resolve().parent.parent
ISLAND = ROOT / "src" / "atoll" / "scenes" / "island.toml"
BEACH = ROOT / "examples" / "beach_path.toml"


def _one_line(e: UsageError) -> str:
    msg = str(e)
    assert msg and len(msg.splitlines()) == 1 and "\n" not in msg, repr(msg)
    return msg


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    """Valid files the fuzzed documents may name: map.{png,npy,raw}, cube.glb, rich.toml."""
    d = tmp_path_factory.mktemp("fuzz-inputs")
    write_rich_scene(d)
    return d


# ---------------------------------------------------------------- mutating documents

def _schema_keys(schema) -> set[str]:
    if isinstance(schema, list):
        return _schema_keys(schema[0])
    if not isinstance(schema, dict):
        return set()
    return {k for k in schema if k != "*"} | {k for v in schema.values() for k in _schema_keys(v)}


def _leaves(names: list[str]):
    return st.one_of(
        st.booleans(), st.integers(), st.integers(-3, 70000),
        st.sampled_from([10**400, -(10**400), 2**63, -1, 0, 1e308, -0.0]),
        st.floats(), st.floats(-1e3, 1e3), st.text(max_size=10), st.sampled_from(names))


def _values(names, keys):
    return st.recursive(_leaves(names), lambda kids: st.lists(kids, max_size=4) | st.dictionaries(keys, kids, max_size=3),
                        max_leaves=6)


def _containers(doc, path=()):
    yield doc
    for v in (doc.values() if isinstance(doc, dict) else doc):
        if isinstance(v, (dict, list)):
            yield from _containers(v, path)


def mutated(data, base: dict, keys, values, most: int = 4) -> dict:
    """`base` with up to `most` random edits: a value replaced, a key or entry dropped, a key
    (known or not) or an array entry added, at any depth."""
    doc = copy.deepcopy(base)
    for _ in range(data.draw(st.integers(0, most), label="edits")):
        c = data.draw(st.sampled_from(list(_containers(doc))), label="where")
        op = data.draw(st.sampled_from(["set", "drop", "add"]), label="op")
        if isinstance(c, dict):
            if op == "add" or not c:
                c[data.draw(keys, label="key")] = data.draw(values, label="value")
            else:
                k = data.draw(st.sampled_from(sorted(c, key=str)), label="key")
                if op == "set":
                    c[k] = data.draw(values, label="value")
                else:
                    del c[k]
        else:
            if op == "add" or not c:
                extra = copy.deepcopy(c[0]) if c and isinstance(c[0], dict) and data.draw(st.booleans()) else None
                c.append(extra if extra is not None else data.draw(values, label="value"))
            else:
                i = data.draw(st.integers(0, len(c) - 1), label="index")
                if op == "set":
                    c[i] = data.draw(values, label="value")
                else:
                    del c[i]
    return doc


# ---------------------------------------------------------------- 1. scene files

SCENE_NAMES = ["12:30", "24:00", "25:61", "low", "ultra", "barrel", "hut", "overview", "cliff", "", "map.png",
               "map.npy", "map.raw", "cube.glb", "rich.toml", "missing.png", "~nosuchuser/m.png", "a" * 300,
               "uint8", "float32", "int64"]
SCENE_KEYS = st.one_of(st.sampled_from(sorted(_schema_keys(scene_file.SCHEMA))), st.text(max_size=6))
SCENE_VALUES = _values(SCENE_NAMES, SCENE_KEYS)
SCENE_BASES = [tomllib.loads(ISLAND.read_text()), RICH_SCENE]


RENDERS = max(2, EXAMPLES // 100)   # fuzzed scenes that load, rendered in-process (each rebuilds the world)


@settings(max_examples=RENDERS, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much, HealthCheck.data_too_large])
@given(data=st.data())
def test_fuzzed_scenes_that_load_also_render(renderer, folder, data):
    """Loading is not the whole promise: a scene the loader accepts must render (on the real
    adapter, in this process) or be refused with one line, never fail deeper."""
    from atoll.errors import AtollError
    from hypothesis import assume

    doc = mutated(data, data.draw(st.sampled_from(SCENE_BASES)), SCENE_KEYS, SCENE_VALUES, most=2)
    path = folder / "render-case.toml"
    path.write_text(toml_text(doc), encoding="utf-8")
    try:
        s = Settings.from_scene(path, width=32, height=18)
        s.validate()
    except UsageError:
        assume(False)
    kind = "scene TOML (in-process, rendered)"
    TALLY[kind, "cases"] += 1
    try:
        image = renderer.render(s).image
    except AtollError as e:
        _one_line(e)
        TALLY[kind, "refused"] += 1
        return
    assert image.shape == (18, 32, 4) and image.dtype == np.uint8
    TALLY[kind, "rendered"] += 1


def test_toml_writer_round_trips_the_rich_scene(folder):
    """The generator's TOML writer is faithful (else the scene cases would test the writer)."""
    assert tomllib.loads(toml_text(RICH_SCENE)) == RICH_SCENE
    text = (folder / "rich.toml").read_text()
    assert "[[objects]]" in text and "[cameras.cliff]" in text
    spec = scene_file.load(folder / "rich.toml")
    assert len(spec.objects) == 2 and spec.terrain.heightmap and spec.cameras[0][0] == "cliff"


def _scene_case(folder: Path, text: str, kind: str) -> str:
    """Load a scene text in-process and check the promise; "loaded" or "refused"."""
    path = folder / "case.toml"
    path.write_text(text, encoding="utf-8")
    TALLY[kind, "cases"] += 1
    try:
        s = Settings.from_scene(path, width=32, height=18)
        s.validate()
    except UsageError as e:
        msg = _one_line(e)
        # FILE:LINE: KEY: why   (or FILE: invalid TOML: ... (at line L, column C))
        assert re.match(rf"{re.escape(str(path))}(:\d+: .+?: |: invalid TOML: )", msg), msg
        TALLY[kind, "refused"] += 1
        return "refused"
    spec = s.scene
    for v in [*spec.terrain.height_range, spec.terrain.size_m, spec.sea_level, *spec.vegetation_scale().values()]:
        assert math.isfinite(v)
    for o in spec.objects:
        assert all(math.isfinite(x) for x in (*o.position, *o.rotation, *o.scale, *o.tint))
        assert (o.kind is None) != (o.gltf is None)
    for li in spec.lights:
        assert all(math.isfinite(x) for x in (*li.position, *li.color, li.intensity, li.radius))
    TALLY[kind, "accepted"] += 1
    return "loaded"


@fuzz
@given(data=st.data())
def test_fuzzed_scene_documents_load_or_refuse_naming_the_key(folder, data):
    base = data.draw(st.sampled_from(SCENE_BASES), label="base")
    doc = mutated(data, base, SCENE_KEYS, SCENE_VALUES)
    _scene_case(folder, toml_text(doc), "scene TOML (in-process)")


@pytest.mark.parametrize("text, key", [
    ("exposure = " + "9" * 400, "exposure"),                           # an int beyond a float
    ("[passes.ssao]\namount = " + "9" * 400, "passes.ssao.amount"),
    ('[[objects]]\nkind = "barrel"\nposition = [1, 2]\nscale = ' + "9" * 400, "objects[0].scale"),
    ('"a\\nb" = 1', '"a\\nb"'),                                        # a key holding a newline
    ('[terrain]\nheightmap = "' + "a" * 300 + '.png"', "terrain.heightmap"),   # name too long
    ('[terrain]\nheightmap = "~nosuchuser/m.png"', "terrain.heightmap"),
])
def test_scene_values_that_crashed_the_loader_are_refused(folder, text, key):
    assert _scene_case(folder, text, "scene TOML (regressions)") == "refused"
    with pytest.raises(UsageError) as e:
        scene_file.load(folder / "case.toml")
    assert f": {key}: " in str(e.value)


def test_a_huge_integer_literal_is_invalid_toml_not_a_crash(folder):
    """tomllib raises ValueError (not TOMLDecodeError) on an integer over Python's 4300 digits."""
    assert _scene_case(folder, "exposure = " + "9" * 5000, "scene TOML (regressions)") == "refused"


def _render_argv(scene: Path, out: Path) -> list[str]:
    return ["render", "--scene", str(scene), "--width", "32", "--height", "18", "--preset", "low", "--out", str(out)]


def _picks(default: list[int]):
    return dict(count=8) if ALL_COPIES else dict(picks=default)


@pytest.mark.parametrize("which", ["island", "rich"])
def test_corrupted_scene_files_render_or_fail_cleanly(tmp_path, folder, which):
    valid = ISLAND if which == "island" else folder / "rich.toml"
    beside = () if which == "island" else (folder / "map.npy", folder / "cube.glb")
    outcomes = check_corrupted_copies(valid, _render_argv, tmp_path, f"scene TOML {which} (corrupted)",
                                      beside=beside, **_picks([6] if which == "island" else [3, 6]))
    assert sum(outcomes.values()) >= 1


# ---------------------------------------------------------------- 2. camera paths

PATH_NAMES = ["12:30", "24:00", "7:5", "-1:00", "", "x"]
PATH_KEY = st.one_of(st.sampled_from(list(PATH_KEYS) + ["keyframe"]), st.text(max_size=6))
PATH_VALUES = _values(PATH_NAMES, PATH_KEY)
PATH_BASE = tomllib.loads(BEACH.read_text())
PATH_BASE_FULL = {"keyframe": [dict(k, time_of_day="17:00", focus=40.0, fov=55.0) for k in PATH_BASE["keyframe"]]}


@fuzz
@given(data=st.data())
def test_fuzzed_camera_paths_load_or_refuse_naming_the_key(tmp_path_factory, data):
    base = data.draw(st.sampled_from([PATH_BASE, PATH_BASE_FULL]), label="base")
    doc = mutated(data, base, PATH_KEY, PATH_VALUES)
    f = tmp_path_factory.getbasetemp() / "fuzz-path.toml"
    f.write_text(toml_text(doc), encoding="utf-8")
    kind = "camera path (in-process)"
    TALLY[kind, "cases"] += 1
    try:
        path = load_path(f)
    except UsageError as e:
        msg = _one_line(e)
        assert re.match(rf"(--path )?{re.escape(str(f))}: ", msg), msg
        TALLY[kind, "refused"] += 1
        return
    s = path.sample(np.linspace(path.start, path.end, 7))
    for a in (s.position, s.look_at, s.hours, s.focus, s.fov):
        assert a is None or np.all(np.isfinite(a))
    TALLY[kind, "accepted"] += 1


def test_camera_path_with_a_huge_integer_is_refused(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text("[[keyframe]]\ntime = 0\nposition = [" + "9" * 400 + ", 0, 0]\nlook_at = [0, 0, 1]\n")
    with pytest.raises(UsageError, match="keyframe 1: position"):
        load_path(f)
    f.write_text("[[keyframe]]\ntime = " + "9" * 5000 + "\n")
    with pytest.raises(UsageError, match="not valid TOML"):
        load_path(f)


def test_corrupted_camera_paths_render_or_fail_cleanly(tmp_path):
    def argv(path, out):
        return ["sequence", "--path", str(path), "--frames", "0:1", "--width", "32", "--height", "18",
                "--preset", "low", "--out", str(out.parent)]

    outcomes = check_corrupted_copies(BEACH, argv, tmp_path, "camera path (corrupted)", out_name="frame_00000.png",
                                      **_picks([6]))
    assert sum(outcomes.values()) >= 1


# ---------------------------------------------------------------- 3. heightmaps

DTYPES = ["uint8", "uint16", "int16", "int32", "uint32", "int64", "float16", "float32", "float64", ">f4", ">u2",
          "bool", "complex64"]
small_arrays = st.sampled_from(DTYPES).flatmap(
    lambda dt: hnp.arrays(np.dtype(dt), hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=6)))
big_arrays = st.builds(lambda shape, dt, v: np.full(shape, v if dt != "uint16" or math.isfinite(v) else 65535, dt),
                       st.sampled_from([(2, 70000), (70000, 2), (2, H.MAX_SIDE), (1100, 1100), (1, 3000), (2, 2)]),
                       st.sampled_from(["uint16", "float32", "float64"]),
                       st.sampled_from([0.0, 1.0, 0.25, math.nan, math.inf]))
arrays = st.one_of(small_arrays, small_arrays, big_arrays)


def _check_map(path: Path, **raw) -> str:
    kind = f"heightmap {path.suffix} (in-process)"
    TALLY[kind, "cases"] += 1
    try:
        v = H.read_values(path, **raw)
    except UsageError as e:
        assert _one_line(e).startswith(f"heightmap {path}: ")
        TALLY[kind, "refused"] += 1
        return "refused"
    assert v.ndim == 2 and min(v.shape) >= 2 and np.all(np.isfinite(v)) and v.min() >= 0 and v.max() <= 1
    h, spacing = H.heightmap_grid(v, 256.0, -5.0, 40.0)
    cells = H.grid_cells(v.shape)
    assert h.shape == (cells + 1, cells + 1) and spacing == 256.0 / cells
    assert np.all(np.isfinite(h)) and h.min() >= -5.0 - 1e-3 and h.max() <= 40.0 + 1e-3
    TALLY[kind, "accepted"] += 1
    return "loaded"


@fuzz
@given(a=arrays, raw_dtype=st.sampled_from(H.RAW_DTYPES), off=st.sampled_from([0, 0, 1, -1]))
def test_fuzzed_heightmap_arrays_load_or_refuse(tmp_path_factory, a, raw_dtype, off):
    import warnings

    from PIL import Image

    d = tmp_path_factory.getbasetemp()
    np.save(d / "fuzz.npy", a)
    _check_map(d / "fuzz.npy")
    a.tofile(d / "fuzz.raw")   # the same bytes read as a .raw of the declared size and dtype
    rows, cols = (a.shape + (1, 1))[:2] if a.ndim else (1, 1)
    _check_map(d / "fuzz.raw", width=max(2, cols + off), height=max(2, rows), dtype=raw_dtype)
    if a.ndim == 2 and a.dtype.kind in "ub" and a.size:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            Image.fromarray(a.astype(np.uint16 if a.dtype.itemsize > 1 else np.uint8)).save(d / "fuzz.png")
        fits = min(a.shape) >= 2 and max(a.shape) <= H.MAX_SIDE   # 8-bit PNGs load too (with a note)
        assert _check_map(d / "fuzz.png") == ("loaded" if fits else "refused")


@pytest.mark.parametrize("shape, dtype", [((0, 5), "float32"), ((5, 0), "float64"), ((0, 0), "float16")])
def test_empty_float_heightmaps_are_refused(tmp_path, shape, dtype):
    np.save(tmp_path / "e.npy", np.zeros(shape, dtype))
    assert _check_map(tmp_path / "e.npy") == "refused"


def test_heightmap_headers_asking_for_too_much_are_refused_before_reading(tmp_path):
    """A damaged .npy header's shape used to be allocated as given (MemoryError, a traceback)."""
    from PIL import Image

    np.save(tmp_path / "m.npy", np.zeros((16, 16), np.uint16))
    data = (tmp_path / "m.npy").read_bytes().replace(b"(16, 16)", b"(99999999, 99)")
    (tmp_path / "huge.npy").write_bytes(data)
    (tmp_path / "short.npy").write_bytes(data.replace(b"(99999999, 99)", b"(16, 9999)"))
    Image.fromarray(np.zeros((2, H.MAX_SIDE + 1), np.uint16)).save(tmp_path / "wide.png")
    for name, why in (("huge.npy", "at most"), ("short.npy", "truncated"), ("wide.png", "at most")):
        with pytest.raises(UsageError, match=why):
            H.read_values(tmp_path / name)


@pytest.mark.parametrize("fmt, pick", [("png", 6), ("npy", 3), ("raw", 6)])
def test_corrupted_heightmaps_render_or_fail_cleanly(tmp_path, fmt, pick):
    maps = write_heightmaps(tmp_path)
    scene = heightmap_scene(tmp_path, maps[fmt])
    work = tmp_path / "cases"
    work.mkdir()
    outcomes = check_corrupted_copies(maps[fmt], lambda p, out: _render_argv(p.parent / scene.name, out), work,
                                      f"heightmap .{fmt} (corrupted)", beside=(scene,), **_picks([pick]))
    assert sum(outcomes.values()) >= 1


# ---------------------------------------------------------------- 4. glTF

GLTF_NAMES = ["cube.bin", "missing.bin", "data:application/octet-stream;base64,AAAA", "data:,%%", "SCALAR",
              "VEC3", "MAT4", "VEC5", "image/png", "2.0", "1.0", "KHR_draco_mesh_compression", ""]
GLTF_KEYS = st.sampled_from(["accessors", "bufferView", "byteOffset", "byteLength", "byteStride", "count",
                             "componentType", "type", "normalized", "sparse", "buffer", "buffers", "uri",
                             "bufferViews", "meshes", "primitives", "attributes", "POSITION", "NORMAL",
                             "TEXCOORD_0", "TANGENT", "indices", "mode", "material", "materials", "nodes",
                             "children", "mesh", "matrix", "rotation", "scale", "translation", "scenes", "scene",
                             "images", "textures", "source", "extensionsRequired", "asset", "version"])
GLTF_LEAVES = st.one_of(
    st.integers(-3, 8), st.sampled_from([5120, 5121, 5122, 5123, 5125, 5126, 5124, 2**31, 2**40, -2**31, 10**9]),
    st.none(), st.booleans(), st.floats(), st.sampled_from(GLTF_NAMES), st.lists(st.integers(-1, 4), max_size=4),
    st.lists(st.floats(), min_size=3, max_size=16))
GLTF_VALUES = st.recursive(GLTF_LEAVES, lambda kids: st.lists(kids, max_size=3) | st.dictionaries(GLTF_KEYS, kids, max_size=3),
                           max_leaves=5)


def split_gltf(folder: Path) -> Path:
    """The cube as cube.gltf (JSON) + cube.bin (its buffer), from the .glb tests/gltf_cube.py writes."""
    import pygltflib

    g = pygltflib.GLTF2.load_binary(str(write_cube(folder / "split-src.glb")))
    (folder / "cube.bin").write_bytes(g.binary_blob())
    doc = json.loads(g.to_json())
    doc["buffers"][0]["uri"] = "cube.bin"
    (folder / "cube.gltf").write_text(json.dumps(doc))
    return folder / "cube.gltf"


@pytest.fixture(scope="module")
def gltf_base(folder) -> dict:
    return json.loads(split_gltf(folder).read_text())


def _check_gltf(path: Path, kind: str) -> str:
    TALLY[kind, "cases"] += 1
    try:
        m = G.load_gltf(path)
    except UsageError as e:
        assert _one_line(e).startswith(f"glTF {path.resolve()}: ") or _one_line(e).startswith(f"glTF {path}: ")
        TALLY[kind, "refused"] += 1
        return "refused"
    assert m.primitives and len(m.primitives) == len(m.instances)
    for p, inst in zip(m.primitives, m.instances):
        for field in ("position", "normal", "uv", "tangent"):
            assert np.all(np.isfinite(p.vertices[field]))
        assert np.allclose(np.linalg.norm(p.vertices["normal"], axis=1), 1.0, atol=1e-3)
        assert p.indices.dtype == np.uint32 and len(p.indices) % 3 == 0
        assert not len(p.indices) or int(p.indices.max()) < len(p.vertices)
        assert np.all(np.isfinite(inst))
    TALLY[kind, "accepted"] += 1
    return "loaded"


# the fields the accessor reader trusts: each targeted edit sets one of them (of an entry that
# exists, or one past the end) to a wrong value: counts, offsets, types, strides, indices, buffers
GLTF_FIELDS = {"accessors": ["count", "byteOffset", "componentType", "type", "bufferView", "normalized"],
               "bufferViews": ["byteOffset", "byteLength", "byteStride", "buffer"],
               "buffers": ["byteLength", "uri"], "nodes": ["mesh", "children", "matrix", "rotation", "scale"],
               "materials": ["pbrMetallicRoughness"], "textures": ["source"], "images": ["bufferView", "uri"]}
PRIMITIVE_FIELDS = ["indices", "material", "mode", "POSITION", "NORMAL", "TEXCOORD_0", "TANGENT"]


def targeted(data, doc: dict, most: int = 2) -> dict:
    for _ in range(data.draw(st.integers(0, most), label="targeted edits")):
        section = data.draw(st.sampled_from(sorted(GLTF_FIELDS) + ["primitive"]), label="section")
        value = data.draw(GLTF_LEAVES, label="value")
        if section == "primitive":
            prim = doc["meshes"][0]["primitives"][0]
            name = data.draw(st.sampled_from(PRIMITIVE_FIELDS), label="field")
            (prim["attributes"] if name.isupper() else prim)[name] = value
            continue
        entries = doc.setdefault(section, [])
        if not isinstance(entries, list):
            continue
        i = data.draw(st.integers(0, len(entries)), label="entry")
        if i == len(entries):
            entries.append({})
        if isinstance(entries[i], dict):
            entries[i][data.draw(st.sampled_from(GLTF_FIELDS[section]), label="field")] = value
    return doc


@fuzz
@given(data=st.data())
def test_fuzzed_gltf_json_loads_or_refuses(folder, gltf_base, data):
    doc = targeted(data, copy.deepcopy(gltf_base))
    doc = mutated(data, doc, GLTF_KEYS, GLTF_VALUES, most=2)
    n = TALLY["glTF JSON (in-process)", "cases"]
    path = folder / f"fuzz{n % 16}.gltf"   # beside cube.bin; a new name each time defeats load_gltf's cache
    path.write_text(json.dumps(doc))
    _check_gltf(path, "glTF JSON (in-process)")


def _fan_out(doc: dict, levels: int = 24) -> None:
    """Each node lists the next one twice: no loop, but 2**levels paths to the mesh."""
    doc["nodes"] = [{"children": [i + 1, i + 1]} for i in range(levels)] + [{"mesh": 0}]
    doc["scenes"] = [{"nodes": [0]}]


@pytest.mark.parametrize("edit, why", [
    (lambda d: d["nodes"][0].update(children=[0, 0]), "reached twice"),                    # a loop
    (_fan_out, "reached twice"),                                                          # 2**24 paths before
    (lambda d: d["accessors"][0].update(bufferView=None, count=10**9), "more than"),        # 12 GB of zeros before
    (lambda d: d["bufferViews"][0].update(byteStride=-4), "whole numbers"),                 # as_strided out of bounds
    (lambda d: d["bufferViews"][0].update(byteStride=4), "shorter than"),
    (lambda d: d["accessors"][0].update(count=-1), "whole numbers"),
    (lambda d: d["nodes"][0].update(matrix=[float("nan")] * 16), "NaN"),
], ids=["node-loop", "node-fan-out", "count-of-zeros", "negative-stride", "short-stride", "negative-count", "nan-matrix"])
def test_gltf_files_that_hung_or_overran_are_refused(folder, gltf_base, edit, why):
    doc = copy.deepcopy(gltf_base)
    edit(doc)
    path = folder / "regression.gltf"
    path.write_text(json.dumps(doc))
    with pytest.raises(UsageError, match=why):
        G.load_gltf(path)
    assert _check_gltf(path, "glTF JSON (regressions)") == "refused"


def test_zero_normals_and_uvs_give_unit_normals_not_nan_tangents(tmp_path):
    """A file's all-zero NORMALs (and flat UVs) used to become NaN tangents: now the geometry's normals."""
    from gltf_cube import cube_arrays, write_mesh_gltf

    pos, nrm, uv, idx = cube_arrays()
    path = write_mesh_gltf(tmp_path / "zero.glb", pos, np.zeros_like(nrm), np.zeros_like(uv), idx, texture=False)
    assert _check_gltf(path, "glTF JSON (regressions)") == "loaded"
    v = G.load_gltf(path).primitives[0].vertices
    from atoll.scene.objects import smooth_normals

    want = smooth_normals(pos.astype(np.float64), idx.astype(np.uint32))
    assert np.allclose(v["normal"], want, atol=1e-5) and np.all(np.isfinite(v["tangent"]))


def test_the_split_gltf_base_loads(folder):
    assert _check_gltf(split_gltf(folder), "glTF JSON (base)") == "loaded"


@pytest.mark.parametrize("which, pick", [("glb", 6), ("gltf", 6), ("bin", 3)])
def test_corrupted_gltf_files_render_or_fail_cleanly(tmp_path, which, pick):
    src = tmp_path / "src"
    src.mkdir()
    gltf = write_cube(src / "cube.glb") if which == "glb" else split_gltf(src)
    scene = src / "scene.toml"
    scene.write_text(f'island_objects = false\nisland_lights = false\n[[objects]]\ngltf = "{gltf.name}"\n'
                     "position = [300.0, -120.0]\nscale = 6\n")
    target = {"glb": gltf, "gltf": gltf, "bin": src / "cube.bin"}[which]
    beside = (scene,) + ((src / "cube.bin",) if which == "gltf" else (gltf,) if which == "bin" else ())
    outcomes = check_corrupted_copies(target, lambda p, out: _render_argv(p.parent / "scene.toml", out), tmp_path,
                                      f"glTF .{which} (corrupted)", beside=beside, **_picks([pick]))
    assert sum(outcomes.values()) >= 1


def test_zz_fuzz_inputs_summary(capsys):
    """Print the cases of each kind and how they ended (run with -s to see)."""
    with capsys.disabled():
        for (kind, outcome), n in sorted(TALLY.items()):
            print(f"\nfuzz: {kind}: {outcome} {n}", end="")
    assert all(outcome in ("cases", "accepted", "refused", "rendered") for _, outcome in TALLY)
