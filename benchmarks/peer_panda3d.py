"""The Panda3D side of benchmarks/compare_panda3d.py: atoll's island in Panda3D, timed.

Runs in its own virtual environment (Panda3D is not an atoll dependency) under an X server:
Panda3D's CommonFilters and shadows use Cg shaders, which need `load-display pandagl` with an
offscreen window (headless EGL silently renders without them). Prints one JSON line.

    python peer_panda3d.py --heightmap H.png --zmin -30 --zmax 110 --eye X,Y,Z --target X,Y,Z \
        --width 640 --height 360 --frames 30 --warmup 5 --effects shadows,ssao,bloom,shafts
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--heightmap", required=True)
    ap.add_argument("--zmin", type=float, required=True)
    ap.add_argument("--zmax", type=float, required=True)
    ap.add_argument("--size-m", type=float, default=1024.0)
    ap.add_argument("--eye", required=True)
    ap.add_argument("--target", required=True)
    ap.add_argument("--sun", default="-0.88,0.34,0.31")
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=360)
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--warmup", type=int, default=5)
    ap.add_argument("--effects", default="")
    ap.add_argument("--screenshot", default=None, help="also save the last frame as a PNG")
    a = ap.parse_args()
    effects = set(filter(None, a.effects.split(",")))

    from panda3d.core import loadPrcFileData

    loadPrcFileData("", f"load-display pandagl\nwindow-type offscreen\nwin-size {a.width} {a.height}\n"
                        "sync-video 0\naudio-library-name null\nframebuffer-multisample 0\n"
                        "notify-level error\ndefault-directnotify-level error")
    from direct.filter.CommonFilters import CommonFilters
    from direct.showbase.ShowBase import ShowBase
    from panda3d.core import (AmbientLight, CardMaker, DirectionalLight, GeoMipTerrain, PNMImage, Point3,
                              Vec3, Vec4)

    base = ShowBase()
    base.disableMouse()
    hfov = math.degrees(2 * math.atan(math.tan(math.radians(30.0)) * a.width / a.height))
    base.camLens.setFov(hfov, 60.0)      # atoll's camera: 60 degrees vertical
    base.camLens.setNearFar(0.25, 8000.0)

    terrain = GeoMipTerrain("island")
    terrain.setHeightfield(PNMImage(a.heightmap))
    terrain.setBlockSize(64)           # atoll's patch size
    terrain.setNear(96)                # atoll's full-detail distance (preset medium)
    terrain.setFar(1536)
    terrain.setFocalPoint(base.camera)
    root = terrain.getRoot()
    root.reparentTo(base.render)
    root.setSz(a.zmax - a.zmin)
    root.setPos(-a.size_m / 2, -a.size_m / 2, a.zmin)
    root.setColor(0.35, 0.45, 0.2, 1)
    terrain.generate()

    cm = CardMaker("sea")
    cm.setFrame(-20000, 20000, -20000, 20000)
    sea = base.render.attachNewNode(cm.generate())
    sea.setP(-90)
    sea.setColor(0.05, 0.2, 0.3, 1)

    sun_dir = Vec3(*map(float, a.sun.split(",")))
    sun = DirectionalLight("sun")
    sun.setColor(Vec4(1.2, 1.1, 0.9, 1))
    sun_np = base.render.attachNewNode(sun)
    sun_np.setPos(sun_dir * 2000)
    sun_np.lookAt(Point3(0, 0, 0))
    base.render.setLight(sun_np)
    amb = AmbientLight("sky")
    amb.setColor(Vec4(0.3, 0.35, 0.45, 1))
    base.render.setLight(base.render.attachNewNode(amb))
    if "shadows" in effects:
        sun.setShadowCaster(True, 2048, 2048)
        sun.getLens().setFilmSize(1100, 1100)
        sun.getLens().setNearFar(10, 4000)
        base.render.setShaderAuto()

    filters = CommonFilters(base.win, base.cam)
    if "ssao" in effects:
        filters.setAmbientOcclusion(numsamples=16)
    if "bloom" in effects:
        filters.setBloom()
    if "shafts" in effects:
        filters.setVolumetricLighting(caster=sun_np, numsamples=32, density=5.0, decay=0.98, exposure=0.1)
    if "hdr" in effects:
        filters.setHighDynamicRange()

    base.camera.setPos(*map(float, a.eye.split(",")))
    base.camera.lookAt(Point3(*map(float, a.target.split(","))), Vec3(0, 0, 1))

    times, cpu = [], []
    for i in range(a.warmup + a.frames):
        t0, c0 = time.perf_counter(), time.process_time()   # process CPU: llvmpipe's threads too
        terrain.update()
        base.graphicsEngine.renderFrame()
        base.win.getScreenshot()         # reads the frame back: waits until it has finished
        if i >= a.warmup:
            times.append((time.perf_counter() - t0) * 1e3)
            cpu.append((time.process_time() - c0) * 1e3)
    if a.screenshot:
        base.win.saveScreenshot(a.screenshot)
    print(json.dumps({"effects": sorted(effects), "width": a.width, "height": a.height,
                      "median_ms": statistics.median(times), "min_ms": min(times), "max_ms": max(times),
                      "median_cpu_ms": statistics.median(cpu),
                      "renderer": base.win.getGsg().getDriverRenderer()}))


if __name__ == "__main__":
    main()
