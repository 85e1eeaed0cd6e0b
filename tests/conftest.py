"""Shared fixtures: one renderer (device + island) for the whole session, on the real adapter."""

from __future__ import annotations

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


def view_vectors(camera, width: int, height: int) -> np.ndarray:
    """numpy version of shaders/depth.wgsl view_vector at every pixel centre: (H, W, 3)."""
    c = camera.far_corners()
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    top = c[0][None, :] * (1 - u)[:, None] + c[1][None, :] * u[:, None]
    bottom = c[2][None, :] * (1 - u)[:, None] + c[3][None, :] * u[:, None]
    return top[None] * (1 - v)[:, None, None] + bottom[None] * v[:, None, None]
