"""Heightmaps from files: PNG (16-bit greyscale; 8-bit greyscale, RGB or RGBA by luminance or a
named channel), GeoTIFF (scene/heightmap_formats.py), .npy, or .raw, resampled onto the
renderer's terrain grid.

Heights are `low + value / max * (high - low)` metres, where max is the format's full scale
(65535 for 16-bit PNGs and integer arrays; for float arrays the values are taken as 0..1).
The image's first row is the north edge (+Y): images are read the way they are viewed, with
north up and east to the right. The map covers size_m x size_m centred on the origin; a map that
is not square is stretched to the square. The grid (scene/terrain.py) has N - 1 cells per side,
a multiple of 256 up to 1024 (so the patches fit Terrain AO's atlas), at least the map's own
resolution when it is smaller; heights are bilinear between the map's samples.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import UsageError

RAW_DTYPES = ("uint8", "uint16", "float32")
GRID_STEP = 256       # cells: one 4x4 block of 64-cell patches
MAX_CELLS = 1024      # 16 x 16 patches: Terrain AO's atlas (scene/terrain_info.ATLAS_TILES)
MAX_SIDE = 16385      # samples a side a map may have (16 x the finest grid; it is resampled down)
MAX_FILE_BYTES = MAX_SIDE * MAX_SIDE * 8 + (1 << 20)   # a float64 .npy of MAX_SIDE^2 and its header


def _fail(path, why: str):
    raise UsageError(f"heightmap {path}: {why}")


_CACHE: dict = {}          # the last map read (scene files check it, the scene builds from it)
_CACHE_BYTES = 256 << 20  # maps up to this size are kept


def read_values(path: str | Path, width: int | None = None, height: int | None = None,
                dtype: str | None = None, channel: str | None = None) -> np.ndarray:
    """The map as float64 in 0..1, (rows, columns), row 0 north. Bad files raise UsageError.
    channel: for 8-bit colour PNGs, "luminance" (the default) or one of "r", "g", "b", "a".
    Read once: the same unchanged file is not read again (the array is shared: do not modify it)."""
    import os

    from ..io_safety import check_regular

    check_regular(path, f"heightmap {path}", MAX_FILE_BYTES)   # not a FIFO or a device: no hang, no endless read
    st = os.stat(path)
    key = (os.path.realpath(path), st.st_mtime_ns, st.st_size, width, height, dtype, channel)
    if key in _CACHE:
        return _CACHE[key]
    v = _read_values(path, width, height, dtype, channel)
    _CACHE.clear()
    if v.nbytes <= _CACHE_BYTES:
        _CACHE[key] = v
    return v


def _read_values(path, width, height, dtype, channel) -> np.ndarray:
    p = Path(path)
    ext = p.suffix.lower()
    if ext == ".png":
        from ..io_safety import open_image

        try:
            with open_image(p) as im:   # lazy: the header's size is checked before the pixels are read
                mode = im.mode
                _check_size(path, im.size[::-1])
                if mode not in ("I;16", "I;16B", "I;16L", "I"):   # 8-bit grey / RGB(A): heightmap_formats
                    from .heightmap_formats import png_8bit

                    return _checked_2d(path, png_8bit(im, path, channel, lambda why: _fail(path, why)))
                a = np.asarray(im).astype(np.float64)
        except UsageError:
            raise
        except Exception as e:   # PIL's errors for broken or huge files (UnidentifiedImageError, DecompressionBombError, ...)
            _fail(path, f"not a readable PNG ({_why(e)})")
        if mode == "I" and (a.min() < 0 or a.max() > 65535):
            _fail(path, "not a 16-bit greyscale PNG (values outside 0..65535)")
        v = a / 65535.0
    elif ext in (".tif", ".tiff"):
        from .heightmap_formats import tiff

        v = tiff(p, path, lambda why: _fail(path, why))
    elif ext == ".npy":
        v = _scaled(path, _npy(p, path))
    elif ext == ".raw":
        if width is None or height is None:
            _fail(path, "a .raw heightmap needs width and height in the scene file")
        dt = np.dtype(dtype or "uint16")
        expect = width * height * dt.itemsize
        size = p.stat().st_size
        if size != expect:
            _fail(path, f"{size} bytes, expected {width} x {height} x {dt.itemsize} = {expect} ({dt.name})")
        _check_size(path, (height, width))
        v = _scaled(path, np.fromfile(p, dtype=dt.newbyteorder("<")).reshape(height, width))
    else:
        _fail(path, f"unknown format {ext or '(no extension)'!r} (expected .png, .tif, .npy or .raw)")
    return _checked_2d(path, v)


def _checked_2d(path, v: np.ndarray) -> np.ndarray:
    if v.ndim != 2 or min(v.shape) < 2:
        _fail(path, f"shape {v.shape}: expected a 2D map of at least 2 x 2 samples")
    return v


def _why(e: Exception) -> str:
    return " ".join(str(e).split())[:200]   # a library's message, on one line


def _check_size(path, shape) -> None:
    """Refuse a map bigger than MAX_SIDE samples a side before reading it: the terrain grid takes
    at most MAX_CELLS + 1, and a damaged header could otherwise ask for any amount of memory."""
    if len(shape) >= 1 and max(shape, default=0) > MAX_SIDE:
        _fail(path, f"shape {tuple(shape)}: at most {MAX_SIDE} samples a side")


def _npy(p: Path, path) -> np.ndarray:
    """A .npy array, its header checked against the limits and the file's length first."""
    fmt = np.lib.format
    try:
        with open(p, "rb") as f:
            version = fmt.read_magic(f)
            header = fmt.read_array_header_1_0 if version == (1, 0) else fmt.read_array_header_2_0
            shape, _, dtype = header(f)
            data_at = f.tell()
    except (ValueError, OSError, EOFError) as e:
        _fail(path, f"not a readable .npy array ({_why(e)})")
    _check_size(path, shape)
    if dtype.hasobject:
        _fail(path, f"dtype {dtype}: expected integers or floats")
    need = math.prod(shape) * dtype.itemsize
    if p.stat().st_size - data_at < need:
        _fail(path, f"truncated: shape {shape} of {dtype} needs {need} bytes after the header")
    try:
        return np.load(p, allow_pickle=False)
    except (ValueError, OSError, EOFError) as e:
        _fail(path, f"not a readable .npy array ({_why(e)})")


def _scaled(path, a: np.ndarray) -> np.ndarray:
    if a.ndim != 2 or min(a.shape) < 2:   # before min()/max(), which an empty array has not
        _fail(path, f"shape {a.shape}: expected a 2D map of at least 2 x 2 samples")
    if a.dtype.kind == "i" and a.size and a.min() < 0:
        _fail(path, f"negative values ({a.min()}): expected 0 (low) up to the dtype's maximum (high)")
    if a.dtype.kind in "ui" and a.dtype.itemsize == 1:
        from ..notes import note

        note(f"heightmap {path}: 8-bit values: 256 height levels, steps of 1/255 of height_range")
    if a.dtype.kind in "ui":
        return a.astype(np.float64) / (255.0 if a.dtype.itemsize == 1 else 65535.0 if a.dtype.itemsize == 2
                                       else float(np.iinfo(a.dtype).max))
    if a.dtype.kind != "f":
        _fail(path, f"dtype {a.dtype}: expected integers or floats")
    a = a.astype(np.float64)
    if not np.all(np.isfinite(a)):
        _fail(path, f"{int(np.count_nonzero(~np.isfinite(a)))} values are NaN or infinite")
    if a.min() < 0 or a.max() > 1:
        _fail(path, f"float values must be within 0..1 (found {a.min():g}..{a.max():g})")
    return a


def grid_cells(shape: tuple[int, int]) -> int:
    """Cells per side of the terrain grid for a map of this many samples."""
    need = max(shape) - 1
    return int(min(MAX_CELLS, max(GRID_STEP, GRID_STEP * math.ceil(need / GRID_STEP))))


def resample(values: np.ndarray, n: int) -> np.ndarray:
    """Bilinear resampling of a (rows, cols) map (row 0 north) onto an (n, n) grid indexed [j, i]
    with j along +Y (so row 0 lands at j = n - 1)."""
    rows, cols = values.shape
    v = values[::-1]                           # row 0 (north) becomes the last j
    y = np.linspace(0.0, rows - 1, n)
    x = np.linspace(0.0, cols - 1, n)
    j0 = np.clip(np.floor(y).astype(np.int64), 0, rows - 2)
    i0 = np.clip(np.floor(x).astype(np.int64), 0, cols - 2)
    ty, tx = (y - j0)[:, None], (x - i0)[None, :]
    a, b = v[j0][:, i0], v[j0][:, i0 + 1]
    c, d = v[j0 + 1][:, i0], v[j0 + 1][:, i0 + 1]
    return (a * (1 - tx) + b * tx) * (1 - ty) + (c * (1 - tx) + d * tx) * ty


def heightmap_grid(values: np.ndarray, size_m: float, low: float, high: float) -> tuple[np.ndarray, float]:
    """(heights (N, N) float32 in metres, spacing m) of the map over size_m."""
    cells = grid_cells(values.shape)
    h = low + resample(values, cells + 1) * (high - low)
    return h.astype(np.float32), size_m / cells
