"""The objects of a scene file: the island's own (scene/objects.py `_place`, unless
island_objects = false) plus the file's [[objects]], built-in kinds or glTF models, as instances
in one Placement. Each glTF primitive is a kind of its own (`gltf:FILE#K`), however many objects
use the model; a file object's matrix is translate x rotate (X, then Y, then Z) x scale, and a
model's node matrices come after it.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .objects import Placement, _place, build_meshes, place_objects
from .spec import ObjectSpec, SceneSpec

_CACHE: dict = {}


def object_matrix(o: ObjectSpec, terrain, sea_level: float) -> np.ndarray:
    """The model matrix of a scene-file object in world space (water at z = 0). A 2D position
    stands the object on the terrain (the sea floor under water)."""
    x, y = o.position[:2]
    if len(o.position) == 3:
        z = o.position[2] - sea_level
    else:
        z = float(np.nan_to_num(terrain.height_at(x, y), nan=0.0))
    rx, ry, rz = (math.radians(a) for a in o.rotation)
    cx, sx, cy, sy, cz, sz = math.cos(rx), math.sin(rx), math.cos(ry), math.sin(ry), math.cos(rz), math.sin(rz)
    rot_x = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    rot_y = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rot_z = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    m = np.eye(4)
    m[:3, :3] = rot_z @ rot_y @ rot_x @ np.diag(o.scale)
    m[:3, 3] = (x, y, z)
    return m


def gltf_kind(path: str, k: int) -> str:
    return f"gltf:{Path(path).name}#{k}"


def scene_placement(terrain, spec: SceneSpec) -> Placement:
    """Cached per terrain and the spec's objects."""
    key = (id(terrain), spec.island_objects, spec.objects, spec.sea_level)
    hit = _CACHE.get(key)
    if hit is None or hit[0] is not terrain:
        _CACHE.clear()   # one scene at a time is the common case: keep memory flat
        hit = _CACHE[key] = (terrain, _build(terrain, spec))
    return hit[1]


def _build(terrain, spec: SceneSpec) -> Placement:
    from .gltf import load_gltf

    if spec.island_objects and not spec.objects:
        return place_objects(terrain)   # the island's own, shared with the particles pass
    models = {o.gltf: load_gltf(o.gltf) for o in spec.objects if o.gltf}
    extra = {gltf_kind(path, k): (p.vertices, p.indices)
             for path, m in models.items() for k, p in enumerate(m.primitives)}
    meshes = build_meshes(extra)
    if spec.island_objects:
        placed = _place(terrain, meshes)
    else:
        placed = Placement(meshes, campfire=None)
    inst = {k: [m] if len(m) else [] for k, m in placed.instances.items()}
    tint = {k: [t] if len(t) else [] for k, t in placed.tints.items()}
    for o in spec.objects:
        world = object_matrix(o, terrain, spec.sea_level)
        colour = np.array([*o.tint, 1.0])
        if o.kind:
            parts = [(o.kind, world[None], colour[None])]
        else:
            m = models[o.gltf]
            parts = [(gltf_kind(o.gltf, k), world @ m.instances[k], colour * p.tint)
                     for k, p in enumerate(m.primitives) if len(m.instances[k])]
        for kind, mats, colours in parts:
            inst.setdefault(kind, []).append(np.asarray(mats, np.float32).reshape(-1, 4, 4))
            tint.setdefault(kind, []).append(np.broadcast_to(np.asarray(colours, np.float32), (len(mats), 4)))
    placed.instances = {k: np.concatenate(v) if v else np.zeros((0, 4, 4), np.float32) for k, v in inst.items()}
    placed.tints = {k: np.concatenate(v) if v else np.zeros((0, 4), np.float32) for k, v in tint.items()}
    return placed
