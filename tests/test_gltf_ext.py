"""glTF beyond the core (scene/gltf_ext.py), on files the tests make: a texture transform shows
the part of the texture it selects, an unlit black material with an emissive colour shows that
colour, a sparse accessor's rows replace the base values, Draco decodes (where DracoPy is
installed), `fit = metres` sizes a model; and 8-bit RGB heightmaps render with their heights."""

from __future__ import annotations

import io
import warnings

import numpy as np
import pygltflib
import pytest
from PIL import Image

from atoll.api import Settings
from atoll.scene.gltf import load_gltf

from gltf_cube import cube_arrays, write_cube, write_mesh_gltf
from test_scene_files import BARE, FLAT, SIZE, _positions, _scene

GROUND = f'{BARE}[terrain]\nheightmap = "flat.npy"\nsize_m = 256\nheight_range = [-2.0, 0.0]\n'
VIEW = dict(eye=(26.0, -12.0, 13.0), look_at=(10.0, 5.0, 3.5), params=FLAT, disable=("vegetation",), **SIZE)
OBJ = '[[objects]]\ngltf = "{name}"\nposition = [10.0, 5.0, 1.0]\nscale = 6.0\n'


def _two_colour_png() -> bytes:
    img = np.zeros((16, 16, 3), np.uint8)
    img[:, :8] = (230, 20, 20)     # left half red
    img[:, 8:] = (20, 20, 230)     # right half blue
    buf = io.BytesIO()
    Image.fromarray(img).save(buf, format="PNG")
    return buf.getvalue()


def _render_object(renderer, tmp_path, name):
    np.save(tmp_path / "flat.npy", np.full((9, 9), 0.5))
    frame = renderer.render(Settings.from_scene(_scene(tmp_path, GROUND + OBJ.format(name=name)), **VIEW))
    p, _ = _positions(frame, renderer.capture)
    inside = np.all((p > [6.9, 1.9, 0.9]) & (p < [13.1, 8.1, 7.1]), axis=-1)   # the 6 m box's pixels
    assert inside.sum() > 200
    return frame.image[inside][:, :3].astype(float)


def test_texture_transform_selects_the_part_of_the_texture(renderer, tmp_path):
    def transform(g, blob):   # u' = 0.5 + 0.45 u: only the right (blue) half is sampled
        g.materials[0].pbrMetallicRoughness.baseColorTexture.extensions = {
            "KHR_texture_transform": {"offset": [0.52, 0.0], "scale": [0.45, 1.0]}}
        g.extensionsUsed = g.extensionsRequired = ["KHR_texture_transform"]
        return blob

    write_cube(tmp_path / "plain.glb", png=_two_colour_png())
    write_cube(tmp_path / "moved.glb", png=_two_colour_png(), edit=transform)
    uv = load_gltf(tmp_path / "moved.glb").primitives[0].vertices["uv"]
    assert np.allclose(uv[:, 0].min(), 0.52) and np.allclose(uv[:, 0].max(), 0.97)
    both = _render_object(renderer, tmp_path, "plain.glb")
    blue = _render_object(renderer, tmp_path, "moved.glb")
    red_px = lambda px: np.mean(px[:, 0] > 1.5 * px[:, 2])
    assert red_px(both) > 0.2, "without the transform both halves show"
    assert red_px(blue) < 0.02 and blue[:, 2].mean() > 2 * blue[:, 0].mean(), "with it only the blue half"


def test_unlit_emissive_material_shows_its_emissive_colour(renderer, tmp_path):
    def glow(g, blob):   # a car's paint as exporters write it: black base, colour in emissive, unlit
        m = g.materials[0]
        m.emissiveFactor = [1.0, 0.5, 0.0]
        m.extensions = {"KHR_materials_unlit": {}, "KHR_materials_emissive_strength": {"emissiveStrength": 1.0}}
        g.extensionsUsed = ["KHR_materials_unlit", "KHR_materials_emissive_strength"]
        return blob

    write_cube(tmp_path / "black.glb", texture=False, base_colour=(0.0, 0.0, 0.0, 1.0))
    write_cube(tmp_path / "glow.glb", texture=False, base_colour=(0.0, 0.0, 0.0, 1.0), edit=glow)
    assert load_gltf(tmp_path / "glow.glb").primitives[0].emissive == (1.0, 0.5, 0.0, 1.0)
    dark = _render_object(renderer, tmp_path, "black.glb")
    lit = _render_object(renderer, tmp_path, "glow.glb")
    r, g, b = lit.mean(0)
    # black paint stays dark (lit only by the warm sun's specular): far from the emissive orange
    assert dark.mean() < 80 and dark[:, 0].mean() < 0.4 * r, "black paint: dark, no orange"
    # (the resolve's tropical grade clips the red of an emissive 1.0: g / r reaches ~0.85)
    assert r > 150 and 0.3 * r < g < 0.9 * r and b < 0.3 * r, f"orange, every face alike: {lit.mean(0)}"
    assert lit[:, 0].std() < 25, "unlit: no shading from face to face"


def test_sparse_accessor_replaces_rows(renderer, tmp_path):
    pos, nrm, uv, idx = cube_arrays()
    bent = pos.copy()
    bent[:4] += (0.0, 40.0, 0.0)   # the base data has one face pulled 40 m away; sparse puts it back

    def sparse(g, blob):
        rows = np.arange(4, dtype=np.uint16).tobytes()
        vals = pos[:4].astype(np.float32).tobytes()
        start = len(blob)
        blob = blob + rows + vals   # 8 bytes of indices: vals stay 4-aligned
        g.bufferViews += [pygltflib.BufferView(buffer=0, byteOffset=start, byteLength=len(rows)),
                          pygltflib.BufferView(buffer=0, byteOffset=start + 8, byteLength=len(vals))]
        n = len(g.bufferViews)
        g.accessors[0].sparse = pygltflib.Sparse(
            count=4, indices=pygltflib.AccessorSparseIndices(bufferView=n - 2, componentType=5123),
            values=pygltflib.AccessorSparseValues(bufferView=n - 1))
        return blob

    write_mesh_gltf(tmp_path / "sparse.glb", bent, nrm, uv, idx, texture=False, edit=sparse)
    got = load_gltf(tmp_path / "sparse.glb").primitives[0].vertices["position"]
    assert np.allclose(got, pos)
    px = _render_object(renderer, tmp_path, "sparse.glb")   # renders, within its 6 m box
    assert len(px) > 200


def test_draco_compressed_cube_decodes(tmp_path):
    DracoPy = pytest.importorskip("DracoPy")
    pos, nrm, uv, idx = cube_arrays()
    packed = DracoPy.encode(pos, idx.reshape(-1, 3).astype(np.uint32), normals=nrm.astype(np.float64),
                            tex_coord=uv.astype(np.float64), preserve_order=True, quantization_bits=16)
    ids = {a["attribute_type"]: a["unique_id"] for a in DracoPy.decode(packed).attributes}

    def draco(g, blob):
        start = len(blob)
        blob = blob + packed
        g.bufferViews.append(pygltflib.BufferView(buffer=0, byteOffset=start, byteLength=len(packed)))
        g.meshes[0].primitives[0].extensions = {"KHR_draco_mesh_compression": {
            "bufferView": len(g.bufferViews) - 1,
            "attributes": {"POSITION": ids[0], "NORMAL": ids[1], "TEXCOORD_0": ids[3]}}}
        g.extensionsUsed = g.extensionsRequired = ["KHR_draco_mesh_compression"]
        return blob

    write_mesh_gltf(tmp_path / "draco.glb", pos + 100.0, nrm, uv, idx, texture=False, edit=draco)
    prim = load_gltf(tmp_path / "draco.glb").primitives[0]
    assert np.abs(prim.vertices["position"] - pos).max() < 1e-3, "the compressed data wins over the plain accessors"
    assert len(prim.indices) == len(idx)


def test_fit_scales_a_model_to_a_size(tmp_path):
    from atoll.scene.scene_file import load

    write_cube(tmp_path / "tiny.glb", texture=False, nodes=[{"mesh": 0, "scale": [0.004, 0.004, 0.004]}])
    np.save(tmp_path / "flat.npy", np.full((9, 9), 0.5))
    spec = load(_scene(tmp_path, GROUND + '[[objects]]\ngltf = "tiny.glb"\nposition = [0.0, 0.0]\nfit = 3.0\n'))
    assert np.allclose(spec.objects[0].scale, 3.0 / 0.004)


def test_meshopt_is_refused_with_one_line(tmp_path):
    from atoll.errors import UsageError

    def meshopt(g, blob):
        g.extensionsUsed = g.extensionsRequired = ["EXT_meshopt_compression"]
        return blob

    write_cube(tmp_path / "m.glb", texture=False, edit=meshopt)
    with pytest.raises(UsageError, match="EXT_meshopt_compression"):
        load_gltf(tmp_path / "m.glb")


def test_8bit_rgb_heightmap_renders_with_its_heights(renderer, tmp_path):
    rgb = np.zeros((33, 33, 3), np.uint8)
    rgb[:] = (100, 200, 50)                                   # luminance 0.299*100 + 0.587*200 + 0.114*50
    Image.fromarray(rgb).save(tmp_path / "map.png")
    path = _scene(tmp_path, f'{BARE}[terrain]\nheightmap = "map.png"\nsize_m = 256\nheight_range = [-4.0, 28.0]\n')
    with warnings.catch_warnings(record=True) as notes:
        warnings.simplefilter("always")
        frame = renderer.render(Settings.from_scene(path, eye=(60.0, -90.0, 40.0), look_at=(0.0, 0.0, 0.0),
                                                    params=FLAT, disable=("vegetation",), **SIZE))
    assert any("8-bit PNG" in str(n.message) and "256 height levels" in str(n.message) for n in notes)
    p, hit = _positions(frame, renderer.capture)
    level = -4.0 + (0.299 * 100 + 0.587 * 200 + 0.114 * 50) / 255 * 32.0
    on = hit & (np.abs(p[..., 0]) < 120) & (np.abs(p[..., 1]) < 120)
    assert on.mean() > 0.3 and np.abs(p[on][:, 2] - level).max() < 0.05
    # one named channel instead of the luminance
    path = _scene(tmp_path, f'{BARE}[terrain]\nheightmap = "map.png"\nchannel = "g"\nsize_m = 256\n'
                            'height_range = [-4.0, 28.0]\n')
    frame = renderer.render(Settings.from_scene(path, eye=(60.0, -90.0, 40.0), look_at=(0.0, 0.0, 0.0),
                                                params=FLAT, disable=("vegetation",), **SIZE))
    p, hit = _positions(frame, renderer.capture)
    on = hit & (np.abs(p[..., 0]) < 120) & (np.abs(p[..., 1]) < 120)
    assert np.abs(p[on][:, 2] - (-4.0 + 200 / 255 * 32.0)).max() < 0.05


def test_geotiff_dem_is_stretched_onto_height_range(tmp_path):
    tifffile = pytest.importorskip("tifffile")
    from atoll.scene.heightmap import read_values

    dem = np.linspace(-20.0, 180.0, 40 * 50, dtype=np.float32).reshape(40, 50)
    dem[0, 0] = -32768.0                                   # a no-data sample
    tifffile.imwrite(tmp_path / "dem.tif", dem)
    with warnings.catch_warnings(record=True) as notes:
        warnings.simplefilter("always")
        v = read_values(tmp_path / "dem.tif")
    assert v.shape == (40, 50) and v.min() == 0.0 and v.max() == 1.0 and v[0, 0] == 0.0
    assert np.allclose(v[20, 25], (dem[20, 25] - dem[0, 1]) / (180.0 - dem[0, 1]))
    msg = " ".join(str(n.message) for n in notes)
    assert "TIFF elevations" in msg and "1 no-data" in msg
