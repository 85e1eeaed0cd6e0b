"""Objects on the island, generated procedurally: the beach hut (wooden walls, corrugated metal
roof) where scene/lights.py hung its lamp, oil barrels, a shipping container and metal crates,
rocks (campfire ring, beach, island-wide), and the first-person weapon.

All meshes live in ONE vertex/index array (`ObjectMeshes`): a mesh kind is an index range, and
every placed object is an instance (a model matrix and a tint) of a kind, so the GPU side draws
each kind once, instanced, however many there are. Vertex: position, normal, tangent (w: bitangent
sign), uv (metres / texture repeat), material index (scene/textures.py MATERIALS order).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from .grounding import embed_of, ground
from .lights import hut_site
from .textures import MATERIALS

OBJECT_VERTEX = np.dtype([("position", np.float32, 3), ("normal", np.float32, 3), ("tangent", np.float32, 4),
                          ("uv", np.float32, 2), ("material", np.float32)])
MAT = {name: i for i, name in enumerate(MATERIALS)}

HUT_SIZE = (3.0, 4.0, 2.4)   # metres: depth (toward the sea), width, wall height
ISLAND_ROCKS = 80


# ---------------------------------------------------------------- mesh builders (numpy, no per-vertex loops)

def _verts(pos, nrm, tan, uv, material) -> np.ndarray:
    v = np.zeros(len(pos), OBJECT_VERTEX)
    v["position"], v["normal"], v["uv"], v["material"] = pos, nrm, uv, material
    v["tangent"][:, :3], v["tangent"][:, 3] = tan, 1.0
    return v


def box(size, material: int, center=(0.0, 0.0, 0.0), uv_scale: float = 1.0):
    """An axis-aligned box, 4 vertices per face (flat normals), uv in metres x uv_scale."""
    sx, sy, sz = np.asarray(size, np.float64) / 2
    pos, nrm, tan, uv, idx = [], [], [], [], []
    # (normal axis, sign, tangent axis, bitangent axis)
    for axis, sign in [(0, 1), (0, -1), (1, 1), (1, -1), (2, 1), (2, -1)]:
        n = np.zeros(3)
        n[axis] = sign
        t_axis = (axis + 1) % 3 if axis != 2 else 0
        t = np.zeros(3)
        t[t_axis] = 1.0
        b = np.cross(n, t)
        half = np.array([sx, sy, sz])
        hb = float(np.abs(b) @ half)
        cu = np.array([-1.0, 1.0, 1.0, -1.0])[:, None]
        cv = np.array([-1.0, -1.0, 1.0, 1.0])[:, None]
        p = n * half[axis] + cu * t * half[t_axis] + cv * b * hb   # ccw seen from outside: (t, b, n) right-handed
        base = len(pos) * 4
        pos.append(p)
        nrm.append(np.repeat(n[None], 4, 0))
        tan.append(np.repeat(t[None], 4, 0))
        uv.append(np.concatenate([cu * half[t_axis], -cv * hb], -1) * uv_scale)
        idx.append(base + np.array([0, 1, 2, 0, 2, 3]))
    v = _verts(np.concatenate(pos) + center, np.concatenate(nrm), np.concatenate(tan), np.concatenate(uv), material)
    return v, np.concatenate(idx).astype(np.uint32)


def cylinder(radius: float, height: float, material: int, segments: int = 20, axis: int = 2,
             center=(0.0, 0.0, 0.0), caps: bool = True):
    """A capped cylinder along `axis` (0 x, 1 y, 2 z), centred; uv: around (metres), up (metres)."""
    a = np.linspace(0, 2 * np.pi, segments + 1)
    ring = np.stack([np.cos(a), np.sin(a)], -1)
    z = np.array([-height / 2, height / 2])
    p = np.concatenate([np.column_stack([ring * radius, np.full(len(a), zz)]) for zz in z])
    n = np.concatenate([np.column_stack([ring, np.zeros(len(a))])] * 2)
    t = np.concatenate([np.column_stack([-ring[:, 1], ring[:, 0], np.zeros(len(a))])] * 2)
    uv = np.concatenate([np.column_stack([a * radius, np.full(len(a), -zz)]) for zz in z])
    k = np.arange(segments)
    s = len(a)
    idx = [np.stack([k, k + 1, s + k + 1, k, s + k + 1, s + k], -1).ravel()]
    pos, nrm, tan, uvs = [p], [n], [t], [uv]
    if caps:
        for sign in (-1, 1):
            base = sum(len(q) for q in pos)
            cp = np.column_stack([ring * radius, np.full(len(a), sign * height / 2)])
            pos += [np.vstack([[0, 0, sign * height / 2], cp])]
            nrm += [np.tile([0, 0, sign], (s + 1, 1))]
            tan += [np.tile([1, 0, 0], (s + 1, 1))]
            uvs += [np.vstack([[0, 0], ring * radius])]
            tri = np.stack([np.zeros(segments, int), k + 1, k + 2], -1) if sign > 0 else \
                np.stack([np.zeros(segments, int), k + 2, k + 1], -1)
            idx += [base + tri.ravel()]
    p, n, t = np.concatenate(pos), np.concatenate(nrm), np.concatenate(tan)
    if axis != 2:   # z-up cylinder turned onto x or y: a cyclic permutation keeps handedness
        perm = [2, 0, 1] if axis == 0 else [1, 2, 0]
        p, n, t = p[:, perm], n[:, perm], t[:, perm]
    v = _verts(p + center, n, t, np.concatenate(uvs), material)
    return v, np.concatenate(idx).astype(np.uint32)


def sphere_grid_indices(rings: int, segments: int) -> np.ndarray:
    """Triangles of a (rings + 1) x (segments + 1) UV-sphere vertex grid (seam column duplicated)."""
    jj, ii = np.mgrid[0:rings, 0:segments]
    a = (jj * (segments + 1) + ii).ravel()
    b, c = a + 1, a + segments + 1
    return np.stack([a, c, c + 1, a, c + 1, b], -1).ravel().astype(np.uint32)


def lumpy_rocks(n: int, seed: int, material, rings: int = 8, segments: int = 12, aspect=None):
    """n distinct lumpy rocks, vectorised over all of them: displaced UV spheres on one grid, so
    they share ONE index template and differ by their vertices. 4 broad and 4 small lumps from
    random directions; `aspect` (x, y, z) squashes them all alike, or (None) each its own way.
    Normals come from the grid's tangents (central differences, wrapping around the seam).
    material: one index or one per rock. Returns (vertices (n V,), indices, radii (n,), lowest z (n,))."""
    rng = np.random.default_rng(seed)
    th = np.linspace(0, np.pi, rings + 1)
    ph = np.linspace(0, 2 * np.pi, segments + 1)
    T, P = np.meshgrid(th, ph, indexing="ij")
    d = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], -1)      # (R+1, S+1, 3)
    lumps = rng.normal(size=(n, 8, 3))
    lumps /= np.linalg.norm(lumps, axis=-1, keepdims=True)
    amp = rng.uniform(-1, 1, (n, 8)) * np.array([0.28] * 4 + [0.1] * 4)
    sharp = np.array([2.0] * 4 + [6.0] * 4)
    # float32 and matmul: 2000 rocks x 567 vertices x 8 lumps in about 0.1 s
    lump = np.tanh(np.matmul(lumps.astype(np.float32), d.reshape(-1, 3).T.astype(np.float32))
                   * sharp.astype(np.float32)[:, None])                       # (n, 8, V)
    r = 1.0 + np.matmul(amp.astype(np.float32)[:, None, :], lump)[:, 0].reshape(n, rings + 1, segments + 1)
    if aspect is None:
        aspect = np.column_stack([np.ones(n), rng.uniform(0.7, 1.0, n), rng.uniform(0.45, 0.8, n)])
    aspect = np.broadcast_to(np.asarray(aspect, np.float32), (n, 3))
    p = d.astype(np.float32)[None] * r[..., None] * aspect[:, None, None, :]   # (n, R+1, S+1, 3)
    ring = p[:, :, :-1]
    dphi = np.roll(ring, -1, axis=2) - np.roll(ring, 1, axis=2)
    dphi = np.concatenate([dphi, dphi[:, :, :1]], axis=2)
    nrm = np.cross(np.gradient(p, axis=1), dphi)
    # The poles collapse a ring to a point (dphi = 0): their normals point straight out.
    nrm[:, 0] = (0.0, 0.0, 1.0)
    nrm[:, -1] = (0.0, 0.0, -1.0)
    nrm /= np.maximum(np.linalg.norm(nrm, axis=-1, keepdims=True), 1e-12)
    nrm *= np.where(np.sum(nrm * p, -1, keepdims=True) < 0, -1.0, 1.0)     # outward
    tan = np.cross([0.0, 0.0, 1.0], nrm)
    tan = np.where(np.linalg.norm(tan, axis=-1, keepdims=True) < 1e-6, [1.0, 0.0, 0.0], tan)
    tan /= np.linalg.norm(tan, axis=-1, keepdims=True)
    uv = np.broadcast_to(np.stack([P * 1.2, T * 1.2], -1), p.shape[:3] + (2,))
    per_rock = (rings + 1) * (segments + 1)
    v = _verts(p.reshape(-1, 3), nrm.reshape(-1, 3), tan.reshape(-1, 3), uv.reshape(-1, 2),
               np.repeat(np.broadcast_to(np.asarray(material, np.float32), (n,)), per_rock))
    radii = np.linalg.norm(p.reshape(n, -1, 3), axis=-1).max(axis=1)
    bottoms = p[..., 2].reshape(n, -1).min(axis=1)
    return v, sphere_grid_indices(rings, segments), radii.astype(np.float32), bottoms.astype(np.float32)


def rock(seed: int, material: int = MAT["rock"], rings: int = 8, segments: int = 12):
    """One lumpy rock of unit size, flattened (lumpy_rocks)."""
    v, idx, _, _ = lumpy_rocks(1, seed, material, rings, segments, aspect=(1.0, 0.85, 0.6))
    return v, idx


def smooth_normals(pos: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """Area-weighted vertex normals of an indexed triangle list."""
    tri = idx.reshape(-1, 3)
    fn = np.cross(pos[tri[:, 1]] - pos[tri[:, 0]], pos[tri[:, 2]] - pos[tri[:, 0]])
    acc = np.zeros((len(pos), 3))
    for k in range(3):
        np.add.at(acc, tri[:, k], fn)
    return acc / np.maximum(np.linalg.norm(acc, axis=1, keepdims=True), 1e-12)


def uv_tangents(pos: np.ndarray, nrm: np.ndarray, uv: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """(n, 4) tangents along +u (w: bitangent sign) from the UVs, Gram-Schmidt against the
    normals; vertices without a usable UV gradient get any tangent perpendicular to the normal."""
    tri = idx.reshape(-1, 3)
    e1, e2 = pos[tri[:, 1]] - pos[tri[:, 0]], pos[tri[:, 2]] - pos[tri[:, 0]]
    d1, d2 = uv[tri[:, 1]] - uv[tri[:, 0]], uv[tri[:, 2]] - uv[tri[:, 0]]
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    r = np.where(np.abs(det) > 1e-12, 1.0 / np.where(det == 0, 1, det), 0.0)[:, None]
    t_f = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * r
    b_f = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * r
    t, b = np.zeros((len(pos), 3)), np.zeros((len(pos), 3))
    for k in range(3):
        np.add.at(t, tri[:, k], t_f)
        np.add.at(b, tri[:, k], b_f)
    t -= nrm * np.sum(t * nrm, axis=1, keepdims=True)
    fallback = np.cross(nrm, np.where(np.abs(nrm[:, 2:3]) < 0.9, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]))
    length = np.linalg.norm(t, axis=1, keepdims=True)
    t = np.where(length > 1e-9, t / np.maximum(length, 1e-12), fallback / np.linalg.norm(fallback, axis=1, keepdims=True))
    w = np.where(np.sum(np.cross(nrm, t) * b, axis=1) < 0, -1.0, 1.0)
    return np.column_stack([t, w])


def merge(parts):
    vs, ids, base = [], [], 0
    for v, i in parts:
        vs.append(v)
        ids.append(i + base)
        base += len(v)
    return np.concatenate(vs), np.concatenate(ids).astype(np.uint32)


def hut_mesh():
    """Walls (wood) on the ground at the origin, x toward the sea; a corrugated roof slab
    overhanging 0.4 m, its ridges running down the slope (normal map: scene/textures.py)."""
    d, w, h = HUT_SIZE
    walls = box((d, w, h), MAT["wood"], center=(0, 0, h / 2), uv_scale=0.5)
    door = box((0.05, 0.9, 1.9), MAT["wood"], center=(d / 2 + 0.02, 0.6, 0.95), uv_scale=0.5)
    roof_v, roof_i = box((d + 0.8, w + 0.8, 0.05), MAT["roof_metal"], uv_scale=0.35)
    tilt = math.radians(6)   # slopes down toward the sea
    c, s = math.cos(tilt), math.sin(tilt)
    rot = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    for f in ("position", "normal"):
        roof_v[f] = roof_v[f] @ rot.T
    roof_v["tangent"][:, :3] = roof_v["tangent"][:, :3] @ rot.T
    roof_v["position"] += (0, 0, h + 0.2)
    return merge([walls, door, (roof_v, roof_i)])


def barrel_mesh():
    return merge([cylinder(0.3, 0.88, MAT["barrel_paint"], 20, center=(0, 0, 0.44)),
                  cylinder(0.305, 0.03, MAT["barrel_paint"], 20, center=(0, 0, 0.29), caps=False),
                  cylinder(0.305, 0.03, MAT["barrel_paint"], 20, center=(0, 0, 0.59), caps=False)])


def container_mesh():
    return box((6.0, 2.4, 2.6), MAT["container_paint"], center=(0, 0, 1.3), uv_scale=0.25)


def crate_mesh():
    return box((1.2, 1.2, 1.2), MAT["container_paint"], center=(0, 0, 0.6), uv_scale=0.6)


def weapon_mesh():
    """A rifle in view space (metres; x right, y up, -z forward), grip at the origin."""
    m, wood = MAT["gun_metal"], MAT["wood"]
    return merge([
        box((0.06, 0.09, 0.42), m, center=(0, 0.05, -0.18), uv_scale=2.0),        # receiver
        cylinder(0.014, 0.42, m, 12, axis=2, center=(0, 0.07, -0.60)),            # barrel
        cylinder(0.022, 0.10, m, 12, axis=2, center=(0, 0.07, -0.80)),            # muzzle
        box((0.035, 0.16, 0.06), m, center=(0, -0.07, -0.22), uv_scale=2.0),      # magazine
        box((0.04, 0.12, 0.05), wood, center=(0, -0.04, -0.02), uv_scale=2.0),    # grip
        box((0.05, 0.10, 0.26), wood, center=(0, 0.03, 0.14), uv_scale=2.0),      # stock
        box((0.03, 0.04, 0.14), m, center=(0, 0.115, -0.16), uv_scale=2.0),       # sight rail
    ])


# ---------------------------------------------------------------- placement

@dataclass
class ObjectMeshes:
    vertices: np.ndarray
    indices: np.ndarray
    kinds: dict = field(default_factory=dict)   # name -> (first_index, index_count, base_vertex)


@dataclass
class Placement:
    meshes: ObjectMeshes
    instances: dict = field(default_factory=dict)   # kind -> (N, 4, 4) float32 model matrices
    tints: dict = field(default_factory=dict)       # kind -> (N, 4) float32
    campfire: tuple = (0.0, 0.0, 0.0)
    shore_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    hut: tuple = (0.0, 0.0, 0.0, 0.0)
    albedo_layers: list = field(default_factory=list)   # extra albedo images (glTF textures), by slot - 1
    emissive: dict = field(default_factory=dict)    # kind -> (N, 4) float32: emitted rgb, 1 = unlit (glTF)

    def count(self) -> int:
        return sum(len(m) for m in self.instances.values())


BUILTIN_KINDS = ("hut", "barrel", "container", "crate", "rock", "rock_b")   # placeable (not the weapon)


@lru_cache(maxsize=1)
def builtin_parts() -> dict:
    return {"hut": hut_mesh(), "barrel": barrel_mesh(), "container": container_mesh(), "crate": crate_mesh(),
            "rock": rock(3), "rock_b": rock(5), "weapon": weapon_mesh()}


def build_meshes(extra: dict | None = None) -> ObjectMeshes:
    """The built-in kinds, then `extra` ({kind: (vertices, indices)}, e.g. glTF primitives)."""
    parts = builtin_parts() | (extra or {})
    vs, ids, kinds, vbase, ibase = [], [], {}, 0, 0
    for name, (v, i) in parts.items():
        kinds[name] = (ibase, len(i), vbase)
        vs.append(v)
        ids.append(i)
        vbase += len(v)
        ibase += len(i)
    return ObjectMeshes(np.concatenate(vs), np.concatenate(ids).astype(np.uint32), kinds)


def kind_points(meshes: ObjectMeshes, kind: str) -> np.ndarray:
    """(V, 3) float64 model-space positions of the vertices a kind's triangles use."""
    first, count, base = meshes.kinds[kind]
    return meshes.vertices["position"][np.unique(meshes.indices[first:first + count]) + base].astype(np.float64)


def ground_kind(terrain, meshes: ObjectMeshes, kind: str, matrices) -> np.ndarray:
    """Instances of a kind stood on the ground (scene/grounding.py), by the kind's embed."""
    return ground(terrain, matrices, kind_points(meshes, kind), *embed_of(kind))


def model_matrix(pos, yaw: float, scale=1.0) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    sc = np.broadcast_to(np.asarray(scale, np.float64), (3,))
    m = np.eye(4)
    m[:3, :3] = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) * sc
    m[:3, 3] = pos
    return m


def _ground(terrain, x, y) -> np.ndarray:
    return np.maximum(np.nan_to_num(terrain.height_at(np.asarray(x, float), np.asarray(y, float)), nan=0.0), 0.0)


def shore_line(terrain, center_xy, along, across, count: int, spread: float) -> np.ndarray:
    """Points where the sand meets the sea (height crosses 0.1 m) on `count` lines parallel to
    `along`, spread `spread` metres across: where shore spray rises."""
    offs = np.linspace(-spread, spread, count)
    t = np.arange(-40.0, 120.0, 0.5)
    xs = center_xy[0] + offs[:, None] * across[0] + t[None, :] * along[0]
    ys = center_xy[1] + offs[:, None] * across[1] + t[None, :] * along[1]
    h = np.nan_to_num(terrain.height_at(xs, ys), nan=-1.0)
    wet = h < 0.1
    first = np.argmax(wet, axis=1)
    ok = wet[np.arange(count), first] & (first > 0)
    pts = np.stack([xs[np.arange(count), first], ys[np.arange(count), first], np.zeros(count)], -1)
    return pts[ok]


_PLACED: dict = {}


def place_objects(terrain) -> Placement:
    """Cached per terrain object (terrains are cached per seed in scene.island)."""
    key = id(terrain)
    if key not in _PLACED or _PLACED[key][0] is not terrain:
        if len(_PLACED) >= 4:  # as many as scene.island keeps: older terrains are gone
            del _PLACED[next(iter(_PLACED))]
        _PLACED[key] = (terrain, _place(terrain))
    return _PLACED[key][1]


def _place(terrain, meshes: ObjectMeshes | None = None) -> Placement:
    """Everything placed on `terrain`, deterministic: the hut on scene/lights.hut_site (the lamp
    hangs 0.5 m in front of its sea-facing wall, under the roof's overhang), barrels and a crate by
    its side, the container and a second crate farther along the beach, a campfire ring of stones
    seaward, rocks on the beach and across the island. Every object stands on the ground
    (scene/grounding.py): its lowest footprint corner on the terrain, sunk by its kind's embed."""
    rng = np.random.default_rng(17)
    meshes = meshes or build_meshes()
    x, y, _, facing = hut_site(terrain)
    f = np.array([math.cos(facing), math.sin(facing)])   # toward the sea
    s = np.array([-f[1], f[0]])
    _, w, _ = HUT_SIZE
    inst: dict[str, list] = {k: [] for k in BUILTIN_KINDS}
    tint: dict[str, list] = {k: [] for k in inst}

    def put(kind, xy, yaw, scale=1.0, colour=(1.0, 1.0, 1.0)):   # z: grounded below, per kind
        inst[kind].append(model_matrix((xy[0], xy[1], 0.0), yaw, scale))
        tint[kind].append((*colour, 1.0))

    put("hut", (x, y), facing)
    for k in range(5):   # a barrel cluster by the hut's side
        xy = np.array([x, y]) + s * (w / 2 + 0.6 + 0.65 * (k % 3)) + f * (0.7 * (k // 3) - 0.4)
        put("barrel", xy, rng.uniform(0, 2 * np.pi), colour=(1.0, 0.9 + 0.2 * rng.random(), 1.0))
    put("crate", np.array([x, y]) + s * (w / 2 + 1.2) - f * 1.4, facing + 0.3)
    # the container lies along the shore: on the steep sand its footprint then drops 1.9 m, not 3.1 m
    put("container", np.array([x, y]) - s * (w / 2 + 7.0) - f * 1.0, facing + 0.12 + math.pi / 2)
    put("crate", np.array([x, y]) - s * (w / 2 + 3.2) + f * 1.5, facing - 0.5)
    fire = np.array([x, y]) + f * 3.5 + s * 3.5
    for k in range(8):   # campfire ring
        a = 2 * np.pi * k / 8
        put("rock_b", fire + 0.45 * np.array([math.cos(a), math.sin(a)]), a, scale=0.16)
    fire_z = float(_ground(terrain, *fire))
    for k in range(14):  # beach rocks around the hut, off its walls
        r, a = rng.uniform(9, 40), rng.uniform(0, 2 * np.pi)
        xy = np.array([x, y]) + r * np.array([math.cos(a), math.sin(a)])
        if _ground(terrain, *xy) > 0.2:
            put("rock" if k % 2 else "rock_b", xy, rng.uniform(0, 6.3), scale=rng.uniform(0.3, 1.1))
    pts = rng.uniform(-terrain.size_m * 0.4, terrain.size_m * 0.4, (ISLAND_ROCKS * 3, 2))
    hs = np.nan_to_num(terrain.height_at(pts[:, 0], pts[:, 1]), nan=-1.0)
    for xy in pts[hs > 3.0][:ISLAND_ROCKS]:   # island-wide: the instancing load test
        put("rock" if rng.random() < 0.5 else "rock_b", xy, rng.uniform(0, 6.3), scale=rng.uniform(0.6, 2.5))
    shore = shore_line(terrain, (x, y), f, s, 48, 36.0)
    instances = {k: ground_kind(terrain, meshes, k, np.reshape(v, (-1, 4, 4))).astype(np.float32)
                 for k, v in inst.items()}
    hut_z = float(instances["hut"][0, 2, 3])
    return Placement(meshes, instances,
                     {k: np.asarray(v, np.float32).reshape(-1, 4) for k, v in tint.items()},
                     (float(fire[0]), float(fire[1]), fire_z), shore, (x, y, hut_z, facing))
