"""Makes the example scene's assets, small enough to commit: hill.png (a 16-bit greyscale
heightmap, 129 x 129) and crate.glb (a 1 m textured crate, glTF 2.0 binary).

    python examples/make_assets.py          # rewrites both beside this script

Only numpy, Pillow and pygltflib (atoll's own dependencies); the same bytes on every run.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from PIL import Image

HERE = Path(__file__).resolve().parent
SIDE = 129            # samples a side: the scene's 768 m at 6 m a sample


def hill() -> np.ndarray:
    """0..1 heights, row 0 north: a round hill north-east of the centre falling to the sea in the
    south-west, where the scene's harbour is, with a little deterministic roughness."""
    size_m = 768.0
    c = (np.arange(SIDE) / (SIDE - 1) - 0.5) * size_m
    x, y = np.meshgrid(c, -c)                       # row 0 is north (+y)
    r2 = (x - 100.0) ** 2 + (y - 100.0) ** 2
    h = np.exp(-r2 / (2 * 200.0 ** 2))
    rng = np.random.default_rng(7)
    bumps = rng.normal(size=(17, 17))
    bumps = np.asarray(Image.fromarray(bumps.astype(np.float32)).resize((SIDE, SIDE), Image.BICUBIC))
    h = h + 0.02 * bumps * h
    edge = np.clip(np.minimum.reduce([x + size_m / 2, size_m / 2 - x, y + size_m / 2, size_m / 2 - y]) / 60.0, 0, 1)
    return np.clip(h * edge, 0.0, 1.0)


def write_hill(path: Path) -> None:
    Image.fromarray(np.round(hill() * 65535).astype(np.uint16)).save(path)


def _crate_png() -> bytes:
    t = np.zeros((32, 32, 3), np.uint8)
    t[:] = (150, 105, 60)                             # wood
    t[::8] = t[:, ::8] = (95, 62, 32)                 # planks
    t[:3], t[-3:], t[:, :3], t[:, -3:] = (70, 45, 25), (70, 45, 25), (70, 45, 25), (70, 45, 25)   # frame
    buf = io.BytesIO()
    Image.fromarray(t).save(buf, format="PNG", optimize=True)
    return buf.getvalue()


def write_crate(path: Path) -> None:
    import pygltflib

    pos, nrm, uv, idx = [], [], [], []
    for axis in range(3):
        for sign in (1.0, -1.0):
            n = np.zeros(3)
            n[axis] = sign
            t = np.abs(np.roll(np.eye(3)[axis], 1))
            b = np.cross(n, t)
            base = len(pos)
            pos += [n * 0.5 + (su * t + sv * b) * 0.5 for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
            nrm += [n] * 4
            uv += [(0, 1), (1, 1), (1, 0), (0, 0)]
            idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    pos = np.array(pos, np.float32) + np.float32([0, 0.5, 0])   # its base on the origin (glTF: Y up)
    arrays = [np.array(pos), np.array(nrm, np.float32), np.array(uv, np.float32), np.array(idx, np.uint16)]
    blobs = [a.tobytes() for a in arrays] + [_crate_png()]
    views, data = [], b""
    for blob in blobs:
        views.append(pygltflib.BufferView(buffer=0, byteOffset=len(data), byteLength=len(blob)))
        data += blob + b"\0" * (-len(blob) % 4)
    acc = [pygltflib.Accessor(bufferView=0, componentType=pygltflib.FLOAT, count=24, type="VEC3",
                              min=pos.min(0).tolist(), max=pos.max(0).tolist()),
           pygltflib.Accessor(bufferView=1, componentType=pygltflib.FLOAT, count=24, type="VEC3"),
           pygltflib.Accessor(bufferView=2, componentType=pygltflib.FLOAT, count=24, type="VEC2"),
           pygltflib.Accessor(bufferView=3, componentType=pygltflib.UNSIGNED_SHORT, count=36, type="SCALAR")]
    g = pygltflib.GLTF2(
        asset=pygltflib.Asset(version="2.0", generator="atoll examples/make_assets.py"), scene=0,
        scenes=[pygltflib.Scene(nodes=[0])], nodes=[pygltflib.Node(mesh=0, name="crate")],
        meshes=[pygltflib.Mesh(name="crate", primitives=[pygltflib.Primitive(
            attributes=pygltflib.Attributes(POSITION=0, NORMAL=1, TEXCOORD_0=2), indices=3, material=0)])],
        materials=[pygltflib.Material(name="wood", pbrMetallicRoughness=pygltflib.PbrMetallicRoughness(
            baseColorTexture=pygltflib.TextureInfo(index=0), metallicFactor=0.0, roughnessFactor=0.8))],
        textures=[pygltflib.Texture(source=0)], images=[pygltflib.Image(bufferView=4, mimeType="image/png")],
        accessors=acc, bufferViews=views, buffers=[pygltflib.Buffer(byteLength=len(data))])
    g.set_binary_blob(data)
    g.save_binary(str(path))


if __name__ == "__main__":
    write_hill(HERE / "hill.png")
    write_crate(HERE / "crate.glb")
    for name in ("hill.png", "crate.glb"):
        print(f"wrote examples/{name} ({(HERE / name).stat().st_size} bytes)")
