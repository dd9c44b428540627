"""Every name ``docs/api.md`` lists is documented as an API: a numpydoc docstring with its
parameters, what it returns and an example, and the examples run (those that need no
simulation; an example that would run LIGGGHTS says ``+SKIP``).

The sections are read with numpydoc's own parser (``numpydoc.docscrape``), so a docstring
that Sphinx would render without a Parameters table fails here too.
"""

from __future__ import annotations

import doctest
import importlib
import inspect
import re
from pathlib import Path

import pytest
from numpydoc.docscrape import NumpyDocString

ROOT = Path(__file__).resolve().parent.parent
API = ROOT / "docs" / "api.md"
#: methods written in docs/api.md after their class (``StudyFolder(path)``, ``.cases()``)
METHODS = {
    "slitflow.folders.StudyFolder": ("cases", "case"),
    "slitflow.folders.CaseFolder": ("parameters", "derived", "case_json", "status", "file",
                                    "dumps"),
}


def _api_names() -> list[str]:
    names = re.findall(r"`(slitflow(?:\.\w+)+)", API.read_text())
    names += [f"{cls}.{m}" for cls, ms in METHODS.items() for m in ms]
    return sorted(set(names))


def _resolve(name: str):
    parts = name.split(".")
    for k in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:k]))
        except ImportError:
            continue
        for attr in parts[k:]:
            obj = getattr(obj, attr)
        return obj
    raise ImportError(name)


def _documented(name: str) -> bool:
    obj = _resolve(name)
    return inspect.isclass(obj) or inspect.isfunction(obj) or inspect.ismethod(obj)


NAMES = [n for n in _api_names() if _documented(n)]


def test_api_md_lists_the_public_names():
    assert len(NAMES) >= 30, NAMES
    for must in ("slitflow.render.camera.Camera", "slitflow.metrics.core.ForceMetrics",
                 "slitflow.io.formats.get_writer", "slitflow.folders.Derived"):
        assert must in NAMES


def _own_parameters(obj) -> list[str]:
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return []
    return [p.name for p in sig.parameters.values()
            if p.name not in ("self", "cls") and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]


@pytest.mark.parametrize("name", NAMES)
def test_numpydoc_sections(name):
    obj = _resolve(name)
    doc = NumpyDocString(inspect.getdoc(obj) or "")
    assert doc["Summary"] and "".join(doc["Summary"]).strip(), f"{name}: no summary"
    method = name.rsplit(".", 1)[0] in METHODS
    if inspect.isclass(obj):
        fields = {p.name for p in doc["Parameters"]} | {p.name for p in doc["Attributes"]}
        assert fields, f"{name}: a class documents its Parameters or Attributes"
    else:
        documented = {n.strip() for p in doc["Parameters"] for n in p.name.split(",")}
        missing = [p for p in _own_parameters(obj) if p not in documented]
        assert not missing, f"{name}: Parameters does not list {missing}"
        ret = inspect.signature(obj).return_annotation
        if ret not in (None, "None"):
            assert doc["Returns"] or doc["Yields"], f"{name}: no Returns section"
    if not method:
        assert doc["Examples"], f"{name}: no Examples section"


@pytest.mark.parametrize("name", NAMES)
def test_examples_run(name, monkeypatch):
    obj = _resolve(name)
    monkeypatch.chdir(ROOT)  # the examples read the repository's test data and archives
    module = importlib.import_module(obj.__module__)
    finder = doctest.DocTestFinder(recurse=False)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    tests = finder.find(obj, name, module=module, globs=dict(vars(module)))
    for t in tests:
        runner.run(t)
    res = runner.summarize(verbose=False)
    assert res.failed == 0, f"{name}: {res.failed} example(s) failed"
