"""Writes small glTF 2.0 files for the tests with pygltflib: a textured unit cube (24 vertices,
normals, uvs, an embedded PNG base-colour texture), optionally under a parent node, and a
subdivided grid of many triangles for the import timing."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pygltflib
from PIL import Image


def cube_arrays(half: float = 0.5):
    """Positions, normals, uvs, indices of an axis-aligned cube centred on the origin (glTF: Y up)."""
    pos, nrm, uv, idx = [], [], [], []
    for axis in range(3):
        for sign in (1.0, -1.0):
            n = np.zeros(3)
            n[axis] = sign
            t = np.abs(np.roll(np.eye(3)[axis], 1))
            b = np.cross(n, t)
            corners = [n * half + (su * t + sv * b) * half for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
            base = len(pos)
            pos += corners
            nrm += [n] * 4
            uv += [(0, 1), (1, 1), (1, 0), (0, 0)]
            idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    return (np.array(pos, np.float32), np.array(nrm, np.float32), np.array(uv, np.float32),
            np.array(idx, np.uint16))


def _png(colour) -> bytes:
    img = np.zeros((8, 8, 3), np.uint8)
    img[:] = colour
    img[::2, ::2] = (255, 255, 255)   # a checker: the texture mean is not its first texel
    buf = io.BytesIO()
    Image.fromarray(img).save(buf, format="PNG")
    return buf.getvalue()


def write_mesh_gltf(path: Path, pos, nrm, uv, idx, *, nodes=None, texture=True,
                    base_colour=(1.0, 1.0, 1.0, 1.0), metallic=0.0, roughness=0.9, png: bytes | None = None,
                    edit=None) -> Path:
    """A .glb or .gltf (by suffix) of one mesh; nodes: list of dicts (translation, scale,
    rotation, children, mesh) else one node with the mesh. png: the texture's bytes (else an
    orange-red checker); edit(g, blob) -> blob: changes the document (extensions...) before saving."""
    arrays = {"POSITION": (pos, "VEC3"), "NORMAL": (nrm, "VEC3"), "TEXCOORD_0": (uv, "VEC2")}
    arrays = {k: v for k, v in arrays.items() if v[0] is not None}   # nrm=None: no normals
    blobs = [a.tobytes() for a, _ in arrays.values()] + [idx.tobytes()]
    if texture:
        blobs.append(png or _png((200, 60, 30)))
    views, offset = [], 0
    for b in blobs:
        views.append(pygltflib.BufferView(buffer=0, byteOffset=offset, byteLength=len(b)))
        offset += (len(b) + 3) // 4 * 4
    data = b"".join(b + b"\0" * ((4 - len(b) % 4) % 4) for b in blobs)
    acc = [pygltflib.Accessor(bufferView=k, componentType=pygltflib.FLOAT, count=len(a), type=t,
                              min=a.min(0).tolist() if name == "POSITION" else None,
                              max=a.max(0).tolist() if name == "POSITION" else None)
           for k, (name, (a, t)) in enumerate(arrays.items())]
    acc.append(pygltflib.Accessor(bufferView=len(arrays), count=len(idx), type="SCALAR",
                                  componentType=pygltflib.UNSIGNED_SHORT if idx.dtype == np.uint16
                                  else pygltflib.UNSIGNED_INT))
    pbr = pygltflib.PbrMetallicRoughness(baseColorFactor=list(base_colour), metallicFactor=metallic,
                                         roughnessFactor=roughness)
    g = pygltflib.GLTF2(
        asset=pygltflib.Asset(version="2.0"), scene=0, accessors=acc, bufferViews=views,
        meshes=[pygltflib.Mesh(primitives=[pygltflib.Primitive(
            attributes=pygltflib.Attributes(**{name: k for k, name in enumerate(arrays)}), indices=len(arrays),
            material=0)])],
        materials=[pygltflib.Material(pbrMetallicRoughness=pbr)])
    if texture:
        g.images = [pygltflib.Image(bufferView=len(arrays) + 1, mimeType="image/png")]
        g.textures = [pygltflib.Texture(source=0)]
        pbr.baseColorTexture = pygltflib.TextureInfo(index=0)
    nodes = nodes or [{"mesh": 0}]
    g.nodes = [pygltflib.Node(**n) for n in nodes]
    children = {c for n in nodes for c in n.get("children", [])}
    g.scenes = [pygltflib.Scene(nodes=[i for i in range(len(nodes)) if i not in children])]
    if edit is not None:
        data = edit(g, data)
    g.buffers = [pygltflib.Buffer(byteLength=len(data))]
    g.set_binary_blob(data)
    if path.suffix == ".glb":
        g.save_binary(str(path))
    else:
        g.convert_buffers(pygltflib.BufferFormat.DATAURI)
        g.save_json(str(path))
    return path


def write_cube(path: Path, **kw) -> Path:
    return write_mesh_gltf(path, *cube_arrays(), **kw)


def grid_arrays(cells: int):
    """A wavy (cells x cells x 2)-triangle sheet, 1 x 1 in glTF's XZ plane, 32-bit indices."""
    u = np.linspace(-0.5, 0.5, cells + 1)
    x, z = np.meshgrid(u, u)
    y = 0.05 * np.sin(8 * x) * np.cos(8 * z)
    pos = np.stack([x, y, z], -1).reshape(-1, 3).astype(np.float32)
    nrm = np.tile(np.float32([0, 1, 0]), (len(pos), 1))
    uv = np.stack([x + 0.5, z + 0.5], -1).reshape(-1, 2).astype(np.float32)
    jj, ii = np.mgrid[0:cells, 0:cells]
    a = (jj * (cells + 1) + ii).ravel()
    b, c = a + 1, a + cells + 1
    idx = np.stack([a, c, b, b, c, c + 1], -1).ravel().astype(np.uint32)
    return pos, nrm, uv, idx
