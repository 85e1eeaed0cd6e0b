"""The measures of issue #21 [look-sky], shared by tests/test_look_sky.py and benchmarks/look_sky.py.

All on the real frame: the LDR image (sRGB bytes), the final linear depth (the ocean writes the
water's), `scene_depth` (the depth behind the water) and the camera's view vectors."""

from __future__ import annotations

import math

import numpy as np

from atoll.api import Settings
from atoll.scene import atmosphere as A
from conftest import view_vectors

REC709 = np.array([0.2126, 0.7152, 0.0722])
OPEN_SEA = (2500.0, 0.0, 3.0), (5000.0, 300.0, 0.0)   # an eye out at sea looking away from the island


def luma(img: np.ndarray) -> np.ndarray:
    return img[..., :3].astype(np.float64) @ REC709


def _frame(r, s: Settings):
    f = r.render(s)
    depth = r.capture("linear_depth")[..., 0]
    behind = r.capture("scene_depth")[..., 0]
    return f, depth, behind


def horizon_step(img: np.ndarray, depth: np.ndarray, behind: np.ndarray, rows: int = 3) -> float | None:
    """Mean LDR luma of the `rows` sea rows just below the horizon over the `rows` sky rows just
    above it, over the columns where the horizon is open sea (None: no such column)."""
    sky = depth >= 0.9999
    water = depth < behind - 1e-6
    lum = luma(img)
    up, down = [], []
    h = img.shape[0]
    for x in range(img.shape[1]):
        col = sky[:, x]
        if not col[0]:
            continue
        y = int(np.argmin(col)) if not col.all() else h   # the first row that is not sky
        if y < rows or y + rows > h or not col[y - rows:y].all() or not water[y:y + rows, x].all():
            continue
        up.append(lum[y - rows:y, x].mean())
        down.append(lum[y:y + rows, x].mean())
    if len(up) < 4:
        return None
    return float(np.mean(down) / max(np.mean(up), 1e-6))


def frame_metrics(r, s: Settings) -> dict:
    f, depth, behind = _frame(r, s)
    img = f.image[..., :3].astype(np.float64)
    cam = f.camera
    far = cam.far
    water = depth < behind - 1e-6
    open_sea = water & ((behind - depth) * far > 30.0) & (depth * far > 300.0)   # deep and far: the open sea
    out = {}
    if open_sea.sum() > 50:
        px = img[open_sea]
        out["sea_blue_red"] = float(np.median(px[:, 2] / np.maximum(px[:, 0], 1.0)))
    step = horizon_step(f.image, depth, behind)
    if step is not None:
        out["horizon_step"] = step
    lum = luma(f.image)
    out["luma_p5"], out["luma_p95"] = (float(x) for x in np.percentile(lum, [5, 95]))
    sky = depth >= 0.9999
    v = view_vectors(cam, img.shape[1], img.shape[0])
    v /= np.linalg.norm(v, axis=-1, keepdims=True)
    away = sky & (v @ f.scene.sun.direction() < math.cos(math.radians(4.0)))
    if away.sum() > 50:
        out["cloud_max"] = float(np.percentile(lum[away], 99.9))
    return out


def zenith_blue_red(r, width: int = 320, height: int = 180, time: str = "12:00") -> float:
    """LDR blue / red of the clearest sky (its 90th percentile) within 4 degrees of a direction 50
    degrees from the sun, on the far side of the zenith."""
    s = Settings(width=width, height=height, time=time)
    sun = s.sun().direction()
    horiz = sun[:2] / max(np.linalg.norm(sun[:2]), 1e-9)
    el = math.pi - (math.asin(sun[2]) + math.radians(50.0))   # elevation past the zenith
    d = np.array([-horiz[0] * math.cos(el), -horiz[1] * math.cos(el), math.sin(el)])
    eye = np.array(OPEN_SEA[0])
    f, depth, _ = _frame(r, Settings(width=width, height=height, time=time, eye=tuple(eye),
                                     look_at=tuple(eye + 1000.0 * d)))
    v = view_vectors(f.camera, width, height)
    v /= np.linalg.norm(v, axis=-1, keepdims=True)
    near = (v @ d > math.cos(math.radians(4.0))) & (depth >= 0.9999)
    px = f.image[..., :3].astype(np.float64)[near]
    return float(np.percentile(px[:, 2] / np.maximum(px[:, 0], 1.0), 90))


def reflection_error(r, width: int = 320, height: int = 180, time: str = "12:00") -> float:
    """The reflection's sky against the sky model (scene/atmosphere.py sky_radiance, the sky
    pass's own) along the mirrored rays, out at sea where the mirror holds only sky: the 95th
    percentile over pixels of the worst channel's relative error (pixels within 10 degrees of
    the moon left out: its corona is drawn on top of the model in both; the clouds switched off,
    which the reflection draws over the model as the sky pass's frame does)."""
    s = Settings(width=width, height=height, time=time, eye=OPEN_SEA[0], look_at=OPEN_SEA[1],
                 disable=("high_clouds", "low_clouds"))
    f = r.render(s)
    refl = r.capture("reflection")[..., :3].astype(np.float64)
    h, w = refl.shape[:2]
    v = view_vectors(f.camera, w, h)
    v /= np.linalg.norm(v, axis=-1, keepdims=True)
    down = v[..., 2] < -0.01
    m = v[down] * np.array([1.0, 1.0, -1.0])
    state = A.state_for(f.scene.sun)
    keep = m @ state.moon_dir < math.cos(math.radians(10.0))
    model = A.sky_radiance(state, m[keep])
    got = refl[down][keep]
    err = np.abs(got - model) / np.maximum(model, 1e-4)
    return float(np.percentile(err.max(-1), 95))


def turn_shimmer(r, camera: str = "sea", time: str = "12:00", pixels: float = 0.3,
                 width: int = 320, height: int = 180) -> float:
    """Mean absolute change (0..1) of the sky's LDR pixels when the camera turns `pixels` of a
    pixel about the vertical: a prefiltered sky changes by a fraction of its local gradient."""
    s = Settings(width=width, height=height, camera=camera, time=time)
    f0 = r.render(s)
    d0 = r.capture("linear_depth")[..., 0]
    cam = f0.camera
    eye, look = np.array(cam.eye, np.float64), np.array(cam.target, np.float64)
    a = math.radians(cam.fov_y_deg) / height * pixels
    v = look - eye
    c, si = math.cos(a), math.sin(a)
    turned = eye + np.array([c * v[0] - si * v[1], si * v[0] + c * v[1], v[2]])
    f1 = r.render(Settings(width=width, height=height, time=time, eye=tuple(eye), look_at=tuple(turned)))
    d1 = r.capture("linear_depth")[..., 0]
    sky = (d0 >= 0.9999) & (d1 >= 0.9999)
    diff = np.abs(f0.image[..., :3].astype(np.float64) - f1.image[..., :3]) / 255
    return float(diff[sky].mean())


def moon_glint(r, time: str = "21:00", width: int = 320, height: int = 180) -> tuple[float, float]:
    """Looking out to sea toward the moon's azimuth (the horizon across the middle): (the sea's
    mean luma in the moon's column band over the brighter of the bands a quarter-screen to
    either side, the horizon step of horizon_step)."""
    s = Settings(width=width, height=height, time=time)
    m = A.state_for(s.sun()).moon_dir
    az = m[:2] / np.linalg.norm(m[:2])
    eye = np.array(OPEN_SEA[0])
    f, depth, behind = _frame(r, Settings(width=width, height=height, time=time, eye=tuple(eye),
                                          look_at=(eye[0] + 1000 * az[0], eye[1] + 1000 * az[1], eye[2])))
    lum = luma(f.image)
    water = depth < behind - 1e-6
    v = view_vectors(f.camera, width, height)
    v /= np.linalg.norm(v, axis=-1, keepdims=True)
    cols = np.arange(width)
    cx = int(np.argmax((v[height // 2] @ m)))        # the moon's column (centre when it is in view)
    band = width // 20

    def mean_band(c):
        sel = (np.abs(cols - c) <= band)[None, :] & water
        return lum[sel].mean()

    centre = mean_band(cx)
    side = max(mean_band(cx - width // 4), mean_band(cx + width // 4))
    return float(centre / max(side, 1e-6)), horizon_step(f.image, depth, behind)
