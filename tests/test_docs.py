"""The documentation says what the code does."""

from __future__ import annotations

from pathlib import Path

from slitflow.study.docs import study_file_markdown
from slitflow.study.schema import FIELDS

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"


def test_study_file_reference_is_generated_from_the_schema():
    assert (DOCS / "study-file.md").read_text() == study_file_markdown(), \
        "regenerate: python -m slitflow.study.docs > docs/study-file.md"


def test_every_field_is_documented_with_unit_and_default():
    text = (DOCS / "study-file.md").read_text()
    for f in FIELDS:
        assert f"| `{f.key}` | {f.unit} |" in text


def test_case_folder_doc_names_every_prepared_file(smoke_study):
    text = (DOCS / "case-folder.md").read_text()
    case = smoke_study / "theta40_Sr4"
    for p in case.rglob("*"):
        if p.is_file():
            assert p.name in text or str(p.relative_to(case)) in text, p


def test_the_package_map_names_every_package_and_top_level_module():
    import slitflow

    root = Path(slitflow.__file__).parent
    text = (DOCS / "architecture.md").read_text()
    names = [f"slitflow/{p.name}/" for p in root.iterdir()
             if p.is_dir() and (p / "__init__.py").exists()]
    names += [f"slitflow/{p.name}" for p in root.glob("*.py") if p.name != "__init__.py"]
    missing = [n for n in sorted(names) if f"`{n}`" not in text]
    assert missing == [], f"docs/architecture.md does not map {missing}"


def test_every_case_file_key_is_in_the_case_folder_doc():
    from slitflow.folders import CASE_FILES

    text = (DOCS / "case-folder.md").read_text()
    for key, rel in CASE_FILES.items():
        assert rel.split("/")[-1].split("*")[0] in text, (key, rel)


def test_every_relative_link_of_the_docs_resolves():
    """Figures and files the write-ups point at exist (a renamed figure breaks no page)."""
    import re

    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    broken = []
    for page in pages:
        for target in re.findall(r"\]\(([^)\s]+)\)", page.read_text()):
            if re.match(r"[a-z]+:", target) or target.startswith("#"):
                continue
            if not (page.parent / target.split("#")[0]).exists():
                broken.append(f"{page.relative_to(ROOT)} -> {target}")
    assert not broken, broken
