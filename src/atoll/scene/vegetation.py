"""Vegetation on the CPU: procedural plant meshes, leaf textures and instance placement (numpy).

Species: palm (trunk + fronds of leaflets), broadleaf bush, fern, grass clump, broadleaf tree
(a forking trunk under a crown of leaf-card clumps); each mesh is built
from a seed with texture coordinates (u, v, texture layer) and vertex colours that carry the
wind's stiffness maps as in GPU Gems 3 ch. 16: R = leaf-edge stiffness (edge flutter amount),
G = per-branch phase, B = branch stiffness (detail bending uses 1 - B), A = baked ambient
occlusion. Object space: metres, Z up, the plant's base at the origin.

Placement uses scene/vegetation_density.py, the rule Terrain AO's vegetation height map is baked
from, so the canopy that darkens the ground is the one that is drawn. The "bush" kind's density is
shared by bushes and ferns, the "palm" kind's by palms (toward the coast) and broadleaf trees
(inland, TREE_SHARE by height), so the forest's canopy is the one Terrain AO bakes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .vegetation_density import clumping, placement_density

VERTEX_DTYPE = np.dtype([("position", np.float32, 3), ("normal", np.float32, 3), ("uv", np.float32, 3),
                         ("color", np.uint8, 4)])
# float32 x 8: position xyz, scale | yaw, phase, species, tint
INSTANCE_DTYPE = np.dtype([("pos_scale", np.float32, 4), ("yaw_phase", np.float32, 4)])

SPECIES = ("palm", "bush", "fern", "grass", "tree")
SPECIES_KIND = {"palm": 0, "bush": 1, "fern": 1, "grass": 2, "tree": 0}   # index into vegetation_density.KINDS
# Instances per square metre at full density and density scale 1 (our choice: crowns ~40 m2 apart).
# Trees: a crown ~7 m across every ~30 m2 of full density closes the canopy seen from above.
RATE = {"palm": 1 / 45.0, "bush": 1 / 14.0, "fern": 1 / 20.0, "grass": 1 / 6.0, "tree": 1 / 30.0}
FERN_SHARE = 0.4     # of the bush kind's ground
TREE_BAND_M = (4.0, 14.0)   # the tree kind's share of the palm kind's ground grows over this height
TREE_MAX_SHARE = 0.85       # palms keep a share inland too


def tree_share(height: np.ndarray) -> np.ndarray:
    """The broadleaf trees' share of the "palm" kind's ground at a height above the sea."""
    t = np.clip((np.asarray(height, np.float64) - TREE_BAND_M[0]) / (TREE_BAND_M[1] - TREE_BAND_M[0]), 0, 1)
    return TREE_MAX_SHARE * t * t * (3 - 2 * t)

LAYER_PALM, LAYER_BROADLEAF, LAYER_FERN, LAYER_GRASS, LAYER_BARK = range(5)
TEXTURE_SIZE = 128
ALPHA_CUTOFF = 0.5


@dataclass
class PlantMesh:
    name: str
    vertices: np.ndarray     # VERTEX_DTYPE
    indices: np.ndarray      # uint32 triangles (drawn two-sided)
    height: float            # top above the base (m)
    radius: float            # horizontal extent from the axis (m)


# -- meshes -------------------------------------------------------------------------------------

def _pack(pos, nrm, uv, col) -> np.ndarray:
    v = np.zeros(len(pos), VERTEX_DTYPE)
    v["position"], v["uv"] = pos, uv
    n = np.asarray(nrm, np.float64)
    v["normal"] = n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-9)
    v["color"] = np.round(np.clip(col, 0, 1) * 255).astype(np.uint8)
    return v


def _grid_indices(rows: int, cols: int, base: int = 0) -> np.ndarray:
    """Triangles of a (rows x cols) vertex grid, row-major."""
    j, i = np.mgrid[0:rows - 1, 0:cols - 1]
    a = (j * cols + i).ravel() + base
    return np.stack([a, a + 1, a + cols + 1, a, a + cols + 1, a + cols], 1).ravel()


def _strip(spine: np.ndarray, side: np.ndarray, width: np.ndarray, fold: float, layer: int,
           phase: float, ao0: float) -> tuple:
    """A leaf strip along a spine (S, 3) with a V-fold: 3 vertices across (edge, rib, edge)."""
    s = np.linspace(0.0, 1.0, len(spine))
    along = np.gradient(spine, axis=0)
    across = np.array([-1.0, 0.0, 1.0])
    pos = spine[:, None, :] + side[:, None, :] * (across[None, :, None] * width[:, None, None] * 0.5)
    pos[..., 2] -= fold * np.abs(across)[None, :] * width[:, None]
    nrm = np.cross(along[:, None, :], side[:, None, :]).repeat(3, 1)
    nrm[..., 2] = np.abs(nrm[..., 2]) + 0.2            # leaves face the sky (two-sided anyway)
    uv = np.stack(np.broadcast_arrays((across[None, :] + 1) / 2, s[:, None], float(layer)), -1)
    col = np.stack(np.broadcast_arrays(np.abs(across)[None, :], phase, 1.0 - s[:, None] ** 2,
                                       ao0 + (1 - ao0) * s[:, None]), -1)
    return pos.reshape(-1, 3), nrm.reshape(-1, 3), uv.reshape(-1, 3), col.reshape(-1, 4), _grid_indices(len(spine), 3)


def _frond(rng, root, azimuth: float, length: float, lift: float, droop: float, width: float,
           layer: int, segments: int = 8, ao0: float = 0.5) -> tuple:
    """A frond arching out from `root`: elevation falls from `lift` by `droop` along its length."""
    s = np.linspace(0.0, 1.0, segments + 1)
    elev = lift - droop * s
    step = length / segments
    d = np.stack([np.cos(elev) * np.cos(azimuth), np.cos(elev) * np.sin(azimuth), np.sin(elev)], 1)
    spine = root + np.concatenate([[np.zeros(3)], np.cumsum(d[:-1] * step, 0)])
    side = np.tile([-np.sin(azimuth), np.cos(azimuth), 0.0], (segments + 1, 1))
    w = width * np.sin(np.pi * (0.12 + 0.88 * s)) ** 0.6 + 0.02
    return _strip(spine, side, w, 0.12, layer, rng.random(), ao0)


def _card(center, right, up, w, h, layer, phase, ao_bottom, ao_top) -> tuple:
    """A quad leaf card, base edge at `center`, rising along `up`."""
    cu = np.array([[-0.5, 0], [0.5, 0], [-0.5, 1], [0.5, 1]])
    pos = center + cu[:, :1] * w * right + cu[:, 1:] * h * up
    n = np.cross(right, up)
    n = n if n[2] >= 0 else -n
    uv = np.column_stack([cu[:, 0] + 0.5, cu[:, 1], np.full(4, float(layer))])
    col = np.column_stack([cu[:, 1], np.full(4, phase), 1.0 - cu[:, 1], ao_bottom + (ao_top - ao_bottom) * cu[:, 1]])
    return pos, np.tile(n + [0, 0, 0.3], (4, 1)), uv, col, np.array([0, 1, 3, 0, 3, 2])


def _merge(name: str, parts: list) -> PlantMesh:
    pos, nrm, uv, col, idx, base = [], [], [], [], [], 0
    for p, n, u, c, i in parts:
        pos.append(p); nrm.append(n); uv.append(u); col.append(c); idx.append(np.asarray(i) + base)
        base += len(p)
    pos = np.concatenate(pos)
    v = _pack(pos, np.concatenate(nrm), np.concatenate(uv), np.concatenate(col))
    return PlantMesh(name, v, np.concatenate(idx).astype(np.uint32), float(pos[:, 2].max()),
                     float(np.linalg.norm(pos[:, :2], axis=1).max()))


def palm_mesh(seed: int) -> PlantMesh:
    rng = np.random.default_rng(seed * 31 + 1)
    height, sides, rings = 9.5 + rng.random() * 2, 7, 10
    lean = 0.6 + 0.8 * rng.random()
    t = np.linspace(0.0, 1.0, rings)
    a = np.linspace(0.0, 2 * np.pi, sides + 1)   # seam vertex repeated for the bark's u
    centre = np.stack([lean * t ** 2, np.zeros_like(t), height * t], 1)
    r = 0.24 - 0.10 * t
    ring = np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], 1)
    pos = (centre[:, None, :] + r[:, None, None] * ring[None]).reshape(-1, 3)
    nrm = np.tile(ring, (rings, 1))
    uv = np.stack(np.broadcast_arrays(a[None, :] / (2 * np.pi) * 2, (t * height / 1.5)[:, None], float(LAYER_BARK)), -1)
    # the trunk is stiff for detail bending (B = 1, R = 0) and sways only with main bending
    col = np.stack(np.broadcast_arrays(0.0, 0.0, 1.0, 0.55 + 0.45 * t[:, None] * np.ones_like(a)[None]), -1)
    parts = [(pos, nrm, uv.reshape(-1, 3), col.reshape(-1, 4), _grid_indices(rings, sides + 1)[::-1].copy())]
    top = centre[-1]
    fronds = 11 + int(rng.integers(0, 4))
    # The fronds' normals point out of the crown (from a centre a little under the trunk's top, a
    # little skyward), as the tree's leaves do: the crown shades as one volume, lit side to
    # shadow side, which is what the crown's transmittance (shaders/foliage_light.wgsl) assumes.
    # With each frond's own sky-facing normal the side seen flipped with a few degrees of view
    # elevation, so a palm seen from below went dark where its level-baked impostor stayed lit.
    crown_c = top - np.array([0.0, 0.0, 0.8])
    for k in range(fronds):
        az = 2 * np.pi * (k + 0.35 * rng.random()) / fronds
        lift = np.radians(35 + 35 * rng.random())
        pos, _, uv, col, idx = _frond(rng, top, az, 4.2 + 1.0 * rng.random(), lift, np.radians(95 + 30 * rng.random()),
                                      1.3, LAYER_PALM, segments=9, ao0=0.45)
        rel = pos - crown_c
        nrm = rel / np.maximum(np.linalg.norm(rel, axis=1, keepdims=True), 1e-6) + np.array([0.0, 0.0, 0.25])
        parts.append((pos, nrm, uv, col, idx))
    return _merge("palm", parts)


def bush_mesh(seed: int) -> PlantMesh:
    rng = np.random.default_rng(seed * 31 + 2)
    parts = []
    for k in range(26):
        az, el = 2 * np.pi * rng.random(), np.radians(15 + 65 * rng.random())
        out = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        base = np.array([0.0, 0.0, 0.15]) + out * (0.25 + 0.35 * rng.random())
        right = np.array([-np.sin(az), np.cos(az), 0.0])
        up = out + np.array([0, 0, 0.5])
        up /= np.linalg.norm(up)
        parts.append(_card(base, right, up, 0.8, 0.8, LAYER_BROADLEAF, rng.random(), 0.4, 0.55 + 0.45 * out[2]))
    return _merge("bush", parts)


def fern_mesh(seed: int) -> PlantMesh:
    rng = np.random.default_rng(seed * 31 + 3)
    parts = [_frond(rng, np.zeros(3), 2 * np.pi * (k + 0.4 * rng.random()) / 9, 0.9 + 0.4 * rng.random(),
                    np.radians(55 + 20 * rng.random()), np.radians(80), 0.45, LAYER_FERN, segments=6, ao0=0.35)
             for k in range(9)]
    return _merge("fern", parts)


def grass_mesh(seed: int) -> PlantMesh:
    rng = np.random.default_rng(seed * 31 + 4)
    parts = []
    for k in range(5):
        az = np.pi * (k + 0.3 * rng.random()) / 5
        right = np.array([np.cos(az), np.sin(az), 0.0])
        tilt = np.array([-right[1], right[0], 0.0]) * (rng.random() - 0.5) * 0.5
        up = np.array([0, 0, 1.0]) + tilt
        off = np.append(rng.normal(0, 0.06, 2), 0.0)
        parts.append(_card(off, right, up / np.linalg.norm(up), 0.45, 0.55 + 0.15 * rng.random(), LAYER_GRASS,
                           rng.random(), 0.35, 1.0))
    m = _merge("grass", parts)
    m.vertices["color"][:, 0] = 0     # grass blades bend as a whole: no edge flutter
    return m


def tree_mesh(seed: int) -> PlantMesh:
    """A broadleaf tree (264 triangles): a tapering trunk that forks into three limbs under a crown of leaf-card
    clumps. The leaves' normals point out of the crown's ellipsoid (it shades as one volume, lit
    side to shadow side, rather than card by card) and their baked AO falls toward its core."""
    rng = np.random.default_rng(seed * 31 + 5)
    height = 8.0 + 2.0 * rng.random()
    fork = 0.45 * height
    sides, rings = 6, 4
    a = np.linspace(0.0, 2 * np.pi, sides + 1)
    ring = np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], 1)

    def limb(p0, p1, r0, r1, v0):
        t = np.linspace(0.0, 1.0, rings)
        c = p0[None] + (p1 - p0)[None] * t[:, None]
        r = r0 + (r1 - r0) * t
        pos = (c[:, None, :] + r[:, None, None] * ring[None]).reshape(-1, 3)
        length = np.linalg.norm(p1 - p0)
        uv = np.stack(np.broadcast_arrays(a[None, :] / (2 * np.pi) * 2, (v0 + t * length / 1.5)[:, None],
                                          float(LAYER_BARK)), -1)
        col = np.stack(np.broadcast_arrays(0.0, 0.0, 1.0, 0.5 + 0.2 * t[:, None] * np.ones_like(a)[None]), -1)
        return pos, np.tile(ring, (rings, 1)), uv.reshape(-1, 3), col.reshape(-1, 4), _grid_indices(rings, sides + 1)[::-1].copy()

    top = np.array([0.0, 0.0, fork])
    parts = [limb(np.zeros(3), top, 0.32, 0.22, 0.0)]
    crown_c = np.array([0.0, 0.0, 0.5 * (fork + height) + 0.4])
    crown_r = np.array([3.4, 3.4, 0.5 * (height - fork) + 0.3])   # ellipsoid half-axes
    for k in range(3):
        az = 2 * np.pi * (k + 0.3 * rng.random()) / 3
        tip = crown_c + np.array([np.cos(az) * 1.6, np.sin(az) * 1.6, 0.3 + rng.random()])
        parts.append(limb(top, tip, 0.2, 0.07, fork / 1.5))
    # Leaf clumps on the crown's shell (fewer inside, where they would not be seen).
    cards = 60
    for k in range(cards):
        d = rng.normal(size=3)
        d[2] = abs(d[2]) * 0.9 - 0.15            # more leaves on top and on the sides than below
        if k % 5 == 0:
            d[:2] *= 0.3                          # and a cap, so the crown is closed seen from above
            d[2] = abs(d[2]) + 0.5
        d /= np.linalg.norm(d)
        depth = 0.7 + 0.3 * rng.random()
        p = crown_c + d * crown_r * depth
        az = 2 * np.pi * rng.random()
        right = np.array([-np.sin(az), np.cos(az), 0.0])
        up = d + np.array([0.0, 0.0, 0.6]) + 0.3 * rng.normal(size=3)
        up -= right * (up @ right)
        up /= np.linalg.norm(up)
        size = 1.5 + 0.5 * rng.random()
        pos, _, uv, col, idx = _card(p - up * size * 0.5, right, up, size, size, LAYER_BROADLEAF,
                                     rng.random(), 0.0, 0.0)
        rel = (pos - crown_c) / crown_r
        nrm = rel / crown_r + np.array([0.0, 0.0, 0.25])   # the ellipsoid's normal, a little skyward
        shell = np.clip(np.linalg.norm(rel, axis=1), 0, 1)
        col[:, 3] = 0.3 + 0.55 * shell * (0.75 + 0.25 * np.clip(rel[:, 2], -1, 1))
        col[:, 2] = 1.0 - 0.6 * shell                       # outer twigs bend more
        parts.append((pos, nrm, uv, col, idx))
    return _merge("tree", parts)


def species_meshes(seed: int) -> list[PlantMesh]:
    return [palm_mesh(seed), bush_mesh(seed), fern_mesh(seed), grass_mesh(seed), tree_mesh(seed)]


# -- leaf textures ------------------------------------------------------------------------------

def leaf_textures(seed: int, n: int = TEXTURE_SIZE) -> np.ndarray:
    """(5, n, n, 4) uint8 RGBA layers: palm leaflets, broad leaves, fern, grass blades (alpha-tested
    cut-outs), bark (opaque). u across a strip (rib at 0.5), v along it (0 at the base); row 0 of
    the array is v = 0."""
    rng = np.random.default_rng(seed * 7 + 11)
    u, v = np.meshgrid((np.arange(n) + 0.5) / n, (np.arange(n) + 0.5) / n)
    x = np.abs(u - 0.5) * 2                          # 0 on the rib, 1 at the edge
    grain = rng.random((n, n)) * 0.08

    def pinnate(count, envelope, slant):
        # leaflets: stripes slanted toward the tip, narrowing at the edge, under an envelope
        s = v * count - x * slant
        stripe = np.abs(np.mod(s, 1.0) - 0.5) * 2     # 0 centre of a leaflet
        leaf = (stripe < 0.62 * (1 - 0.7 * x)) & (x < envelope)
        rib = x < 0.05
        return leaf | rib, rib

    out = np.zeros((5, n, n, 4))
    green = np.array([0.20, 0.36, 0.09])
    leaf, rib = pinnate(18, 0.97 * np.sin(np.pi * np.clip(v * 0.95 + 0.05, 0, 1)) ** 0.5, 1.6)
    out[0, ..., :3] = np.where(rib[..., None], [0.45, 0.42, 0.18], green * (0.85 + x[..., None] * 0.3)) + grain[..., None]
    out[0, ..., 3] = leaf
    # broad leaves: three overlapping ellipses with a midrib
    alpha = np.zeros((n, n), bool)
    shade = np.zeros((n, n))
    for cx, cy, rx, ry in ((0.5, 0.55, 0.26, 0.42), (0.28, 0.45, 0.2, 0.3), (0.72, 0.42, 0.2, 0.3)):
        d = ((u - cx) / rx) ** 2 + ((v - cy) / ry) ** 2
        alpha |= d < 1
        shade = np.maximum(shade, (1 - d) * (d < 1))
    out[1, ..., :3] = np.array([0.14, 0.30, 0.07]) * (0.7 + 0.5 * shade[..., None]) + grain[..., None]
    out[1, ..., 3] = alpha
    leaf, rib = pinnate(26, 0.95 * (1 - v) ** 0.7 * np.clip(v * 6, 0, 1), 1.2)
    out[2, ..., :3] = np.array([0.17, 0.33, 0.08]) * (0.8 + 0.3 * x[..., None]) + grain[..., None]
    out[2, ..., 3] = leaf
    # grass: tapering blades across the card
    blades = 7
    bu = np.mod(u * blades + 0.3 * np.sin(v * 5 + u * 20), 1.0)
    out[3, ..., :3] = np.array([0.24, 0.38, 0.10]) * (0.6 + 0.5 * v[..., None]) + grain[..., None]
    out[3, ..., 3] = np.abs(bu - 0.5) < 0.35 * (1 - v) ** 0.8
    # bark: rings of old frond scars
    ringmark = 0.75 + 0.25 * np.abs(np.sin(v * np.pi * 6))
    out[4, ..., :3] = np.array([0.38, 0.31, 0.23]) * ringmark[..., None] + grain[..., None]
    out[4, ..., 3] = 1.0
    return np.round(np.clip(out, 0, 1) * 255).astype(np.uint8)


def mip_chain(img: np.ndarray, levels: int) -> list[np.ndarray]:
    """Box-filtered mips of (..., n, n, 4) uint8 with colour weighted by alpha (no dark fringes);
    alpha keeps its coverage instead of fading, so cut-outs do not vanish with distance."""
    out = [img]
    cur = img.astype(np.float64) / 255
    for _ in range(levels - 1):
        if cur.shape[-2] < 2:
            break
        q = cur.reshape(*cur.shape[:-3], cur.shape[-3] // 2, 2, cur.shape[-2] // 2, 2, 4)
        a = q[..., 3:4].sum(axis=(-4, -2))
        rgb = (q[..., :3] * q[..., 3:4]).sum(axis=(-4, -2)) / np.maximum(a, 1e-6)
        a = a / 4
        # coverage kept: a mip texel is opaque where at least half its footprint was
        cur = np.concatenate([rgb, np.where(a >= 0.45, 1.0, a * 0.9)], -1)
        out.append(np.round(cur * 255).astype(np.uint8))
    return out


# -- placement ----------------------------------------------------------------------------------

def place(terrain, density_scale: float = 1.0, species_scale: dict | None = None) -> np.ndarray:
    """INSTANCE_DTYPE array over the island from the density rule (vegetation_density.py).

    Per terrain vertex and species a Poisson count with mean density x RATE x cell area x scale,
    each instance jittered within its vertex's cell, so the rule evaluated at the nearest vertex
    holds for every instance (no palm under the sea or on a cliff). Sorted by species.
    species_scale multiplies one species' density ({"palm": 0.5}; the rest keep 1)."""
    h = terrain.heights.astype(np.float64)
    n = h.shape[0]
    slope = 1.0 - terrain.normals[..., 2].astype(np.float64)
    dens = placement_density(h, slope, clumping(terrain.seed, n))
    rng = np.random.default_rng(terrain.seed * 977 + 5)
    cell = terrain.spacing ** 2
    out = []
    for s, name in enumerate(SPECIES):
        d = dens[..., SPECIES_KIND[name]]
        if name in ("bush", "fern"):
            d = d * (FERN_SHARE if name == "fern" else 1 - FERN_SHARE)
        if name in ("palm", "tree"):
            share = tree_share(h)
            d = d * (share if name == "tree" else 1 - share)
        scale = density_scale * (species_scale or {}).get(name, 1.0)   # a scene file's [vegetation]
        counts = rng.poisson(d * RATE[name] * cell * scale)
        jj, ii = np.nonzero(counts)
        reps = counts[jj, ii]
        jj, ii = np.repeat(jj, reps), np.repeat(ii, reps)
        m = len(jj)
        x = terrain.origin[0] + (ii + rng.uniform(-0.5, 0.5, m)) * terrain.spacing
        y = terrain.origin[1] + (jj + rng.uniform(-0.5, 0.5, m)) * terrain.spacing
        z = np.nan_to_num(terrain.height_at(x, y), nan=h[jj, ii]) - 0.05  # a little into the ground
        inst = np.zeros(m, INSTANCE_DTYPE)
        inst["pos_scale"] = np.column_stack([x, y, z, rng.uniform(0.75, 1.2, m)])
        inst["yaw_phase"] = np.column_stack([rng.uniform(0, 2 * np.pi, m), rng.uniform(0, 1, m),
                                             np.full(m, s), rng.uniform(0, 1, m)])
        out.append(inst)
    return np.concatenate(out)
