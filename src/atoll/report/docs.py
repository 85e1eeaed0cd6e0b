"""What the frame report says about each technique: the first paragraph under `## <pass name>` in
the repository's docs/*.md (the technique pages), and the pass's own WGSL files.

docs/ is found beside the package's source tree (<repo>/docs, i.e. Path(atoll.__file__).parents[2]
/ "docs"), else in an installed wheel's data files (<prefix>/share/atoll/docs, pyproject's
data-files), or where ATOLL_DOCS points; with none, the report falls back to each pass's one-line
`purpose`.
"""

from __future__ import annotations

import html
import os
import re
import shutil
import sys
from pathlib import Path


def docs_dir() -> Path | None:
    env = os.environ.get("ATOLL_DOCS")
    if env:
        return Path(env) if Path(env).is_dir() else None
    import atoll

    for d in (Path(atoll.__file__).resolve().parents[2] / "docs",     # a checkout (src layout)
              Path(sys.prefix) / "share" / "atoll" / "docs"):          # a wheel's data-files
        if d.is_dir() and any(d.glob("*.md")):
            return d
    return None


def summaries(folder: Path | None = None) -> dict[str, tuple[str, Path]]:
    """{pass name: (its first paragraph, the page)} from every docs/*.md: a section is a heading
    exactly `## name`, and its summary the first paragraph after it (up to a blank line)."""
    folder = docs_dir() if folder is None else folder
    out: dict[str, tuple[str, Path]] = {}
    if folder is None or not folder.is_dir():
        return out
    for page in sorted(folder.glob("*.md")):
        try:
            lines = page.read_text(encoding="utf-8").splitlines()
        except (OSError, UnicodeDecodeError):
            continue
        for i, line in enumerate(lines):
            m = re.fullmatch(r"##\s+([A-Za-z0-9_]+)\s*", line)
            if not m or m.group(1) in out:
                continue
            para, j = [], i + 1
            while j < len(lines) and not lines[j].strip():
                j += 1
            while j < len(lines) and lines[j].strip() and not lines[j].startswith("#"):
                para.append(lines[j].strip())
                j += 1
            if para:
                out[m.group(1)] = (" ".join(para), page)
    return out


def markdown_inline(text: str) -> str:
    """The little inline markdown a summary holds as HTML: `code`, **bold**, *em*, [text](url)."""
    s = html.escape(text, quote=True)
    s = re.sub(r"`([^`]+)`", r"<code>\1</code>", s)
    s = re.sub(r"\*\*([^*]+)\*\*", r"<b>\1</b>", s)
    s = re.sub(r"(?<![*\w])\*([^*]+)\*(?!\w)", r"<i>\1</i>", s)
    s = re.sub(r"\[([^\]]+)\]\(([^)\s]+)\)", r'<a href="\2">\1</a>', s)
    return s


def wgsl_files(pass_obj) -> list[Path]:
    """The .wgsl files in the folder of the pass's module (passes/<name>/)."""
    mod = sys.modules.get(type(pass_obj).__module__)
    f = getattr(mod, "__file__", None)
    if not f:
        return []
    return sorted(Path(f).parent.glob("*.wgsl"))


def copy_wgsl(passes, out: Path) -> dict[str, list[str]]:
    """Copy each pass's WGSL into DIR/report/wgsl/<pass>/ (the report stays self-contained and
    opens offline) -> {pass name: relative paths}."""
    links: dict[str, list[str]] = {}
    for p in passes:
        name = getattr(p, "name", None)
        files = wgsl_files(p)
        if not name or not files:
            continue
        dest = out / "report" / "wgsl" / name
        dest.mkdir(parents=True, exist_ok=True)
        links[name] = []
        for f in files:
            shutil.copyfile(f, dest / f.name)
            links[name].append(f"report/wgsl/{name}/{f.name}")
    return links
