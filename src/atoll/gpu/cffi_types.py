"""Resolve wgpu-native's C type names once, without cffi's C parser.

wgpu-py builds every descriptor with `ffi.new("WGPUSomething *")` (or `"WGPUSomething[]"`). cffi
turns each new spelling into a type by running pycparser over a small source that first
re-declares every typedef of webgpu.h (432 of them): about 26 ms of CPU per name, and the first
frame of a process asks for about 80 names, so every `atoll` process paid ~2 s before it drew
anything (a quarter of a small render; most of the test suite's subprocess time).

The header is already parsed when wgpu loads, so the types exist: `prime()` puts the pointer and
array form of every typedef into cffi's per-spelling cache, made from those declarations exactly
as the parser would make them (a test compares them with parsed ones). It touches cffi internals
(`_parser._declarations`, `_parsed_types`, `_get_cached_btype`), so any surprise in them (another
cffi version) leaves the cache alone and wgpu parses as before: slower, never different.
"""

from __future__ import annotations

_done = False


def spellings(ffi) -> list[tuple[str, object]]:
    """(spelling, cffi model type) for the pointer and array form of every non-function typedef."""
    from cffi import model

    out = []
    for key, (tp, _quals) in list(ffi._parser._declarations.items()):
        if key.startswith("typedef ") and not isinstance(tp, model.RawFunctionType):
            name = key[len("typedef "):]
            out.append((name + " *", model.PointerType(tp)))
            out.append((name + "[]", model.ArrayType(tp, None)))
    return out


def prime() -> int:
    """Fill cffi's type cache for wgpu-native's names (once per process); how many were added."""
    global _done
    if _done:
        return 0
    _done = True
    try:
        from wgpu.backends.wgpu_native._ffi import ffi

        cache = ffi._parsed_types
        added = 0
        with ffi._lock:
            for spelled, tp in spellings(ffi):
                if spelled not in cache:
                    cache[spelled] = (ffi._get_cached_btype(tp), False)
                    added += 1
        return added
    except Exception:   # an unexpected cffi or wgpu layout: leave the parser to do it
        return 0
