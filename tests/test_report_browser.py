"""report.html of a real report in a real browser (headless Chromium through Playwright): the
pictures load, the tables render with their numbers right-aligned, the page is not blank.

Chromium is Debian's (`/usr/bin/chromium`, in the Makefile's TEST_DEB_PKGS); Playwright never
downloads a browser here. ``--no-sandbox`` because the CI runs the tests as root.
"""

from __future__ import annotations

import io
import re
from pathlib import Path

import numpy as np
import pytest

from tests.test_report_tables import markdown_tables

CHROMIUM = Path("/usr/bin/chromium")
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]


@pytest.fixture(scope="module")
def chromium():
    if not CHROMIUM.is_file():
        pytest.skip(f"{CHROMIUM} is not installed (`make test-debs`)")
    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=ARGS, headless=True)
        try:
            yield browser
        finally:
            browser.close()


def test_report_html_loads_its_pictures_and_renders_its_tables(chromium, paper_report):
    from PIL import Image

    md = (paper_report / "report.md").read_text()
    page = chromium.new_page(viewport={"width": 1280, "height": 1000})
    failed = []
    page.on("requestfailed", lambda r: failed.append(r.url))
    page.goto((paper_report / "report.html").as_uri(), wait_until="load")

    imgs = page.eval_on_selector_all(
        "img", "els => els.map(e => [e.getAttribute('src'), e.complete, e.naturalWidth])")
    assert len(imgs) == len(re.findall(r"!\[[^\]]*\]\(", md)) > 0
    assert [src for src, complete, width in imgs if not (complete and width > 0)] == []
    assert failed == []

    rows = page.eval_on_selector_all(
        "table", "els => els.map(t => t.querySelectorAll('tbody tr').length)")
    assert len(rows) == len(markdown_tables(md)) and min(rows) >= 1
    align = page.evaluate("""() => {
        const t = document.querySelector('table');
        const k = [...t.querySelectorAll('th')].findIndex(h => h.textContent === 'F_max^N [kN]');
        const td = t.querySelector('tbody tr').children;
        return [k, getComputedStyle(td[0]).textAlign, getComputedStyle(td[k]).textAlign];
    }""")
    assert align[0] > 0 and align[1:] == ["left", "right"]

    shot = np.asarray(Image.open(io.BytesIO(page.screenshot(full_page=True))).convert("RGB"),
                      float)
    assert shot.shape[0] > 2000                      # tables and figures make a long page
    assert (shot.sum(axis=2) < 600).mean() > 0.01    # ink: not a white page
    assert len(np.unique(shot[::4, ::4].reshape(-1, 3), axis=0)) > 50   # figures' colours
    page.close()
