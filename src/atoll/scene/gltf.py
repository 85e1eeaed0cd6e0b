"""glTF 2.0 models (.gltf with its buffers, or .glb) -> atoll object meshes and instances.

Read with pygltflib; the vertex data comes out of the accessors with numpy (no per-vertex Python).
- Every triangle primitive becomes one object kind (scene/objects.py: an index range of the one
  vertex array): positions, normals (computed smooth when absent), TEXCOORD_0, tangents (computed
  from the UVs when absent), indices (or none). Points and lines are left out.
- Node transforms (matrix, or translation / rotation / scale) compose down the hierarchy of the
  default scene; a mesh used by several nodes gives several instances of the same kinds.
- glTF is Y-up, atoll Z-up: the model is turned +90 degrees about X ((x, y, z) -> (x, -z, y)).
- Materials: atoll shades objects with its own procedural materials (scene/textures.py), so a
  glTF PBR metal-rough material picks the nearest one by (metallic, roughness) (MATERIAL_PBR) and
  its baseColorFactor becomes the instance tint. A baseColorTexture replaces that material's
  albedo: it becomes an extra layer of the objects' albedo array (scene/textures.py
  add_albedo_layers, resized to the array's 256 x 256, mipped, BC1), sampled at TEXCOORD_0;
  specular, gloss and normal map stay the atoll material's.
- Extensions (scene/gltf_ext.py): KHR_texture_transform, emissive with
  KHR_materials_emissive_strength, KHR_materials_unlit, KHR_draco_mesh_compression (DracoPy),
  KHR_mesh_quantization; sparse accessors.
Malformed, truncated or unsupported files raise UsageError with one line naming the file.
"""

from __future__ import annotations

import base64
import io
import math
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..errors import UsageError
from .textures import MATERIALS

# (metallic, roughness) that each atoll material reads as (its specular / gloss layers)
MATERIAL_PBR = {"roof_metal": (1.0, 0.45), "wood": (0.0, 0.8), "barrel_paint": (0.5, 0.5),
                "container_paint": (0.5, 0.6), "rock": (0.0, 0.95), "gun_metal": (1.0, 0.3)}
Y_UP_TO_Z_UP = np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]], np.float64)

_COMPONENT = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
# Values an accessor without a bufferView may hold: it is `count` zeros, so a file of a few
# bytes could otherwise ask for gigabytes (an accessor with data is bounded by its buffer).
MAX_ELEMENTS = 1 << 24


@dataclass
class Primitive:
    vertices: np.ndarray          # scene/objects.OBJECT_VERTEX
    indices: np.ndarray           # uint32
    tint: tuple                   # (r, g, b, a) linear: baseColorFactor
    material: str                 # the atoll material it maps to
    texture: np.ndarray | None = None   # baseColorTexture (h, w, 3) uint8 sRGB
    texture_id: int | None = None       # its image index in the file (primitives may share one)
    emissive: tuple = (0.0, 0.0, 0.0, 0.0)   # emitted (r, g, b) x strength, and 1 when unlit (gltf_ext)


@dataclass
class GltfModel:
    path: str
    primitives: list[Primitive] = field(default_factory=list)
    instances: list[np.ndarray] = field(default_factory=list)   # per primitive: (N, 4, 4) float64, Z-up
    skipped: int = 0              # non-triangle primitives left out
    load_s: float = 0.0

    def triangles(self) -> int:
        return sum(len(p.indices) // 3 * len(m) for p, m in zip(self.primitives, self.instances))


class _Bad(Exception):
    pass


MAX_FILE_BYTES = 1 << 30        # a .gltf/.glb, and each .bin buffer (read up to its byteLength)
MAX_TEXTURE_PIXELS = 8192 * 8192   # a base-colour image's width x height (the GPU's texture limit)
MAX_DECODED_BYTES = 1 << 30     # every decoded image of one model together (each decoded once)


def _file(path: Path, uri: str, what: str) -> Path:
    """A buffer's or image's URI (percent-encoded, relative) as a file beside the model: inside
    its folder once symlinks are resolved."""
    from urllib.parse import unquote

    from ..io_safety import inside

    name = unquote(uri)
    f = path.parent / name
    if Path(name).is_absolute() or not inside(f, [path.parent]):
        raise _Bad(f"{what} {uri!r} lies outside the model's folder")
    if not f.is_file():
        from ..io_safety import kind_of

        raise _Bad(f"{what} {uri!r} is {kind_of(f.stat().st_mode)}, expected a regular file" if f.exists()
                   else f"{what} {uri!r} not found beside it")
    return f


def load_gltf(path: str | Path) -> GltfModel:
    """The model at `path` (cached per file and modification time)."""
    p = Path(path)
    try:
        st = p.stat()
    except OSError:
        raise UsageError(f"glTF {path}: no such file") from None
    return _load(str(p.resolve()), st.st_mtime_ns, st.st_size)


@lru_cache(maxsize=8)
def _load(path: str, mtime_ns: int, size: int) -> GltfModel:
    import time

    t0 = time.perf_counter()
    try:
        model = _read(Path(path))
    except _Bad as e:
        raise UsageError(f"glTF {path}: {e}") from None
    except UsageError:
        raise
    except Exception as e:   # pygltflib raises whatever its parser hit on a broken file
        why = " ".join(str(e).split())[:200]   # its messages may span lines: the error is one line
        raise UsageError(f"glTF {path}: malformed or truncated ({type(e).__name__}: {why})") from None
    model.load_s = time.perf_counter() - t0
    return model


def _read(path: Path) -> GltfModel:
    import warnings

    import pygltflib

    from ..io_safety import read_regular

    data = read_regular(path, f"glTF {path}", MAX_FILE_BYTES)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if data[:4] == b"glTF":
            if len(data) < 12 or int.from_bytes(data[8:12], "little") > len(data):
                raise _Bad(f"truncated .glb ({len(data)} bytes, the header says "
                           f"{int.from_bytes(data[8:12], 'little') if len(data) >= 12 else '?'})")
            g = pygltflib.GLTF2.load_from_bytes(data)
        elif path.suffix.lower() == ".glb":
            raise _Bad("not a .glb file (no glTF header)")
        else:
            g = pygltflib.GLTF2.from_json(data.decode("utf-8"))
    if g is None:
        raise _Bad("no JSON chunk")
    if not str(getattr(g.asset, "version", "2.0") or "2.0").startswith("2"):
        raise _Bad(f"glTF version {g.asset.version}: only 2.0 is supported")
    from .gltf_ext import check_required

    check_required(g, _Bad)   # e.g. meshopt compression: the accessors cannot be read
    buffers = [_buffer(g, b, path) for b in g.buffers]
    reader = _Accessors(g, buffers)

    model = GltfModel(str(path))
    kinds: dict[int, list[int]] = {}   # mesh index -> its primitives' indices in model.primitives
    for mi, mesh in enumerate(g.meshes):
        kinds[mi] = []
        for prim in mesh.primitives:
            if prim.mode not in (None, 4):
                model.skipped += 1
                continue
            kinds[mi].append(len(model.primitives))
            model.primitives.append(_primitive(reader, prim, path))
            model.instances.append(np.zeros((0, 4, 4)))
    if not model.primitives:
        raise _Bad("no triangle meshes")
    for mi, world in _mesh_nodes(g):
        for k in kinds.get(mi, []):
            model.instances[k] = np.concatenate([model.instances[k], (Y_UP_TO_Z_UP @ world)[None]])
    if not any(len(m) for m in model.instances):
        raise _Bad("the scene's nodes place no mesh")
    return model


def _buffer(g, b, path: Path) -> bytes:
    if b.uri is None:
        blob = g.binary_blob()
        if blob is None:
            raise _Bad("a buffer refers to the .glb's binary chunk, which is missing")
        return bytes(blob)
    if b.uri.startswith("data:"):
        try:
            return base64.b64decode(b.uri.split(",", 1)[1], validate=True)
        except (IndexError, ValueError):
            raise _Bad("a buffer's data URI is not base64") from None
    f = _file(path, b.uri, "buffer file")
    if not _whole(b.byteLength):
        raise _Bad(f"buffer {b.uri!r}: byteLength must be a whole number >= 0")
    from ..io_safety import read_regular

    try:   # its byteLength, not the whole file (which may be far larger)
        return read_regular(f, f"buffer file {b.uri!r}", MAX_FILE_BYTES, length=b.byteLength)
    except UsageError as e:
        raise _Bad(str(e)) from None


class _Accessors:
    def __init__(self, g, buffers):
        self.g, self.buffers = g, buffers
        self.images: dict[int, np.ndarray] = {}   # image index -> decoded RGB: each decoded once
        self.decoded = 0                          # bytes of self.images

    def view_bytes(self, index: int) -> tuple[bytes, int, int]:
        if index is None or not 0 <= index < len(self.g.bufferViews):
            raise _Bad(f"bufferView {index} does not exist")
        v = self.g.bufferViews[index]
        if not 0 <= v.buffer < len(self.buffers):
            raise _Bad(f"bufferView {index} names buffer {v.buffer}, which does not exist")
        buf = self.buffers[v.buffer]
        start, length, stride = v.byteOffset or 0, v.byteLength, v.byteStride or 0
        if not (_whole(start) and _whole(length) and _whole(stride)):
            raise _Bad(f"bufferView {index}: byteOffset, byteLength and byteStride must be whole numbers >= 0")
        if start + length > len(buf):
            raise _Bad(f"bufferView {index} runs past the end of its buffer (truncated file?)")
        return buf, start, stride

    def read(self, index: int) -> np.ndarray:
        """(count, width) array of an accessor, normalised integers scaled to 0..1 / -1..1."""
        if index is None or not 0 <= index < len(self.g.accessors):
            raise _Bad(f"accessor {index} does not exist")
        a = self.g.accessors[index]
        if a.componentType not in _COMPONENT or a.type not in _WIDTH:
            raise _Bad(f"accessor {index}: unsupported component type {a.componentType} / {a.type}")
        dt, width = np.dtype(_COMPONENT[a.componentType]).newbyteorder("<"), _WIDTH[a.type]
        if not (_whole(a.count) and _whole(a.byteOffset or 0)):
            raise _Bad(f"accessor {index}: count and byteOffset must be whole numbers >= 0")
        if a.bufferView is None:   # zeros: only the count bounds them (with a bufferView, its bytes do)
            if a.count * width > MAX_ELEMENTS:
                raise _Bad(f"accessor {index}: {a.count} x {width} zeros (no bufferView), more than the "
                           f"{MAX_ELEMENTS} supported")
            return self._sparse(index, a, np.zeros((a.count, width), np.float32), dt, width)
        buf, start, stride = self.view_bytes(a.bufferView)
        start += a.byteOffset or 0
        elem = dt.itemsize * width
        stride = stride or elem
        if stride < elem:   # also keeps as_strided below inside the bytes it was given
            raise _Bad(f"accessor {index}: byteStride {stride} is shorter than its {elem}-byte elements")
        end = start + stride * (a.count - 1) + elem if a.count else start
        if end > len(buf):
            raise _Bad(f"accessor {index} runs past the end of its buffer (truncated file?)")
        raw = np.frombuffer(buf, np.uint8, end - start, start)
        if stride == elem:
            out = raw.view(dt).reshape(a.count, width)
        else:   # interleaved: take each element's bytes out of its stride
            rows = np.lib.stride_tricks.as_strided(raw, (a.count, elem), (stride, 1))
            out = np.ascontiguousarray(rows).view(dt).reshape(a.count, width)
        out = self._sparse(index, a, out, dt, width)
        if a.normalized and dt.kind in "iu":
            out = np.maximum(out / float(np.iinfo(dt).max), -1.0)
        return out

    def _sparse(self, index, a, out, dt, width):
        if a.sparse is None:
            return out
        from .gltf_ext import apply_sparse

        return apply_sparse(self, index, a, out, dt, width, _Bad)


def _whole(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and v >= 0


def _attribute(reader, prim, name: str, width: int, count: int | None = None, draco: dict | None = None):
    if draco is not None and name in draco:   # a Draco-compressed primitive's decoded attribute
        a = draco[name]
    else:
        index = getattr(prim.attributes, name, None)
        if index is None:
            return None
        a = reader.read(index)
    if a.shape[1] != width or (count is not None and len(a) != count):
        raise _Bad(f"attribute {name} has shape {a.shape}, expected ({count}, {width})")
    out = a.astype(np.float64)
    if not np.all(np.isfinite(out)):
        raise _Bad(f"attribute {name} holds NaN or infinite values")
    return out


def _primitive(reader, prim, path: Path) -> Primitive:
    from .objects import OBJECT_VERTEX, MAT, smooth_normals, uv_tangents

    from .gltf_ext import draco_arrays, texture_uv

    draco = draco_arrays(reader, prim, _Bad)
    pos = _attribute(reader, prim, "POSITION", 3, draco=draco)
    if pos is None:
        raise _Bad("a primitive has no POSITION")
    n = len(pos)
    if draco is not None:
        idx = draco["indices"]
    elif prim.indices is not None:
        idx = reader.read(prim.indices).reshape(-1)
        if idx.dtype.kind not in "u":
            raise _Bad("indices must be unsigned integers")
        idx = idx.astype(np.uint32)
    else:
        idx = np.arange(n, dtype=np.uint32)
    idx = idx[: len(idx) // 3 * 3]
    if len(idx) and int(idx.max()) >= n:
        raise _Bad(f"an index ({int(idx.max())}) points past the {n} vertices")
    nrm = _attribute(reader, prim, "NORMAL", 3, n, draco)
    if nrm is None:
        nrm = smooth_normals(pos, idx)
    bad = np.linalg.norm(nrm, axis=1) < 1e-12
    if bad.any():   # zero normals (in the file, or of degenerate triangles): the geometry's, else +Y
        nrm = nrm.copy()
        nrm[bad] = smooth_normals(pos, idx)[bad]
        nrm[np.linalg.norm(nrm, axis=1) < 1e-12] = (0.0, 1.0, 0.0)
    nrm = nrm / np.linalg.norm(nrm, axis=1, keepdims=True)
    uv = _attribute(reader, prim, "TEXCOORD_0", 2, n, draco)
    uv = np.zeros((n, 2)) if uv is None else uv
    material, tint, image, extras = _material(reader, prim.material, path)
    uv = texture_uv(reader, prim, extras["texture_info"], uv, lambda name: _attribute(reader, prim, name, 2, n, draco))
    tan = _attribute(reader, prim, "TANGENT", 4, n, draco)
    if tan is None:
        tan = uv_tangents(pos, nrm, uv, idx)
    v = np.zeros(n, OBJECT_VERTEX)
    v["position"], v["normal"], v["uv"], v["tangent"] = pos, nrm, uv, tan
    v["material"] = MAT[material]
    return Primitive(v, idx, tint, material, *(image or (None, None)),
                     emissive=(*extras["emissive"], 1.0 if extras["unlit"] else 0.0))


def _material(reader, index, path: Path) -> tuple[str, tuple, tuple | None, dict]:
    """(nearest atoll material, tint, (base-colour texture, image index) or None, extras: emissive,
    unlit, texture_info (gltf_ext.material_extras))."""
    from .gltf_ext import material_extras

    g = reader.g
    if index is None:   # glTF's default material: white, metallic 1, rough 1
        return (min(MATERIALS, key=lambda m: math.dist(MATERIAL_PBR[m], (1.0, 1.0))), (1.0, 1.0, 1.0, 1.0), None,
                dict(material_extras(None), texture_info=None))
    if not 0 <= index < len(g.materials):
        raise _Bad(f"material {index} does not exist")
    extras = dict(material_extras(g.materials[index]), texture_info=None)
    pbr = g.materials[index].pbrMetallicRoughness
    metal = 1.0 if pbr is None or pbr.metallicFactor is None else float(pbr.metallicFactor)
    rough = 1.0 if pbr is None or pbr.roughnessFactor is None else float(pbr.roughnessFactor)
    tint = np.array(pbr.baseColorFactor if pbr is not None and pbr.baseColorFactor else (1, 1, 1, 1), np.float64)
    image = None
    if pbr is not None and pbr.baseColorTexture is not None:
        image = _texture(reader, pbr.baseColorTexture.index, path)
        extras["texture_info"] = pbr.baseColorTexture
    name = min(MATERIALS, key=lambda m: math.dist(MATERIAL_PBR[m], (metal, rough)))
    return name, tuple(float(x) for x in tint), image, extras


def _texture(reader, tex_index, path: Path) -> tuple[np.ndarray, int]:
    """(the base-colour texture's RGB as uint8, its image index)."""
    g = reader.g
    try:
        source = g.textures[tex_index].source
        img = g.images[source]
    except (IndexError, TypeError):
        raise _Bad(f"texture {tex_index} or its image does not exist") from None
    if source in reader.images:   # several textures (materials) of one image: decoded once
        return reader.images[source], source
    if img.bufferView is not None:
        buf, start, _ = reader.view_bytes(img.bufferView)
        raw = buf[start:start + g.bufferViews[img.bufferView].byteLength]
    elif img.uri and img.uri.startswith("data:"):
        raw = base64.b64decode(img.uri.split(",", 1)[1])
    elif img.uri:
        from ..io_safety import read_regular

        try:
            raw = read_regular(_file(path, img.uri, "image"), f"image {img.uri!r}", MAX_FILE_BYTES)
        except UsageError as e:
            raise _Bad(str(e)) from None
    else:
        raise _Bad(f"image {img.uri!r} not found")
    from ..io_safety import open_image

    try:
        with open_image(io.BytesIO(raw)) as im:
            w, h = im.size
            if w * h > MAX_TEXTURE_PIXELS:
                raise _Bad(f"image of texture {tex_index} is {w} x {h}: more than {MAX_TEXTURE_PIXELS} pixels")
            if reader.decoded + w * h * 3 > MAX_DECODED_BYTES:
                raise _Bad(f"image of texture {tex_index} ({w} x {h}): the model's images need more than "
                           f"{MAX_DECODED_BYTES >> 20} MB decoded")
            rgb = np.asarray(im.convert("RGB"), np.uint8)
    except _Bad:
        raise
    except MemoryError:
        raise _Bad(f"image of texture {tex_index}: out of memory decoding it") from None
    except Exception as e:
        raise _Bad(f"image of texture {tex_index} is unreadable ({' '.join(str(e).split())[:200] or type(e).__name__})") from None
    reader.images[source] = rgb
    reader.decoded += rgb.nbytes
    return rgb, source


def _local(node) -> np.ndarray:
    if node.matrix is not None and len(node.matrix) == 16:
        return np.asarray(node.matrix, np.float64).reshape(4, 4).T   # column-major in the file
    m = np.eye(4)
    x, y, z, w = node.rotation if node.rotation else (0.0, 0.0, 0.0, 1.0)
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    m[:3, :3] = r * np.asarray(node.scale if node.scale else (1.0, 1.0, 1.0))[None, :]
    m[:3, 3] = node.translation if node.translation else (0.0, 0.0, 0.0)
    return m


def _mesh_nodes(g):
    """(mesh index, world matrix) for every node with a mesh under the default scene's roots."""
    if g.scenes:
        s = g.scenes[g.scene if g.scene is not None and 0 <= g.scene < len(g.scenes) else 0]
        roots = list(s.nodes or [])
    else:   # no scenes: every node that is nobody's child
        children = {c for nd in g.nodes for c in (nd.children or [])}
        roots = [i for i in range(len(g.nodes)) if i not in children]
    stack = [(r, np.eye(4)) for r in roots]
    seen: set[int] = set()
    while stack:   # the node graph (a handful of nodes), not per vertex
        i, parent = stack.pop()
        if not isinstance(i, int) or not 0 <= i < len(g.nodes):
            raise _Bad(f"node {i} does not exist")
        if i in seen:   # glTF's nodes form disjoint trees; a loop or shared child would repeat (or never end)
            raise _Bad(f"node {i} is reached twice (the node hierarchy loops or shares a child)")
        seen.add(i)
        nd = g.nodes[i]
        world = parent @ _local(nd)
        if not np.all(np.isfinite(world)):
            raise _Bad(f"node {i}'s transform holds NaN or infinite values")
        if nd.mesh is not None:
            if not 0 <= nd.mesh < len(g.meshes):
                raise _Bad(f"node {i} names mesh {nd.mesh}, which does not exist")
            yield nd.mesh, world
        stack.extend((c, world) for c in (nd.children or []))
