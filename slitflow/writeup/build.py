"""Render the write-ups from their templates and the archives, write them, or check them.

A write-up is ``docs/writeup/<name>.md.j2`` (it may include partials from the same folder),
rendered with the archives of ``docs/reproduction`` (``sources.Archives`` as ``A``, and each
folder by its name), the filters of ``filters`` and the tables of ``tables``, into
``docs/<name>.md``. Undefined names are errors (``StrictUndefined``), so a template that asks
for a value the archives lack fails instead of printing a blank.
"""

from __future__ import annotations

import difflib
from pathlib import Path

import jinja2

from slitflow.atomic import atomic_write_text
from slitflow.writeup import filters, tables
from slitflow.writeup.sources import Archives

#: the rendered write-ups, by template name under docs/writeup
WRITEUPS = ("reproduction", "design", "performance")


def repository_root() -> Path:
    return Path(__file__).resolve().parent.parent.parent


def environment(template_dir: Path) -> jinja2.Environment:
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(template_dir)),
                             undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                             autoescape=False)
    env.filters.update(filters.FILTERS)
    env.globals.update(filters.GLOBALS)
    env.globals["tables"] = tables
    return env


def render_all(root: Path | None = None, archives: Path | None = None) -> dict[Path, str]:
    """Every write-up's text by the file it belongs in.

    Parameters
    ----------
    root : Path, optional
        The repository (default: this checkout): templates in ``root/docs/writeup``, output
        paths ``root/docs/<name>.md``.
    archives : Path, optional
        The folder of archives and report folders (default ``root/docs/reproduction``).
    """
    root = Path(root or repository_root())
    source = Archives(Path(archives or root / "docs" / "reproduction"))
    env = environment(root / "docs" / "writeup")
    context = {"A": source}
    out = {}
    for name in WRITEUPS:
        text = env.get_template(f"{name}.md.j2").render(**context)
        out[root / "docs" / f"{name}.md"] = text
    return out


def write_all(root: Path | None = None) -> list[Path]:
    """Render and write every write-up atomically; returns the files that changed."""
    changed = []
    for path, text in render_all(root).items():
        if not path.is_file() or path.read_text() != text:
            atomic_write_text(path, text)
            changed.append(path)
    return changed


def check(root: Path | None = None, archives: Path | None = None) -> list[str]:
    """The differences between the committed write-ups and what the archives give, as a
    unified diff per stale file (empty when every write-up is current)."""
    diffs = []
    for path, text in render_all(root, archives).items():
        have = path.read_text() if path.is_file() else ""
        if have != text:
            diffs.append("".join(difflib.unified_diff(
                have.splitlines(True), text.splitlines(True),
                fromfile=f"{path} (committed)", tofile=f"{path} (from the archives)", n=1)))
    return diffs
