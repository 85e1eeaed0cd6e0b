"""Scene files (TOML) -> SceneSpec (scene/spec.py), checked key by key.

tomllib gives no line numbers for values, so `locate` scans the text for where each key is
written (tables, arrays of tables, dotted and inline keys) and every error is one line:
`FILE:LINE: KEY: what was expected`. Paths in the file (heightmaps, glTF models) are relative
to the file's folder. The shipped default island is `island.toml` in atoll/scenes.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

from ..errors import UsageError
from . import spec as S
from .clutter import MAX_CLUTTER
from .heightmap import MAX_SIDE

ISLAND = Path(__file__).resolve().parent.parent / "scenes" / "island.toml"

# ---------------------------------------------------------------- where each key is written

_BARE = r'(?:[A-Za-z0-9_-]+|"[^"\n]*"|\'[^\'\n]*\')'
_DOTTED = rf"{_BARE}(?:\s*\.\s*{_BARE})*"
_ARRAY_HEADER = re.compile(rf"^\s*\[\[\s*({_DOTTED})\s*\]\]")
_TABLE_HEADER = re.compile(rf"^\s*\[\s*({_DOTTED})\s*\]")
_KEY = re.compile(rf"^\s*({_DOTTED})\s*=")
_INLINE_KEY = re.compile(rf"[{{,]\s*({_DOTTED})\s*=")


def _parts(dotted: str) -> tuple[str, ...]:
    return tuple(p.strip().strip("\"'") for p in re.findall(_BARE, dotted))


def locate(text: str) -> dict[tuple, int]:
    """{key path: 1-based line} for every table header and key in TOML text; an array of
    tables' entries get their index in the path: ("objects", 2, "kind")."""
    lines: dict[tuple, int] = {}
    counts: dict[tuple, int] = {}
    table: tuple = ()
    for no, line in enumerate(text.splitlines(), 1):
        if m := _ARRAY_HEADER.match(line):
            path = _parts(m.group(1))
            counts[path] = counts.get(path, -1) + 1
            table = path + (counts[path],)
            lines.setdefault(path, no)
            lines[table] = no
        elif m := _TABLE_HEADER.match(line):
            path = _parts(m.group(1))
            # a sub-table of an array of tables belongs to its latest entry
            table = next(((path[:k] + (counts[path[:k]],) + path[k:]) for k in range(len(path), 0, -1)
                          if path[:k] in counts), path)
            lines[table] = no
        elif m := _KEY.match(line):
            key = table + _parts(m.group(1))
            lines.setdefault(key, no)
            for sub in _INLINE_KEY.finditer(line[m.end():]):   # key = { a = 1, b = 2 }
                lines.setdefault(key + _parts(sub.group(1)), no)
    return lines


# ---------------------------------------------------------------- checking values


class _Bad(Exception):
    """A value that is not what the key expects (the message says what is)."""


def _type(v) -> str:
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
            list: "an array", dict: "a table"}.get(type(v), type(v).__name__)


def finite_number(v) -> bool:
    """An int or float TOML value that is a finite float (TOML integers have no size limit, and
    math.isfinite raises OverflowError on one beyond a float's range)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return False
    return abs(v) < 1e300 if isinstance(v, int) else math.isfinite(v)


def _number(v, lo=-math.inf, hi=math.inf, what="a number"):
    if not finite_number(v):
        raise _Bad(f"expected {what}, got {_type(v)} {v!r}")
    if not lo <= v <= hi:
        raise _Bad(f"expected {what}, got {v!r}")
    return float(v)


def _int(lo, hi, what):
    def check(v):
        if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
            raise _Bad(f"expected {what}, got {_type(v)} {v!r}")
        return v
    return check


def _float(lo=-math.inf, hi=math.inf, what="a number"):
    return lambda v: _number(v, lo, hi, what)


def _bool(v):
    if not isinstance(v, bool):
        raise _Bad(f"expected true or false, got {_type(v)} {v!r}")
    return v


def _str(what="a string", choices=None):
    def check(v):
        if not isinstance(v, str) or (choices and v not in choices):
            raise _Bad(f"expected {what}, got {_type(v)} {v!r}")
        return v
    return check


def _vec(n, what=None, lo=-1e7, hi=1e7, allow=()):
    what = what or f"an array of {n} numbers"

    def check(v):
        if isinstance(v, list) and len(v) in (n,) + allow:
            try:
                return tuple(_number(x, lo, hi) for x in v)
            except _Bad:
                pass
        raise _Bad(f"expected {what}, got {_type(v)} {v!r}")
    return check


def _vec3_or_number(what, spread):
    """[x, y, z], or one number that `spread` turns into three (a uniform scale, a yaw)."""
    vec = _vec(3, what)

    def check(v):
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            return spread(_number(v, what=what))
        return vec(v)
    return check


def _time(v):
    from .sun import parse_time

    if not isinstance(v, str):
        raise _Bad(f"expected a time \"HH:MM\", got {_type(v)} {v!r}")
    try:
        parse_time(v)
    except UsageError:
        raise _Bad(f"expected a time \"HH:MM\" (hours 0-24, minutes 0-59), got {v!r}") from None
    return v


def _quality(v):
    # the preset's name is checked against frame/presets.py by api.py (the scene layer does not
    # import the frame): Settings.from_scene
    return _str("a quality preset name")(v)


POSITIVE = _float(1e-6, 1e7, "a positive number")
COLOUR = _vec(3, "an RGB array of 3 numbers 0..", lo=0.0, hi=1e4)

SCHEMA = {
    "quality": _quality,
    "camera": _str("a camera preset name"),
    "exposure": _float(1e-6, 1e4, "a positive number"),
    "sea_level": _float(-1e4, 1e4, "a height in metres"),
    "island_objects": _bool,
    "island_lights": _bool,
    "clutter": _int(0, MAX_CLUTTER, f"a number of boulders 0..{MAX_CLUTTER} (the report's scale: 2000)"),
    "terrain": {
        "seed": _int(0, 2**32 - 1, "a whole number 0..4294967295"),
        "size_m": POSITIVE,
        "heightmap": _str("a file name (.png, .tif, .npy or .raw)"),
        "channel": _str("luminance, r, g, b or a", ("luminance", "r", "g", "b", "a")),
        "height_range": _vec(2, "[low, high] in metres"),
        "raw_width": _int(2, MAX_SIDE, f"a width in samples (2..{MAX_SIDE})"),
        "raw_height": _int(2, MAX_SIDE, f"a height in samples (2..{MAX_SIDE})"),
        "raw_dtype": _str("one of uint8, uint16, float32", ("uint8", "uint16", "float32")),
    },
    "sun": {"time": _time, "latitude": _float(-90, 90, "degrees within -90..90"),
            "day": _int(1, 366, "a day of the year 1..366")},
    "vegetation": {s: _float(0, 10, "a density multiplier 0..10") for s in S.SPECIES},
    "weather": {
        "fog": _float(0, 1, "a fog density per metre 0..1"),
        "fog_height": _float(0, 1e5, "metres per e-fold of fog density (>= 0)"),
        "clouds": _float(0, 1, "a cloud opacity 0..1"),
        "wind": _vec(2, "a wind direction [x, y]"),
        "wind_strength": _float(0, 100, "a wind strength >= 0"),
        "waves": _float(0, 10, "a wave height in metres 0..10"),
        "snow": _float(0, 10, "a snow amount 0..10"),
        "frozen_sea": _bool,
    },
    "objects": [{
        "kind": _str(f"a built-in kind ({', '.join(S.OBJECT_KINDS)})", S.OBJECT_KINDS),
        "gltf": _str("a .gltf or .glb file name"),
        "position": _vec(3, "[x, y] (on the ground) or [x, y, z] in metres", allow=(2,)),
        "rotation": _vec3_or_number("degrees about Z, or [x, y, z] degrees", lambda a: (0.0, 0.0, a)),
        "scale": _vec3_or_number("a scale, or [x, y, z] scales", lambda k: (k, k, k)),
        "tint": COLOUR,
        "fit": _float(1e-4, 1e5, "a size in metres (the model's largest side)"),
    }],
    "lights": [{
        "position": _vec(3, "[x, y, z] in metres"),
        "color": COLOUR,
        "intensity": _float(0, 1e6, "an intensity >= 0"),
        "radius": POSITIVE,
        "name": _str(),
    }],
    "cameras": {"*": {"eye": _vec(3, "[x, y, z] in metres"), "look_at": _vec(3, "[x, y, z] in metres")}},
    "passes": {"*": {"*": _float()}},
}

# weather keys -> (pass, parameter) or a Settings field; [sun] keys -> Settings fields
WEATHER_PARAMS = {"fog": ("fog", "density"), "fog_height": ("fog", "falloff_height"),
                  "clouds": ("low_clouds", "opacity"), "wind_strength": ("vegetation", "wind_strength"),
                  "waves": ("ocean_waves", "height")}
SUN_SETTINGS = {"time": "time", "latitude": "latitude", "day": "day_of_year"}


def _shown(key: str) -> str:
    """A key as written in TOML: bare, or quoted with escapes (a key may hold a newline)."""
    import json

    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else json.dumps(key)


@dataclass
class _Reader:
    path: Path
    lines: dict
    assets: Path | None = None     # a folder resources may also come from (--assets)

    def where(self, key: tuple) -> str:
        """"FILE:LINE: key" of a key path, as errors name it."""
        line = next((self.lines[key[:k]] for k in range(len(key), 0, -1) if key[:k] in self.lines), 1)
        shown = "".join(f"[{p}]" if isinstance(p, int) else (f".{_shown(p)}" if i else _shown(p))
                        for i, p in enumerate(key))
        return f"{self.path}:{line}: {shown}"

    def fail(self, key: tuple, why: str):
        raise UsageError(f"{self.where(key)}: {why}")

    def check(self, value, schema, key: tuple = ()):
        """The value with every leaf converted; unknown keys and wrong types fail."""
        if callable(schema):
            try:
                return schema(value)
            except _Bad as e:
                self.fail(key, str(e))
        if isinstance(schema, list):
            if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
                self.fail(key, f"expected an array of tables ([[{key[-1]}]]), got {_type(value)}")
            return [self.check(v, schema[0], key + (i,)) for i, v in enumerate(value)]
        if not isinstance(value, dict):
            self.fail(key, f"expected a table, got {_type(value)} {value!r}")
        out = {}
        for k, v in value.items():
            sub = schema.get(k, schema.get("*"))
            if sub is None:
                self.fail(key + (k,), f"unknown key (expected one of: {', '.join(schema)})")
            out[k] = self.check(v, sub, key + (k,))
        return out

    def file(self, name: str, key: tuple) -> str:
        try:
            p = Path(name).expanduser()
            p = p if p.is_absolute() else self.path.parent / p
            found = p.is_file()
        except (OSError, RuntimeError) as e:   # a name too long, ~user of no such user
            self.fail(key, f"cannot use file name {name!r} ({getattr(e, 'strerror', None) or e})")
        from ..io_safety import inside, kind_of

        if not found and p.exists():   # a FIFO or a device: refused, never opened
            self.fail(key, f"{str(p)!r} is {kind_of(p.stat().st_mode)}, expected a regular file")
        if not found:
            self.fail(key, f"no such file {str(p)!r}")

        roots = [self.path.parent] + ([self.assets] if self.assets is not None else [])
        if not inside(p, roots):   # symlinks resolved: a scene file reads only its own folder's files
            where = f"the scene file's folder {str(self.path.parent.resolve())!r}" + \
                (f" or the assets folder {str(Path(self.assets).resolve())!r}" if self.assets is not None else "")
            self.fail(key, f"{name!r} lies outside {where} (give --assets DIR to allow a folder elsewhere)")
        return str(p.resolve())


MAX_SCENE_BYTES = 16 << 20


def load(path: str | Path, assets: str | Path | None = None) -> S.SceneSpec:
    """Read and check a scene file; any problem is one UsageError line naming file and line.
    Its heightmap and glTF files must lie in its folder (symlinks resolved), or in `assets`."""
    from ..io_safety import read_regular

    p = Path(path)
    data = read_regular(p, f"--scene {path}", MAX_SCENE_BYTES)   # a regular file, read once, bounded
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise UsageError(f"--scene {path}: cannot read it ({e})") from None
    if assets is not None and not Path(assets).is_dir():
        raise UsageError(f"--assets {assets}: not a directory")
    return parse(text, p, assets)


def parse(text: str, path: Path, assets: str | Path | None = None) -> S.SceneSpec:
    try:
        data = tomllib.loads(text)
    except (tomllib.TOMLDecodeError, ValueError) as e:   # ValueError: an integer over Python's 4300 digits
        raise UsageError(f"{path}: invalid TOML: {e}") from None
    r = _Reader(path, locate(text), Path(assets) if assets is not None else None)
    d = r.check(data, SCHEMA)

    t = d.get("terrain", {})
    if "heightmap" in t:
        t["heightmap"] = r.file(t["heightmap"], ("terrain", "heightmap"))
        st = Path(t["heightmap"]).stat()
        t["stamp"] = (st.st_mtime_ns, st.st_size)
    elif any(k in t for k in ("height_range", "raw_width", "raw_height", "raw_dtype", "channel")):
        r.fail(("terrain", next(k for k in t if k.startswith(("height_", "raw_", "channel")))), "only with a heightmap")
    if "height_range" in t and not t["height_range"][0] < t["height_range"][1]:
        r.fail(("terrain", "height_range"), f"expected [low, high] with low < high, got {list(t['height_range'])}")
    terrain = S.TerrainSpec(**t)
    if terrain.heightmap is None and terrain.size_m != S.TerrainSpec.size_m:
        _procedural_size(r, terrain.size_m)
    if terrain.heightmap:   # read it now so a bad map fails with the scene file's line
        from .heightmap import read_values

        try:
            read_values(terrain.heightmap, terrain.raw_width, terrain.raw_height, terrain.raw_dtype, terrain.channel)
        except UsageError as e:
            r.fail(("terrain", "heightmap"), str(e))

    objects = []
    for i, o in enumerate(d.get("objects", [])):
        if ("kind" in o) == ("gltf" in o):
            r.fail(("objects", i), "needs exactly one of kind = \"...\" or gltf = \"...\"")
        if "position" not in o:
            r.fail(("objects", i), "needs a position = [x, y] (on the ground) or [x, y, z]")
        if "gltf" in o:
            o["gltf"] = r.file(o["gltf"], ("objects", i, "gltf"))
            from .gltf import load_gltf

            try:
                model = load_gltf(o["gltf"])
            except UsageError as e:
                r.fail(("objects", i, "gltf"), str(e))
            if "fit" in o:   # scale the model so its largest side is `fit` metres (times any scale)
                from .gltf_ext import model_extent

                extent = model_extent(model)
                if not extent > 0:
                    r.fail(("objects", i, "fit"), "the model has no extent to fit")
                k = o.pop("fit") / extent
                o["scale"] = tuple(float(v) * k for v in o.get("scale", (1.0, 1.0, 1.0)))
        elif "fit" in o:
            r.fail(("objects", i, "fit"), "only with gltf = \"...\" (a built-in kind has its own size)")
        objects.append(S.ObjectSpec(**o))
    lights = []
    for i, li in enumerate(d.get("lights", [])):
        if "position" not in li:
            r.fail(("lights", i), "needs a position = [x, y, z]")
        lights.append(S.LightSpec(**li))
    cameras = []
    for name, c in d.get("cameras", {}).items():
        if set(c) != {"eye", "look_at"}:
            r.fail(("cameras", name), "needs both eye = [x, y, z] and look_at = [x, y, z]")
        if math.dist(c["eye"], c["look_at"]) < 1e-6:
            r.fail(("cameras", name, "look_at"), "must differ from eye")
        cameras.append((name, c["eye"], c["look_at"]))

    from .scene import PRESET_ABOUT

    names = list(PRESET_ABOUT) + [c[0] for c in cameras]
    if d.get("camera", "overview") not in names:
        r.fail(("camera",), f"expected a camera preset ({', '.join(names)}), got {d['camera']!r}")
    settings = {SUN_SETTINGS[k]: v for k, v in d.get("sun", {}).items()}
    settings.update({k: d[k] for k in ("camera", "quality", "exposure", "clutter") if k in d})
    if "seed" in t:
        settings["seed"] = t["seed"]
    w = d.get("weather", {})
    settings.update({k: w[k] for k in ("snow", "frozen_sea") if k in w})
    params: dict[str, dict] = {}
    for k, (pass_name, param) in WEATHER_PARAMS.items():
        if k in w:
            params.setdefault(pass_name, {})[param] = w[k]
    if "wind" in w:
        params.setdefault("vegetation", {}).update(wind_x=w["wind"][0], wind_y=w["wind"][1])
    places = [(("quality",), r.where(("quality",)))] if "quality" in d else []
    for pass_name, values in d.get("passes", {}).items():   # checked against the passes by api.py
        places += [(("passes", pass_name, key), r.where(("passes", pass_name, key))) for key in values]
        params.setdefault(pass_name, {}).update(values)

    veg = {s: 1.0 for s in S.SPECIES} | d.get("vegetation", {})
    n_lights = len(lights) + (1 if d.get("island_lights", True) else 0)
    from .lights import MAX_POINT_LIGHTS

    if n_lights > MAX_POINT_LIGHTS:
        r.fail(("lights",), f"at most {MAX_POINT_LIGHTS} point lights (the island's lamp counts unless "
                            "island_lights = false), got {n_lights}")
    return S.SceneSpec(
        path=str(path), terrain=terrain, sea_level=d.get("sea_level", 0.0),
        vegetation=tuple(veg.items()), island_objects=d.get("island_objects", True), objects=tuple(objects),
        island_lights=d.get("island_lights", True), lights=tuple(lights), cameras=tuple(cameras),
        settings=tuple(settings.items()),
        params=tuple((k, tuple(v.items())) for k, v in params.items()), places=tuple(places))


def _procedural_size(r: _Reader, size_m: float) -> None:
    from .terrain import BASE_PATCH

    step = BASE_PATCH * 4
    if not (size_m.is_integer() and int(size_m) % step == 0 and step <= size_m <= 1024):
        r.fail(("terrain", "size_m"), f"a procedural island's size must be {step}, {2 * step}, ... up to 1024 "
                                      f"metres (1 m grid), got {size_m:g}")
