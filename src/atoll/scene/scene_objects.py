"""The objects of a scene file: the island's own (scene/objects.py `_place`, unless
island_objects = false) plus the file's [[objects]], built-in kinds or glTF models, as instances
in one Placement. Each glTF primitive is a kind of its own (`gltf:FILE#K`), however many objects
use the model; a file object's matrix is translate x rotate (X, then Y, then Z) x scale, and a
model's node matrices come after it. Objects are grouped by kind in numpy: no Python loop per
object.

Heights: an object given [x, y] stands on the ground (scene/grounding.py: the lowest corner of its
footprint, at its rotation and scale, on the terrain, sunk by its kind's embed; a glTF model's
footprint is that of all its nodes' primitives together); one given [x, y, z] is put with its
origin at that z, as the file says.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .grounding import embed_of, ground
from .objects import Placement, _place, build_meshes, kind_points, place_objects
from .spec import SceneSpec
from .textures import MATERIALS

_CACHE: dict = {}


def object_matrices(objects, terrain, sea_level: float, points=None) -> np.ndarray:
    """(N, 4, 4) world matrices (water at z = 0) of scene-file objects. A 2D position stands the
    object on the terrain (the sea floor under water): by its footprint where `points` ({kind or
    glTF path: (V, 3) model-space vertices}) has its mesh, else by the terrain under its origin."""
    pos = np.array([tuple(o.position[:2]) + (o.position[2] - sea_level if len(o.position) == 3 else np.nan,)
                    for o in objects], np.float64).reshape(-1, 3)
    on_ground = np.isnan(pos[:, 2])
    height = np.nan_to_num(terrain.height_at(pos[:, 0], pos[:, 1]), nan=0.0)
    pos[:, 2] = np.where(on_ground, height, pos[:, 2])
    rx, ry, rz = np.radians(np.array([o.rotation for o in objects], np.float64).reshape(-1, 3)).T
    one = np.ones_like(rx)

    def rot(c, s, axes):   # rotation matrices about one axis, (N, 3, 3)
        m = np.zeros((len(c), 3, 3))
        (i, j), k = axes, 3 - sum(axes)
        m[:, i, i], m[:, i, j], m[:, j, i], m[:, j, j], m[:, k, k] = c, -s, s, c, one
        return m

    r = (rot(np.cos(rz), np.sin(rz), (0, 1)) @ rot(np.cos(ry), -np.sin(ry), (0, 2))
         @ rot(np.cos(rx), np.sin(rx), (1, 2)))
    m = np.zeros((len(pos), 4, 4))
    m[:, :3, :3] = r * np.array([o.scale for o in objects], np.float64).reshape(-1, 1, 3)
    m[:, :3, 3], m[:, 3, 3] = pos, 1.0
    source = np.array([o.kind or o.gltf for o in objects], object)
    for name in dict.fromkeys(source[on_ground]):   # per mesh, every object of it at once
        sel = on_ground & (source == name)
        if points is not None and name in points:
            m[sel] = ground(terrain, m[sel], points[name], *embed_of(name))
    return m


def model_points(model) -> np.ndarray:
    """(V, 3) model-space vertices of a glTF model: every primitive under every node using it."""
    pts = [np.einsum("nij,vj->nvi", inst[:, :3, :3], p.vertices["position"].astype(np.float64))
           + inst[:, None, :3, 3] for p, inst in zip(model.primitives, model.instances) if len(inst)]
    return np.concatenate([q.reshape(-1, 3) for q in pts]) if pts else np.zeros((1, 3))


def _with_slot(vertices: np.ndarray, slot: int) -> np.ndarray:
    """Vertices whose material also names an albedo slot: layer + len(MATERIALS) x slot (the
    objects shader, shaders/objects_shading.wgsl, splits it again)."""
    if not slot:
        return vertices
    v = vertices.copy()
    v["material"] += len(MATERIALS) * slot
    return v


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
    # base-colour textures: one extra albedo layer per image, its slot in the vertex material
    textured = {(path, p.texture_id): p.texture for path, m in models.items() for p in m.primitives
                if p.texture is not None}
    layers = {key: slot for slot, key in enumerate(textured, 1)}
    extra = {gltf_kind(path, k): (_with_slot(p.vertices, layers.get((path, p.texture_id), 0)), p.indices)
             for path, m in models.items() for k, p in enumerate(m.primitives)}
    meshes = build_meshes(extra)
    if spec.island_objects:
        placed = _place(terrain, meshes)
    else:
        placed = Placement(meshes, campfire=None)
    placed.albedo_layers = list(textured.values())
    glow = {gltf_kind(path, k): np.asarray(p.emissive, np.float32) for path, m in models.items()
            for k, p in enumerate(m.primitives) if any(p.emissive)}
    inst = {k: [m] if len(m) else [] for k, m in placed.instances.items()}
    tint = {k: [t] if len(t) else [] for k, t in placed.tints.items()}
    objs = spec.objects
    points = {k: kind_points(meshes, k) for k in {o.kind for o in objs if o.kind}}
    points |= {path: model_points(m) for path, m in models.items()}
    world = object_matrices(objs, terrain, spec.sea_level, points) if objs else np.zeros((0, 4, 4))
    colour = np.array([(*o.tint, 1.0) for o in objs], np.float64).reshape(-1, 4)
    # per kind (built-in or glTF primitive), not per object: every object of it at once
    source = np.array([o.kind or o.gltf for o in objs], object)
    for name in dict.fromkeys(source):
        sel = source == name
        if name in models:
            m = models[name]
            parts = [(gltf_kind(name, k), world[sel][:, None] @ m.instances[k][None], colour[sel][:, None] * p.tint)
                     for k, p in enumerate(m.primitives) if len(m.instances[k])]
        else:
            parts = [(name, world[sel], colour[sel])]
        for kind, mats, colours in parts:
            inst.setdefault(kind, []).append(np.asarray(mats, np.float32).reshape(-1, 4, 4))
            colours = np.broadcast_to(colours, mats.shape[:-2] + (4,))   # one tint per instance
            tint.setdefault(kind, []).append(np.asarray(colours, np.float32).reshape(-1, 4))
    placed.instances = {k: np.concatenate(v) if v else np.zeros((0, 4, 4), np.float32) for k, v in inst.items()}
    placed.tints = {k: np.concatenate(v) if v else np.zeros((0, 4), np.float32) for k, v in tint.items()}
    placed.emissive = {k: np.broadcast_to(e, (len(placed.instances.get(k, ())), 4)).copy() for k, e in glow.items()}
    return placed
