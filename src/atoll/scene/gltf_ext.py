"""The glTF extensions and features scene/gltf.py reads beyond the core:

- KHR_texture_transform on the base-colour texture: offset, rotation, scale and texCoord, baked
  into the primitive's UVs (atoll samples all of an object's maps at one UV, with repeat).
- emissiveFactor and KHR_materials_emissive_strength: emitted colour x strength, added to the
  shaded colour (gpu/objects_main.wgsl), in units of a white matte surface in the frame's light.
- KHR_materials_unlit: the base colour (factor x texture) shown as is, no lighting.
- Sparse accessors: the base values (or zeros) with the sparse indices' rows replaced.
- KHR_draco_mesh_compression through DracoPy (`pip install 'atoll[draco]'`).
- KHR_mesh_quantization: integer attributes (normalised or not) are read as floats anyway.
Any other required extension (EXT_meshopt_compression: no maintained Python decoder wheel) is
refused with one line naming it.
"""

from __future__ import annotations

import math

import numpy as np

TEXTURE_TRANSFORM = "KHR_texture_transform"
EMISSIVE_STRENGTH = "KHR_materials_emissive_strength"
UNLIT = "KHR_materials_unlit"
DRACO = "KHR_draco_mesh_compression"
QUANTIZATION = "KHR_mesh_quantization"
SUPPORTED = (TEXTURE_TRANSFORM, EMISSIVE_STRENGTH, UNLIT, DRACO, QUANTIZATION)


def check_required(g, bad) -> None:
    """Refuse a file that requires an extension this reader cannot honour."""
    for name in g.extensionsRequired or []:
        if name == DRACO:
            try:
                import DracoPy  # noqa: F401
            except ImportError:
                raise bad(f"needs {DRACO}: pip install 'atoll[draco]' (DracoPy) to read it") from None
        elif name not in SUPPORTED:
            hint = " (no maintained Python decoder: re-export without compression)" if "meshopt" in name else ""
            raise bad(f"needs glTF extension {name} (not supported{hint}; supported: {', '.join(SUPPORTED)})")


def _ext(obj, name):
    ext = getattr(obj, "extensions", None) or {}
    return ext.get(name) if isinstance(ext, dict) else None


# ------------------------------------------------------------------ sparse accessors

def apply_sparse(reader, index: int, a, out: np.ndarray, dtype, width: int, bad) -> np.ndarray:
    """`out` (count, width) with the sparse rows of accessor `a` replaced."""
    from .gltf import _COMPONENT

    sp = a.sparse
    n = sp.count
    if not (isinstance(n, int) and 1 <= n <= max(a.count, 1)):
        raise bad(f"accessor {index}: sparse count {n} (must be 1..{a.count})")
    ind, val = sp.indices, sp.values
    if ind is None or val is None or ind.componentType not in (5121, 5123, 5125):
        raise bad(f"accessor {index}: sparse indices must be unsigned integers with values")
    idx = _view_array(reader, ind.bufferView, ind.byteOffset or 0, np.dtype(_COMPONENT[ind.componentType]), n, 1,
                      index, bad).reshape(-1).astype(np.int64)
    if idx.max() >= a.count:
        raise bad(f"accessor {index}: a sparse index ({int(idx.max())}) is past its {a.count} elements")
    vals = _view_array(reader, val.bufferView, val.byteOffset or 0, dtype, n, width, index, bad)
    out = np.array(out, dtype=np.result_type(out.dtype, vals.dtype), copy=True)
    out[idx] = vals
    return out


def _view_array(reader, view, offset, dtype, count, width, index, bad) -> np.ndarray:
    buf, start, _ = reader.view_bytes(view)
    start += offset
    nbytes = dtype.itemsize * width * count
    if start + nbytes > len(buf):
        raise bad(f"accessor {index}: sparse data runs past the end of its buffer")
    return np.frombuffer(buf, dtype.newbyteorder("<"), count * width, start).reshape(count, width)


# ------------------------------------------------------------------ Draco

def draco_arrays(reader, prim, bad) -> dict | None:
    """{attribute name: (n, width) array, "indices": (m,) uint32} of a Draco-compressed primitive,
    or None when it is not compressed."""
    d = _ext(prim, DRACO)
    if d is None:
        return None
    try:
        import DracoPy
    except ImportError:
        raise bad(f"a primitive uses {DRACO}: pip install 'atoll[draco]' (DracoPy) to read it") from None
    buf, start, _ = reader.view_bytes(d.get("bufferView"))
    length = reader.g.bufferViews[d["bufferView"]].byteLength
    try:
        mesh = DracoPy.decode(bytes(buf[start:start + length]))
    except Exception as e:
        raise bad(f"a Draco-compressed primitive does not decode ({type(e).__name__})") from None
    out = {"indices": np.asarray(mesh.faces, np.int64).reshape(-1).astype(np.uint32)}
    for name, uid in (d.get("attributes") or {}).items():
        attr = mesh.get_attribute_by_unique_id(uid) if isinstance(uid, int) else None
        if attr is None:
            raise bad(f"Draco attribute {name} (id {uid}) is missing from the compressed data")
        data = np.asarray(attr["data"], np.float64)
        out[name] = data.reshape(len(data), -1)
    return out


# ------------------------------------------------------------------ materials

def material_extras(material) -> dict:
    """emissive (r, g, b) linear x strength, unlit flag, of a glTF material (None: the default)."""
    if material is None:
        return {"emissive": (0.0, 0.0, 0.0), "unlit": False}
    e = material.emissiveFactor or (0.0, 0.0, 0.0)
    strength = (_ext(material, EMISSIVE_STRENGTH) or {}).get("emissiveStrength", 1.0)
    try:
        emissive = tuple(float(np.clip(float(c) * float(strength), 0.0, 1e4)) for c in list(e)[:3])
    except (TypeError, ValueError):
        emissive = (0.0, 0.0, 0.0)
    if len(emissive) != 3 or not all(math.isfinite(c) for c in emissive):
        emissive = (0.0, 0.0, 0.0)
    return {"emissive": emissive, "unlit": _ext(material, UNLIT) is not None}


def texture_uv(reader, prim, texture_info, uv0: np.ndarray, read_attribute) -> np.ndarray:
    """The UVs the base-colour texture is sampled at: its texCoord set (or the transform's), then
    KHR_texture_transform's uv' = T(offset) R(rotation) S(scale) uv, baked per vertex."""
    if texture_info is None:
        return uv0
    tt = _ext(texture_info, TEXTURE_TRANSFORM) or {}
    coord = tt.get("texCoord", getattr(texture_info, "texCoord", None) or 0)
    uv = uv0
    if coord:
        other = read_attribute(f"TEXCOORD_{int(coord)}")
        uv = other if other is not None else uv0
    if not tt:
        return uv
    ox, oy = (list(tt.get("offset", (0.0, 0.0))) + [0.0, 0.0])[:2]
    sx, sy = (list(tt.get("scale", (1.0, 1.0))) + [1.0, 1.0])[:2]
    r = float(tt.get("rotation", 0.0))
    c, s = math.cos(r), math.sin(r)
    m = np.array([[1, 0, ox], [0, 1, oy], [0, 0, 1]]) @ np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]]) \
        @ np.array([[sx, 0, 0], [0, sy, 0], [0, 0, 1]])
    if not np.all(np.isfinite(m)):
        return uv
    return uv @ m[:2, :2].T + m[:2, 2]


# ------------------------------------------------------------------ fit = <metres>

def model_extent(model) -> float:
    """The largest side of the model's bounding box (Z-up, all instances), metres."""
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for p, mats in zip(model.primitives, model.instances):
        if not len(mats) or not len(p.vertices):
            continue
        pos = np.c_[p.vertices["position"].astype(np.float64), np.ones(len(p.vertices))]
        w = np.einsum("nij,vj->nvi", mats, pos)[..., :3].reshape(-1, 3)
        lo, hi = np.minimum(lo, w.min(0)), np.maximum(hi, w.max(0))
    return float((hi - lo).max()) if np.all(np.isfinite(lo)) else 0.0
