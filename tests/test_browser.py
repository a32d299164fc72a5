"""The shipped example report in a real browser: Playwright drives the system's Chromium
(Debian's ``chromium`` package; no browser is downloaded).  The page must load without a
console error, every link of its table of contents must land on a heading, every image
must decode, and every link to a data file must name a file next to the report."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from support import REPO

EXAMPLE = REPO / "reports" / "example" / "report.html"


def _chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path:
            return path
    return None


pytestmark = pytest.mark.skipif(
    _chromium() is None,
    reason="no Chromium on PATH (Debian: apt-get install chromium); .ci/run installs it")


@pytest.fixture(scope="module")
def page():
    sync_api = pytest.importorskip("playwright.sync_api",
                                   reason="playwright is in the [test] extra")
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=_chromium(),
                                    args=["--no-sandbox", "--disable-gpu"])
        pg = browser.new_page(viewport={"width": 1300, "height": 1000})
        pg.errors = []
        pg.on("console", lambda m: pg.errors.append(m.text) if m.type == "error" else None)
        pg.on("pageerror", lambda e: pg.errors.append(str(e)))
        pg.goto(EXAMPLE.as_uri(), wait_until="load")
        yield pg
        browser.close()


def test_the_example_report_loads_without_console_errors(page):
    assert page.title() == "potplan benchmark report"
    assert page.errors == []


def test_every_contents_link_lands_on_its_heading(page):
    links = page.eval_on_selector_all("nav.toc a", "as => as.map(a => a.getAttribute('href'))")
    assert len(links) >= 8  # claims, which-planner, sets and their sets, glossary, data, ...
    for href in links:
        assert href.startswith("#")
        found = page.evaluate("id => { const e = document.getElementById(id); "
                              "return e ? e.tagName : null }", href[1:])
        assert found in ("H2", "H3"), href
    middle = links[len(links) // 2]  # far from both ends of the page
    page.click(f"nav.toc a[href='{middle}']")
    top = page.evaluate("id => document.getElementById(id).getBoundingClientRect().top",
                        middle[1:])
    assert abs(top) < 50  # the browser scrolled to it


def test_every_image_decodes(page):
    images = page.eval_on_selector_all(
        "img", "is => is.map(i => [i.alt, i.complete, i.naturalWidth, i.src.slice(0, 22)])")
    assert len(images) >= 10
    broken = [alt for alt, complete, width, _ in images if not complete or width == 0]
    assert broken == []
    assert all(src.startswith("data:image/") for *_, src in images)  # self-contained


def test_data_links_name_files_next_to_the_report(page):
    hrefs = page.eval_on_selector_all(
        "a", "as => as.map(a => a.getAttribute('href')).filter(h => !h.startsWith('#'))")
    assert "runs.jsonl.gz" in hrefs and "meta.json" in hrefs
    for h in hrefs:
        assert not h.startswith(("http:", "https:"))
        assert (EXAMPLE.parent / Path(h)).exists(), h


def test_cautions_are_visible_where_samples_are_too_small(page):
    cautions = page.eval_on_selector_all(
        "p.warning", "ps => ps.filter(p => p.offsetParent !== null).map(p => p.textContent)")
    assert any("no pairwise difference can be significant" in c for c in cautions)
