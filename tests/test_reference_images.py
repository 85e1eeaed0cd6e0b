"""Whole frames against the reference images (tests/reference_views.py lists the views and the
declared tolerance; `make references` regenerates them). On a failure the diff image is written
next to the test's temporary folder and its path named in the message."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from reference_views import MAX_DIFF, MAX_FRACTION, REFERENCE_DIR, VIEWS, render_all


@pytest.fixture(scope="module")
def rendered(renderer):
    return render_all(renderer)


@pytest.mark.parametrize("name", list(VIEWS))
def test_matches_reference(rendered, name, tmp_path):
    ref = np.asarray(Image.open(REFERENCE_DIR / f"{name}.png").convert("RGB"))
    got = rendered[name]
    assert got.shape == ref.shape
    diff = np.abs(got.astype(np.int16) - ref.astype(np.int16))
    over = (diff.max(axis=2) > 0).mean()
    if diff.max() > MAX_DIFF or over > MAX_FRACTION:
        picture = np.concatenate([ref, got, np.clip(diff * 16, 0, 255).astype(np.uint8)], axis=1)
        out = tmp_path / f"{name}-ref-got-diff.png"
        Image.fromarray(picture).save(out)
        pytest.fail(f"{name}: max difference {diff.max()}/255, {over:.2%} of pixels differ "
                    f"(allowed {MAX_DIFF}/255, {MAX_FRACTION:.0%}); reference | render | diff x16: {out}")
