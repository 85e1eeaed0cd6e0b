"""The Frame uniform block (mirrors shaders/frame.wgsl): packed with numpy, one write per frame."""

from __future__ import annotations

import numpy as np

# (name, float32 count); every field is a mat4 or vec4, so WGSL's layout has no padding.
FIELDS = (
    ("view", 16), ("proj", 16), ("view_proj", 16), ("inv_view_proj", 16),
    ("cam_pos", 4), ("cam", 4), ("far_corners", 16), ("screen", 4),
    ("sun_dir", 4), ("sun_color", 4), ("ambient", 4), ("sky_zenith", 4), ("sky_horizon", 4),
    ("post", 4),
)
SIZE = 4 * sum(n for _, n in FIELDS)


def _mat(m: np.ndarray) -> np.ndarray:
    return np.asarray(m, dtype=np.float64).T.ravel()  # WGSL matrices are column-major


def _vec4(v, w: float = 0.0) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64).ravel()
    return np.concatenate([v, np.full(4 - len(v), w)])


def sky_colors(sun) -> tuple[np.ndarray, np.ndarray]:
    """sky_dome's inputs from the atmosphere model (scene/atmosphere.py): zenith rgb + the blend
    exponent in w, horizon rgb + the Mie aureole's strength relative to sunlight in w."""
    from ..scene.atmosphere import state_for

    st = state_for(sun)
    return np.append(st.zenith, st.dome_power), np.append(st.horizon, st.dome_mie)


_TIME = 4 * 16 + 4 + 3   # the float index of cam.w, the animation time
_kept: dict = {}         # the last frame's floats by what they depend on besides the time


def pack_frame(camera, sun, width: int, height: int, time_s: float = 0.0, exposure: float = 1.0,
               snow: float = 0.0, frozen_sea: bool = False) -> bytes:
    """The Frame block; a still camera and sun (a steady loop) pack only the time again."""
    state = getattr(camera, "_state", None)
    key = (state() if state else None, sun._state(), width, height,
           exposure, snow, bool(frozen_sea))
    data = _kept.get(key) if state else None
    if data is None:
        data = _pack_frame(camera, sun, width, height, time_s, exposure, snow, frozen_sea)
        _kept.clear()
        _kept[key] = data
    data = data.copy()
    data[_TIME] = time_s
    return data.tobytes()


def _pack_frame(camera, sun, width: int, height: int, time_s: float, exposure: float, snow: float,
                frozen_sea: bool) -> np.ndarray:
    view, proj = camera.view(), camera.proj()
    vp = proj @ view
    parts = {
        "view": _mat(view), "proj": _mat(proj), "view_proj": _mat(vp), "inv_view_proj": _mat(np.linalg.inv(vp)),
        "cam_pos": _vec4(camera.eye, 1.0),
        "cam": _vec4([camera.near, camera.far, 1.0 / camera.far, time_s]),
        "far_corners": np.concatenate([_vec4(c) for c in camera.far_corners()]),
    }
    head = np.concatenate([parts[name] for name, _ in FIELDS[:_SCREEN]]).astype(np.float32)
    data = np.concatenate([head, _tail(sun, width, height, exposure, snow, frozen_sea)])
    assert data.nbytes == SIZE
    return data


_SCREEN = [name for name, _ in FIELDS].index("screen")   # the fields from here on: no camera in them
_tails: dict = {}


def _tail(sun, width: int, height: int, exposure: float, snow: float, frozen_sea: bool) -> np.ndarray:
    """The screen, sun, sky and post fields (float32), kept per sun and settings: a moving
    camera packs only its own fields again (~20 small numpy calls fewer a frame)."""
    key = (sun._state(), width, height,
           exposure, snow, bool(frozen_sea))
    hit = _tails.get(key)
    if hit is not None:
        return hit
    zenith, horizon = sky_colors(sun)
    parts = {
        "screen": _vec4([width, height, 1.0 / width, 1.0 / height]),
        "sun_dir": _vec4(sun.direction()), "sun_color": _vec4(sun.color()), "ambient": _vec4(sun.ambient()),
        "sky_zenith": _vec4(zenith), "sky_horizon": _vec4(horizon), "post": _vec4([exposure, snow, float(frozen_sea)]),
    }
    tail = np.concatenate([parts[name] for name, _ in FIELDS[_SCREEN:]]).astype(np.float32)
    tail.setflags(write=False)
    _tails.clear()
    _tails[key] = tail
    return tail
