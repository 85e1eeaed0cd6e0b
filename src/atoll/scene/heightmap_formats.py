"""Heightmap image formats beyond 16-bit greyscale PNG (scene/heightmap.py calls these):

- 8-bit PNGs, greyscale or RGB(A) or palette: the heightmaps found in the wild are mostly these.
  The height is the luminance (0.299 R + 0.587 G + 0.114 B, kept in floating point) or one named
  channel (`channel = "r"` in the scene file's [terrain]); 8 bits give 256 levels, and a note says
  so (a 16-bit greyscale PNG gives 65536).
- GeoTIFF / TIFF elevation models (.tif, .tiff) through tifffile (`pip install 'atoll[geotiff]'`),
  first image, first band: elevations in any unit, no-data samples (the GDAL_NODATA tag, NaN,
  values at or below -1e4) set to the lowest valid one, then the range min..max stretched to
  0..1 (height_range then gives the metres; a note names the file's range).
"""

from __future__ import annotations

import numpy as np

from ..notes import note

CHANNELS = ("luminance", "r", "g", "b", "a")
_LUMA = np.array([0.299, 0.587, 0.114])
MAX_TIFF_BYTES = 16385 * 16385 * 8   # a float64 map of MAX_SIDE: the reader refuses more


def png_8bit(im, path, channel: str | None, fail) -> np.ndarray:
    """An 8-bit PIL image (L, LA, P, RGB, RGBA, 1) -> 0..1 float64, with the precision note."""
    mode = im.mode
    if mode in ("P", "PA", "1", "CMYK", "YCbCr", "LAB", "HSV"):
        im = im.convert("RGBA" if "A" in mode or "transparency" in im.info else "RGB")
        mode = im.mode
    if mode not in ("L", "LA", "RGB", "RGBA"):
        fail(f"unsupported PNG mode {mode} (expected 16-bit or 8-bit greyscale, RGB or RGBA)")
    a = np.asarray(im).astype(np.float64)
    if a.ndim == 2:
        a = a[..., None]
    bands = {"L": "l", "LA": "la", "RGB": "rgb", "RGBA": "rgba"}[mode]
    ch = (channel or "luminance").lower()
    if ch not in CHANNELS:
        fail(f"channel {channel!r}: expected one of {', '.join(CHANNELS)}")
    if ch == "luminance":
        v = a[..., 0] if bands[0] == "l" else a[..., :3] @ _LUMA
        what = "grey" if bands[0] == "l" else "luminance of R, G, B"
    else:
        if bands[0] == "l" and ch in "rgb":
            k = 0   # a grey image's one channel is every colour
        elif ch in bands:
            k = bands.index(ch)
        else:
            fail(f"channel {ch!r}: the PNG (mode {mode}) has no such channel")
        v = a[..., k]
        what = f"channel {ch}"
    note(f"heightmap {path}: 8-bit PNG ({mode}, {what}): 256 height levels, steps of 1/255 of "
         "height_range; a 16-bit greyscale PNG gives 65536")
    return v / 255.0


def tiff(p, path, fail) -> np.ndarray:
    """A GeoTIFF / TIFF elevation model -> 0..1 float64 (see the module's docstring)."""
    try:
        import tifffile
    except ImportError:
        fail("a TIFF heightmap needs tifffile: pip install 'atoll[geotiff]' (or convert the DEM to a "
             "16-bit greyscale PNG: gdal_translate -ot UInt16 -scale IN.tif OUT.png)")
    try:
        with tifffile.TiffFile(p) as tf:
            page = tf.pages[0]
            shape, dtype = tuple(page.shape), np.dtype(page.dtype)
            if max(shape[:2], default=0) > 16385 or np.prod(shape) * 8 > MAX_TIFF_BYTES:
                fail(f"shape {shape}: at most 16385 samples a side")
            nodata = page.tags.get("GDAL_NODATA")
            a = page.asarray()
    except Exception as e:
        if type(e).__name__ == "UsageError":
            raise
        fail(f"not a readable TIFF ({' '.join(str(e).split())[:200]})")
    if a.ndim == 3:   # bands last (or first, for planar files): take the first
        a = a[..., 0] if a.shape[-1] <= 4 else a[0]
    if a.ndim != 2 or min(a.shape) < 2:
        fail(f"shape {a.shape}: expected a 2D map of at least 2 x 2 samples")
    if dtype.kind not in "uif":
        fail(f"dtype {dtype}: expected integers or floats")
    a = a.astype(np.float64)
    bad = ~np.isfinite(a) | (a <= -1e4)
    if nodata is not None:
        try:
            bad |= a == float(str(nodata.value).strip("\x00 "))
        except ValueError:
            pass
    if bad.all():
        fail("every sample is no-data")
    lo, hi = float(a[~bad].min()), float(a[~bad].max())
    a[bad] = lo
    span = hi - lo
    note(f"heightmap {path}: TIFF elevations {lo:g}..{hi:g} (file units) stretched to height_range"
         f"{f'; {int(bad.sum())} no-data samples set to the lowest' if bad.any() else ''}"
         f" (height_range = [{lo:g}, {hi:g}] keeps them in metres)")
    return (a - lo) / span if span > 0 else np.zeros_like(a)
