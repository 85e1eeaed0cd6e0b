"""Imports run one way (#18 item 5): cli -> api -> frame -> passes -> graph / draw -> gpu / scene.

Every module under src/atoll is read with ast (nothing is executed) and each of its imports,
at module level or inside a function, is checked against the layer it comes from:
- a layer imports only layers below it; the two halves of one layer (graph and draw; gpu and
  scene) import neither each other;
- the viewer, the frame report, sequences, the benchmarks and the soak sit beside the CLI: they
  may import api and below, and only the CLI imports them;
- a pass never imports another pass (what two passes share lives in scene/, draw/ or shaders/).
"""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parent.parent / "src" / "atoll"

# top-level module or package of atoll -> its layer (higher imports lower)
LAYER = {
    "errors": 0, "memory": 0,                    # leaves: no atoll imports of their own
    "images": 1,                                 # PNG writing (atomic, through io_safety)
    "notes": 0, "progress": 0,                   # `atoll: note:` warnings; the first frame's status line
    "io_safety": 0.5,                            # bounded reads, atomic writes, signals (uses errors)
    "gpu": 1, "scene": 1,                        # the device layer; the scene's CPU data
    "graph": 2, "draw": 2,                       # the frame graph; the scene's drawables
    "passes": 3,
    "frame": 4,
    "api": 5,
    "cli": 6, "cli_help": 5.5, "viewer": 6, "report": 6, "sequence": 6, "bench": 6, "soak": 6, "gallery": 6,
    "__main__": 7, "": 7,                        # python -m atoll; the package's own __init__
}
BESIDE_CLI = {"viewer", "report", "sequence", "bench", "soak", "gallery"}


def module_name(path: Path) -> tuple[str, str]:
    """(module, package the module's relative imports start from)."""
    parts = ("atoll",) + path.relative_to(SRC).with_suffix("").parts
    if parts[-1] == "__init__":
        parts = parts[:-1]
        return ".".join(parts), ".".join(parts)
    return ".".join(parts), ".".join(parts[:-1])


def imports(path: Path) -> list[tuple[int, str]]:
    """(line, imported atoll module) for every import in the file, relative ones resolved;
    `from X import name` counts X and X.name (name may be a submodule)."""
    _, package = module_name(path)
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            out += [(node.lineno, target)] + [(node.lineno, f"{target}.{a.name}") for a in node.names]
    # (the package itself, as in `from . import viewer`, is no layer: its names are counted)
    return [(line, t) for line, t in out if t.startswith("atoll.")]


def top(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def violations() -> list[str]:
    found = []
    for path in sorted(SRC.rglob("*.py")):
        module, _ = module_name(path)
        me = top(module)
        assert me in LAYER, f"{module}: place the new top-level module {me!r} in tests/test_imports.py LAYER"
        for line, target in imports(path):
            them = top(target)
            where = f"{path.relative_to(SRC.parent)}:{line}: {module} imports {target}"
            if them == me:
                if me == "passes":
                    mine, theirs = module.split(".")[2:3], target.split(".")[2:3]
                    if theirs and mine != theirs:
                        found.append(f"{where}: a pass never imports another pass")
                continue
            if them not in LAYER:
                continue   # a name imported from the package itself (atoll.__version__)
            if LAYER[them] < LAYER[me] or (me == "cli" and them in BESIDE_CLI):   # (the CLI's commands)
                continue
            found.append(f"{where}: {me} (layer {LAYER[me]}) may not import {them} (layer {LAYER[them]})")
    return found


def test_imports_run_one_way():
    found = violations()
    assert not found, "imports against the direction cli -> api -> frame -> passes -> graph / draw -> gpu / scene:\n" \
                      + "\n".join(found)


def test_the_check_sees_relative_and_function_level_imports():
    """The walker resolves `from ...graph import X` and finds imports inside functions."""
    found = dict((t, line) for line, t in imports(SRC / "scene" / "scene_file.py"))
    assert "atoll.scene.spec" in found          # from . import spec
    assert "atoll.scene.sun" in found           # inside _time()
    assert not any(top(t) in ("gpu", "graph", "frame", "draw", "passes") for t in found)
    passes = dict((t, line) for line, t in imports(SRC / "passes" / "zprepass" / "zprepass.py"))
    assert "atoll.graph" in passes and "atoll.draw" in passes
