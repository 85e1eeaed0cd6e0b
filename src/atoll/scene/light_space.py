"""Light-space maths for the shadow maps (numpy, CPU): the sun's cascades and ortho boxes, point
lights' cube faces, frustum planes of any view-projection, and the scene's caster bounds.

Matrices are float64 for column vectors (clip = M @ [p, 1]), WebGPU clip z in 0..1, as in camera.py.
Texture coordinates of a clip position: u = x/2 + 1/2, v = 1/2 - y/2 (origin top-left).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

CASTER_HEADROOM = 30.0  # metres above the terrain's top for casters (trees, huts) in the bounds


def scene_bounds(scene, above: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """AABB of everything that can cast a shadow: the terrain patches (those whose top is higher
    than `above`, if given), plus headroom for objects."""
    key = (id(scene.terrain.patches), len(scene.terrain.patches), above)
    hit = _BOUNDS.get(key)
    if hit is not None and hit[0] is scene.terrain.patches:   # asked every frame (~0.3 ms of Python)
        return hit[1].copy(), hit[2].copy()
    patches = [p for p in scene.terrain.patches if above is None or p.aabb_max[2] > above] or scene.terrain.patches
    mins = np.min([p.aabb_min for p in patches], axis=0).astype(np.float64)
    maxs = np.max([p.aabb_max for p in patches], axis=0).astype(np.float64)
    maxs = maxs + np.array([0.0, 0.0, CASTER_HEADROOM])
    if len(_BOUNDS) >= 8:
        _BOUNDS.clear()
    _BOUNDS[key] = (scene.terrain.patches, mins, maxs)   # the list held, so its id stays its own
    return mins.copy(), maxs.copy()


_BOUNDS: dict = {}
_BASES: dict = {}


def aabb_corners(mins, maxs) -> np.ndarray:
    return np.array([[x, y, z] for x in (mins[0], maxs[0]) for y in (mins[1], maxs[1]) for z in (mins[2], maxs[2])])


def frustum_planes(m: np.ndarray) -> np.ndarray:
    """(6, 4) planes a*x + b*y + c*z + d >= 0 inside, of a view-projection with 0..1 clip z."""
    planes = np.array([m[3] + m[0], m[3] - m[0], m[3] + m[1], m[3] - m[1], m[2], m[3] - m[2]])
    return planes / np.linalg.norm(planes[:, :3], axis=1, keepdims=True)


def sun_basis(sun_dir) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(right, up, forward) of the sun's view; forward is the direction light travels (-sun_dir).

    Depends on the sun alone, never on the camera: a camera move then only translates the boxes.
    Kept per direction (read-only arrays): every cascade's box asks it each frame."""
    key = tuple(np.asarray(sun_dir, dtype=np.float64).tolist())
    hit = _BASES.get(key)
    if hit is not None:
        return hit
    f = -np.asarray(sun_dir, dtype=np.float64)
    f = f / np.linalg.norm(f)
    ref = np.array([0.0, 0.0, 1.0]) if abs(f[2]) < 0.99 else np.array([0.0, 1.0, 0.0])
    r = np.cross(f, ref)
    r /= np.linalg.norm(r)
    out = (r, np.cross(r, f), f)
    for a in out:
        a.flags.writeable = False
    if len(_BASES) >= 16:
        _BASES.clear()
    _BASES[key] = out
    return out


def ortho_box(sun_dir, cx: float, cy: float, half: float, dmin: float, dmax: float) -> np.ndarray:
    """Light view-projection of a box: light-space x, y in [c - half, c + half], depth along the
    light from dmin (clip z 0) to dmax (clip z 1)."""
    r, u, f = sun_basis(sun_dir)
    m = np.zeros((4, 4))
    m[0, :3], m[0, 3] = r / half, -cx / half
    m[1, :3], m[1, 3] = u / half, -cy / half
    m[2, :3], m[2, 3] = f / (dmax - dmin), -dmin / (dmax - dmin)
    m[3, 3] = 1.0
    return m


@dataclass
class Cascade:
    view_proj: np.ndarray
    near: float          # the camera-depth slice this cascade was fitted to (metres)
    far: float
    center: np.ndarray   # world centre of the slice's bounding sphere
    radius: float        # half-size of the box (metres)
    texel: float         # metres per shadow texel
    depth_range: float   # metres from clip z 0 to 1

    def to_dict(self) -> dict:
        return {"near_m": self.near, "far_m": self.far, "half_size_m": self.radius, "texel_m": self.texel,
                "depth_range_m": self.depth_range, "center": self.center.tolist(),
                "view_proj": self.view_proj.tolist()}


def cascade_splits(near: float, first: float, ratio: float, count: int) -> list[float]:
    """Slice boundaries: near, first, first*ratio, ... (CryEngine's cascades grow about 3x each)."""
    return [near] + [first * ratio**i for i in range(count)]


def slice_sphere(a: float, b: float, tan_half_diag: float) -> tuple[float, float]:
    """(distance along the view axis, radius) of the smallest sphere around the frustum slice
    between view depths a and b. It depends on the depths and the field of view only, so the
    cascade's size never changes when the camera turns: a precondition of texel snapping."""
    ha, hb = a * tan_half_diag, b * tan_half_diag
    c = (b * b + hb * hb - a * a - ha * ha) / (2.0 * (b - a))
    c = min(max(c, a), b)
    return c, math.sqrt(max((b - c) ** 2 + hb * hb, (c - a) ** 2 + ha * ha))


def fit_cascades(camera, sun_dir, bounds, resolution: int, first: float, ratio: float, count: int,
                 snap: bool = True) -> list[Cascade]:
    """Stable cascades: a box around each slice's bounding sphere, its centre snapped to whole
    shadow texels in light space, its depth range from every caster in `bounds` to the sphere."""
    r_axis, u_axis, f_axis = sun_basis(sun_dir)
    _, _, fwd = camera.basis()
    eye = np.asarray(camera.eye, dtype=np.float64)
    th = math.tan(math.radians(camera.fov_y_deg) / 2)
    tan_diag = th * math.sqrt(1.0 + camera.aspect**2)
    corners = aabb_corners(*bounds)
    dmin_scene = float((corners @ f_axis).min())
    splits = cascade_splits(camera.near, first, ratio, count)
    out = []
    for a, b in zip(splits[:-1], splits[1:]):
        dist, radius = slice_sphere(a, b, tan_diag)
        radius = math.ceil(radius * 16.0) / 16.0  # a tidy size: texels in whole fractions of a metre
        center = eye + fwd * dist
        texel = 2.0 * radius / resolution
        cx, cy, cd = float(center @ r_axis), float(center @ u_axis), float(center @ f_axis)
        if snap:
            cx, cy = round(cx / texel) * texel, round(cy / texel) * texel
        # Depth: from the farthest caster toward the sun to the sphere's back, the far end rounded
        # to 8 m so a small camera move leaves the depth scale (and the bias it implies) unchanged.
        dmin = math.floor(min(dmin_scene, cd - radius) - 1.0)
        dmax = math.ceil((cd + radius + 1.0) / 8.0) * 8.0 if snap else cd + radius + 1.0
        m = ortho_box(sun_dir, cx, cy, radius, dmin, dmax)
        out.append(Cascade(m, a, b, center, radius, texel, dmax - dmin))
    return out


def terrain_box(sun_dir, bounds) -> tuple[np.ndarray, float, float]:
    """The sun's ortho box around the whole scene (terrain VSM): (view_proj, half size, depth range)."""
    r_axis, u_axis, f_axis = sun_basis(sun_dir)
    c = aabb_corners(*bounds)
    x, y, d = c @ r_axis, c @ u_axis, c @ f_axis
    half = 0.5 * max(x.max() - x.min(), y.max() - y.min())
    m = ortho_box(sun_dir, 0.5 * (x.max() + x.min()), 0.5 * (y.max() + y.min()), half, d.min() - 1.0, d.max() + 1.0)
    return m, half, float(d.max() - d.min() + 2.0)


# Cube faces in atlas order (+X, -X, +Y, -Y, +Z, -Z): forward axis and an up vector each.
CUBE_FACES = (
    ((1, 0, 0), (0, 0, 1)), ((-1, 0, 0), (0, 0, 1)),
    ((0, 1, 0), (0, 0, 1)), ((0, -1, 0), (0, 0, 1)),
    ((0, 0, 1), (0, 1, 0)), ((0, 0, -1), (0, -1, 0)),
)
ATLAS_COLUMNS = 3  # faces laid out 3 x 2; face k sits at column k % 3, row k // 3


def cube_face_matrix(position, face: int, near: float, far: float, widen: float) -> np.ndarray:
    """View-projection of one cube face, its 90-degree frustum widened by `widen` (tan of the half
    angle) so the tile's border texels hold the neighbouring faces' depths."""
    f = np.asarray(CUBE_FACES[face][0], dtype=np.float64)
    up = np.asarray(CUBE_FACES[face][1], dtype=np.float64)
    r = np.cross(f, up)
    eye = np.asarray(position, dtype=np.float64)
    view = np.eye(4)
    view[0, :3], view[1, :3], view[2, :3] = r, up, -f
    view[:3, 3] = -view[:3, :3] @ eye
    proj = np.zeros((4, 4))
    proj[0, 0] = proj[1, 1] = 1.0 / widen
    proj[2, 2] = far / (near - far)
    proj[2, 3] = near * far / (near - far)
    proj[3, 2] = -1.0
    return proj @ view


def major_face(d: np.ndarray) -> np.ndarray:
    """Cube face index (CUBE_FACES order) of direction(s) d by the largest |component|."""
    d = np.atleast_2d(d)
    axis = np.argmax(np.abs(d), axis=1)
    neg = d[np.arange(len(d)), axis] < 0
    return axis * 2 + neg


def columns(m: np.ndarray) -> np.ndarray:
    """A matrix as 4 float32 RGBA texels, one column each (WGSL builds mat4x4f from columns)."""
    return np.asarray(m, dtype=np.float64).T.astype(np.float32)
