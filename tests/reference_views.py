"""The reference views: every camera preset, plus a sunset, a night and a snow view, at 320x180.

`python tests/reference_views.py` (or `make references`) renders them anew into tests/reference/;
tests/test_reference_images.py compares each render with its PNG. An intended change of the
image regenerates them in a commit that says why; an unintended one is a bug.
"""

from __future__ import annotations

from pathlib import Path

REFERENCE_DIR = Path(__file__).with_name("reference")

# name -> Settings keywords (width/height added by the caller)
VIEWS = {
    "overview": dict(camera="overview"),
    "beach": dict(camera="beach"),
    "summit": dict(camera="summit"),
    "sea": dict(camera="sea"),
    "beach_sunset": dict(camera="beach", time="18:20"),
    "sea_night": dict(camera="sea", time="23:00"),
    "summit_snow": dict(camera="summit", time="12:00", snow=6.0),
}
SIZE = dict(width=320, height=180)

# Declared tolerance: a channel may differ by at most MAX_DIFF (of 255), and at most
# MAX_FRACTION of the pixels may differ at all. Rendering is deterministic on one adapter; the
# slack covers a changed summation order (documented where it happens).
MAX_DIFF = 1
MAX_FRACTION = 0.01


def render_all(renderer, names=None):
    """{name: (H, W, 3) uint8} for the named views (all by default)."""
    from atoll.api import Settings

    out = {}
    for name in names or VIEWS:
        frame = renderer.render(Settings(**SIZE, **VIEWS[name]))
        out[name] = frame.image[..., :3]
    return out


def main() -> None:
    from PIL import Image

    from atoll.api import Renderer

    REFERENCE_DIR.mkdir(exist_ok=True)
    for name, rgb in render_all(Renderer()).items():
        Image.fromarray(rgb).save(REFERENCE_DIR / f"{name}.png", optimize=True)
        print(f"wrote {REFERENCE_DIR / name}.png")


if __name__ == "__main__":
    main()
