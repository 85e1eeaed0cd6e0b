"""Scene-file load time and glTF import time (issue 13).

    PYTHONPATH=src .venv/bin/python benchmarks/scene_load.py --triangles 100000 --repeat 5

Medians over --repeat runs (caches cleared each time) of: loading and checking the shipped
island.toml; writing, then importing a glTF sheet of about --triangles triangles (.glb, 32-bit
indices, normals, uvs; tangents computed); loading a scene file that names that model (which
imports it while checking); building the scene's object placement with the model in it; loading a
scene file with a 1025 x 1025 16-bit PNG heightmap, and building its terrain (normals, materials,
patches, LOD indices, skirts, the Terrain AO bake).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

import numpy as np  # noqa: E402
from gltf_cube import grid_arrays, write_mesh_gltf  # noqa: E402
from PIL import Image  # noqa: E402

from atoll.scene import gltf, scene_file, scene_objects  # noqa: E402
from atoll.scene.scene import terrain_for  # noqa: E402


def median_ms(fn, repeat: int) -> float:
    out = []
    for _ in range(repeat):
        gltf._load.cache_clear()
        scene_objects._CACHE.clear()
        t0 = time.perf_counter()
        fn()
        out.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(out)


def _uncached_terrain(spec):
    terrain_for.cache_clear()
    return terrain_for(spec.terrain, 1)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--triangles", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    cells = int(math.ceil(math.sqrt(a.triangles / 2)))
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        model = write_mesh_gltf(d / "sheet.glb", *grid_arrays(cells), texture=False)
        scene = d / "scene.toml"
        scene.write_text('[[objects]]\ngltf = "sheet.glb"\nposition = [0, 0]\nscale = 20\n')
        png = d / "map.png"   # a 1025 x 1025 16-bit heightmap: the largest grid the terrain takes
        yy, xx = np.mgrid[-1:1:1025j, -1:1:1025j]
        Image.fromarray(np.round(np.clip(1 - np.hypot(xx, yy), 0, 1) * 65535).astype(np.uint16)).save(png)
        (d / "map.toml").write_text('[terrain]\nheightmap = "map.png"\nheight_range = [-30.0, 120.0]\n')
        map_spec = scene_file.load(d / "map.toml")
        tris = gltf.load_gltf(model).triangles()
        spec = scene_file.load(scene)
        terrain = terrain_for(spec.terrain, 1)
        rows = [("island.toml load + check", median_ms(lambda: scene_file.load(scene_file.ISLAND), a.repeat)),
                (f"glTF import, {tris} triangles", median_ms(lambda: gltf.load_gltf(model), a.repeat)),
                ("scene file naming it: load + check", median_ms(lambda: scene_file.load(scene), a.repeat)),
                ("its placement (import + instances)", median_ms(lambda: scene_objects.scene_placement(terrain, spec),
                                                                 a.repeat)),
                ("1025^2 PNG heightmap: load + check", median_ms(lambda: scene_file.load(d / "map.toml"), a.repeat)),
                ("  its terrain (read, resample, build)", median_ms(lambda: _uncached_terrain(map_spec), a.repeat))]
        print(f"{model.stat().st_size / 1e6:.1f} MB .glb, medians of {a.repeat}")
        for name, ms in rows:
            print(f"  {name:<40}{ms:9.1f} ms")


if __name__ == "__main__":
    main()
