"""WGSL files with `#include "name.wgsl"`, and compile errors that name file and line.

An include is looked up beside the including file first, then in atoll/shaders/. Each file is
included once per module (later includes of the same file are dropped), so shared files need no
guards. The loader keeps a map from every line of the assembled source back to its file and line,
which turns wgpu's `wgsl:LINE:COL` positions into `zprepass.wgsl:12:5`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from ..errors import ShaderError

SHADER_DIR = Path(__file__).resolve().parent.parent / "shaders"
PACKAGE_DIR = SHADER_DIR.parent

_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$')
_POSITION = re.compile(r"wgsl:(\d+):(\d+)")


@dataclass
class WgslSource:
    code: str
    lines: list[tuple[Path, int]]  # assembled line i (0-based) -> (file, 1-based line)

    def where(self, line: int) -> str:
        """`file:line` for a 1-based line of the assembled source."""
        if 1 <= line <= len(self.lines):
            path, n = self.lines[line - 1]
            return f"{_short(path)}:{n}"
        return f"<assembled>:{line}"


def _short(path: Path) -> str:
    try:
        return str(path.relative_to(PACKAGE_DIR))
    except ValueError:
        return str(path)


BINDINGS_LINE = "#bindings"   # where a pass's generated binding block goes (graph/declare.py)


def load_wgsl(path: str | Path, defines: dict[str, object] | None = None,
              block: str | None = None) -> WgslSource:
    """Read a WGSL file and expand its includes. `defines` replace `{{NAME}}` tokens; `block`
    (the generated bindings of a pass) replaces the `#bindings` line."""
    out: list[str] = []
    where: list[tuple[Path, int]] = []
    seen: set[Path] = set()

    def expand(file: Path, stack: tuple[Path, ...]) -> None:
        file = file.resolve()
        if file in seen:
            return
        seen.add(file)
        try:
            text = file.read_text()
        except OSError as e:
            raise ShaderError(f"cannot read shader {_short(file)}: {e.strerror}") from None
        for n, line in enumerate(text.splitlines(), 1):
            if block is not None and line.strip() == BINDINGS_LINE:
                for k, generated in enumerate(block.splitlines(), 1):
                    out.append(generated)
                    where.append((Path(f"<bindings of {_short(file)}>"), k))
                continue
            m = _INCLUDE.match(line)
            if not m:
                out.append(line)
                where.append((file, n))
                continue
            name = m.group(1)
            candidates = [file.parent / name, SHADER_DIR / name]
            target = next((c for c in candidates if c.is_file()), None)
            if target is None:
                raise ShaderError(f'{_short(file)}:{n}: #include "{name}" not found')
            if target.resolve() in stack:
                raise ShaderError(f'{_short(file)}:{n}: #include "{name}" includes itself')
            expand(target, stack + (file,))

    expand(Path(path), ())
    code = "\n".join(out) + "\n"
    for key, value in (defines or {}).items():
        code = code.replace("{{" + key + "}}", str(value))
    return WgslSource(code, where)


def compile_wgsl(device, path: str | Path, *, label: str, defines: dict | None = None):
    """Create a shader module; a compile error becomes one ShaderError naming pass, file and line."""
    return compile_source(device, load_wgsl(path, defines), label=label)


def compile_source(device, src: WgslSource, *, label: str):
    """compile_wgsl for an already assembled source."""
    try:
        return device.create_shader_module(label=label, code=src.code)
    except Exception as e:  # wgpu raises GPUValidationError with `wgsl:LINE:COL` positions
        raise ShaderError(f"pass {label}: {describe_wgsl_error(str(e), src)}") from None


def describe_wgsl_error(message: str, src: WgslSource) -> str:
    """Reduce wgpu's multi-line report to `file:line:col: what`."""
    lines = [l.strip() for l in message.splitlines() if l.strip()]
    what = next((l for l in lines if "error" in l.lower() and "Validation Error" not in l), lines[-1] if lines else message)
    what = re.sub(r"^Shader '[^']*' (parsing |validation )?error: ", "", what)
    m = _POSITION.search(message)
    if m:
        return f"{src.where(int(m.group(1)))}:{m.group(2)}: {what}"
    return what


def wgsl_files(path: str | Path) -> set[Path]:
    """Every file a WGSL file pulls in (itself and its includes): what a hot reload watches."""
    try:
        return {f for f, _ in load_wgsl(path).lines} | {Path(path).resolve()}
    except ShaderError:
        return {Path(path).resolve()}
