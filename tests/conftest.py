"""Shared fixtures: one renderer (device + island) for the whole session, on the real adapter."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from atoll.api import Renderer, Settings

SMALL = dict(width=320, height=180)


@pytest.fixture(scope="session")
def renderer() -> Renderer:
    return Renderer()


@pytest.fixture(scope="session")
def render(renderer):
    """render(**settings) -> (frame, capture) at a small size; capture(name) reads a resource."""

    def go(**kw):
        frame = renderer.render(Settings(**{**SMALL, **kw}))
        return frame, renderer.capture

    return go


@pytest.fixture(scope="session")
def beach_capture(tmp_path_factory):
    """`atoll capture --report` of the beach at 320x180, run once: the CLI's capture test and the
    frame report's tests read the same folder (a capture is one of the suite's longest renders)."""
    out = tmp_path_factory.mktemp("beach") / "cap"
    r = subprocess.run([sys.executable, "-m", "atoll", "capture", "--report", "--out", str(out),
                        "--width", "320", "--height", "180", "--camera", "beach"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "index.html" in r.stderr
    return out


def view_vectors(camera, width: int, height: int) -> np.ndarray:
    """numpy version of shaders/depth.wgsl view_vector at every pixel centre: (H, W, 3)."""
    c = camera.far_corners()
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    top = c[0][None, :] * (1 - u)[:, None] + c[1][None, :] * u[:, None]
    bottom = c[2][None, :] * (1 - u)[:, None] + c[3][None, :] * u[:, None]
    return top[None] * (1 - v)[:, None, None] + bottom[None] * v[:, None, None]
