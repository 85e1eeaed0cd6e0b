"""What a scene file describes, as plain frozen dataclasses (scene/scene_file.py reads them from
TOML, scene/scene.py builds the scene from them). The defaults are the built-in island.

Coordinates are the file's: metres, Z up, with the sea at `sea_level`. The renderer keeps its
water plane at z = 0 (many shaders assume it), so the built scene shifts everything by
-sea_level: terrain heights, object and light positions, camera presets (`SceneSpec.to_world`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .objects import BUILTIN_KINDS as OBJECT_KINDS  # noqa: F401  (the kinds a scene file may name)

SPECIES = ("palm", "bush", "fern", "grass", "tree")   # scene/vegetation.py SPECIES


@dataclass(frozen=True)
class TerrainSpec:
    seed: int = 1
    size_m: float = 1024.0
    heightmap: str | None = None              # path (resolved against the scene file's folder)
    height_range: tuple[float, float] = (0.0, 100.0)   # metres at map values 0 and full scale
    raw_width: int | None = None              # .raw maps only
    raw_height: int | None = None
    raw_dtype: str = "uint16"
    channel: str | None = None                # 8-bit colour PNGs: "luminance" (default), "r", "g", "b", "a"
    stamp: tuple = ()                         # the map file's (mtime_ns, size): an edited map is a new terrain


@dataclass(frozen=True)
class ObjectSpec:
    kind: str | None = None                   # a built-in kind (OBJECT_KINDS) ...
    gltf: str | None = None                   # ... or a .gltf / .glb file
    position: tuple[float, ...] = (0.0, 0.0)  # (x, y): on the ground; (x, y, z): at that height
    rotation: tuple[float, float, float] = (0.0, 0.0, 0.0)   # degrees about X, then Y, then Z
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    tint: tuple[float, float, float] = (1.0, 1.0, 1.0)


@dataclass(frozen=True)
class LightSpec:
    position: tuple[float, float, float]
    color: tuple[float, float, float] = (1.0, 0.72, 0.42)
    intensity: float = 10.0
    radius: float = 24.0
    name: str = "lamp"


@dataclass(frozen=True)
class SceneSpec:
    path: str | None = None                   # the file it came from (None: built in)
    terrain: TerrainSpec = field(default_factory=TerrainSpec)
    sea_level: float = 0.0
    vegetation: tuple[tuple[str, float], ...] = tuple((s, 1.0) for s in SPECIES)   # density x per species
    island_objects: bool = True               # the hut, barrels, container, crates, rocks of the island
    objects: tuple[ObjectSpec, ...] = ()
    island_lights: bool = True                # the lamp by the hut
    lights: tuple[LightSpec, ...] = ()
    cameras: tuple[tuple[str, tuple, tuple], ...] = ()   # (name, eye, look_at), beside the built-in presets
    # Settings the file gives (time, latitude, day_of_year, camera, quality, snow, frozen_sea,
    # exposure) and pass parameters (weather and [passes]): applied under the command line's.
    settings: tuple[tuple[str, object], ...] = ()
    params: tuple[tuple[str, tuple[tuple[str, float], ...]], ...] = ()
    # Where the file gives the values only the frame can check (the quality preset's name, each
    # [passes.*] value): (key path, "FILE:LINE: key") for api.py's errors; not part of the scene.
    places: tuple[tuple[tuple, str], ...] = field(default=(), compare=False)

    def vegetation_scale(self) -> dict[str, float]:
        return dict(self.vegetation)

    def world_key(self) -> tuple:
        """What the GPU geometry depends on: the Renderer rebuilds it when this changes."""
        return (self.terrain, self.sea_level, self.island_objects, self.objects)

    def settings_dict(self) -> dict:
        return dict(self.settings)

    def params_dict(self) -> dict[str, dict]:
        return {k: dict(v) for k, v in self.params}


DEFAULT = SceneSpec()
