"""The scene: the island's terrain, the sun, and the camera presets that frame it."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from ..errors import UsageError
from .camera import Camera
from .lights import PointLight, default_lights
from .spec import DEFAULT, SceneSpec, TerrainSpec
from .sun import Sun
from .terrain import Terrain, build_terrain, generate_island, island_heights

SEA_LEVEL = 0.0
SEA_EXTENT = 20000.0  # metres: the sea quad reaches past the far plane in every direction
EYE_HEIGHT = 1.8

PRESET_ABOUT = {
    "overview": "aerial view of the whole island, sun from the side",
    "beach": "in the shallows off the beach, looking over the island toward the sun",
    "summit": "from the top of the island out over the sea",
    "sea": "from a boat, looking at the cliff",
}


@lru_cache(maxsize=4)
def island(seed: int) -> Terrain:
    return generate_island(seed)


@lru_cache(maxsize=4)
def terrain_for(spec: TerrainSpec, seed: int, sea_level: float = 0.0) -> Terrain:
    """The terrain a scene file describes, shifted so its sea level is the renderer's z = 0."""
    if spec.heightmap is None:
        if spec.size_m == TerrainSpec.size_m and sea_level == 0.0:
            return island(seed)   # the built-in island: one cache for --seed and scene files
        h, marks = island_heights(seed, int(spec.size_m) + 1, 1.0)
        return build_terrain(h - np.float32(sea_level), 1.0, seed, marks)
    from .heightmap import heightmap_grid, read_values

    values = read_values(spec.heightmap, spec.raw_width, spec.raw_height, spec.raw_dtype, spec.channel)
    h, spacing = heightmap_grid(values, spec.size_m, *spec.height_range)
    return build_terrain(h - np.float32(sea_level), spacing, seed)


@dataclass
class Scene:
    terrain: Terrain
    sun: Sun
    presets: dict[str, tuple[tuple, tuple]] = field(default_factory=dict)  # name -> (eye, target)
    lights: list[PointLight] = field(default_factory=list)  # point lights (scene/lights.py)
    spec: SceneSpec = DEFAULT                               # what it was built from (scene/spec.py)
    placement: object = None                                # scene/objects.Placement: the objects

    def camera(self, name: str | None = None, eye=None, target=None, aspect: float = 16 / 9) -> Camera:
        if eye is not None or target is not None:
            if eye is None or target is None:
                raise UsageError("--eye and --look-at go together")
            if np.allclose(eye, target):
                raise UsageError("--eye and --look-at must differ")
            return Camera(tuple(eye), tuple(target), aspect=aspect)
        name = name or "overview"
        if name not in self.presets:
            raise UsageError(f"unknown camera {name!r} (presets: {', '.join(self.presets)})")
        e, t = self.presets[name]
        return Camera(e, t, aspect=aspect)


def _ground(terrain: Terrain, x: float, y: float) -> float:
    h = float(terrain.height_at(x, y))
    return max(SEA_LEVEL, h if math.isfinite(h) else SEA_LEVEL)


def _shore_along(terrain: Terrain, direction: np.ndarray) -> float:
    """Distance from the island centre to the last dry ground along a horizontal direction."""
    t = np.arange(0.0, terrain.size_m / 2, 1.0)
    h = terrain.height_at(t * direction[0], t * direction[1])
    dry = np.flatnonzero(np.nan_to_num(h, nan=-1.0) > 0.4)
    return float(t[dry[-1]]) if len(dry) else 0.0


def presets(terrain: Terrain, sun: Sun) -> dict[str, tuple[tuple, tuple]]:
    s = sun.direction()
    sun_xy = s[:2] / max(np.linalg.norm(s[:2]), 1e-6)
    out = {}
    # Overview: front-lit from the side, high enough to see the whole coastline.
    a = math.atan2(sun_xy[1], sun_xy[0]) + math.radians(140)
    out["overview"] = ((640 * math.cos(a), 640 * math.sin(a), 290.0), (0.0, 0.0, 10.0))
    # Beach: at the water's edge opposite the sun, looking back over the island into the sun.
    away = -sun_xy
    r = _shore_along(terrain, away) + 45.0
    bx, by = away * r
    eye = (bx, by, _ground(terrain, bx, by) + EYE_HEIGHT)
    out["beach"] = (eye, (bx + sun_xy[0] * 100, by + sun_xy[1] * 100, eye[2] + 14.0))
    # Summit: from the highest point toward the sun-side sea.
    sx, sy = terrain.landmarks.get("summit_xy", (0.0, 0.0))
    j, i = np.unravel_index(np.argmax(terrain.heights), terrain.heights.shape)
    sx, sy = terrain.origin[0] + i * terrain.spacing, terrain.origin[1] + j * terrain.spacing
    eye = (sx, sy, _ground(terrain, sx, sy) + EYE_HEIGHT + 2.0)
    out["summit"] = (eye, (sx + sun_xy[1] * 300, sy - sun_xy[0] * 300, eye[2] - 40.0))
    # Sea: from a boat 380 m off the cliff.
    ca = terrain.landmarks.get("cliff_angle", 0.0)
    d = np.array([math.cos(ca), math.sin(ca)])
    shore = _shore_along(terrain, d)
    ex, ey = d * (shore + 380.0)
    tx, ty = d * shore
    out["sea"] = ((ex, ey, 6.0), (tx, ty, 20.0))
    return out


def build_scene(seed: int = 1, sun: Sun | None = None, spec: SceneSpec | None = None) -> Scene:
    """The scene of a spec (default: the built-in island) with this terrain seed and sun."""
    from .scene_objects import scene_placement

    sun = sun or Sun()
    spec = spec or DEFAULT
    terrain = terrain_for(spec.terrain, seed, spec.sea_level)
    # built every frame: the presets (shore searches) and the island's lamps are kept on the
    # terrain per sun direction (the only other thing they depend on)
    kept = terrain.__dict__.setdefault("_scene_cache", {})
    key = tuple(float(x) for x in sun.direction())
    if key not in kept:
        if len(kept) >= 8:
            kept.clear()
        kept[key] = presets(terrain, sun)
    cams = dict(kept[key])
    shift = np.array([0.0, 0.0, spec.sea_level])
    cams.update({name: (tuple(np.subtract(eye, shift)), tuple(np.subtract(at, shift)))
                 for name, eye, at in spec.cameras})
    if spec.island_lights and "_lamps" not in terrain.__dict__:
        terrain.__dict__["_lamps"] = default_lights(terrain)
    lights = list(terrain.__dict__["_lamps"]) if spec.island_lights else []
    lights += [PointLight(tuple(np.subtract(li.position, shift)), li.color, li.intensity, li.radius, li.name)
               for li in spec.lights]
    return Scene(terrain=terrain, sun=sun, presets=cams, lights=lights, spec=spec,
                 placement=scene_placement(terrain, spec))
