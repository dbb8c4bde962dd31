"""The exported course page in a real browser: axe-core's accessibility rules on every page.

``python -m course.export`` builds the site from the workbook's notebooks; each page is
opened from ``file://`` in the system Chromium at 1280×720 (a lecture-hall projector)
and axe-core (``axe-playwright-python``) checks it against WCAG 2.1 A and AA. The course
page must have no serious or critical violation: a page language, text contrast of
4.5:1 (nbconvert's #b0b0b0 prompts were 2.2:1), links that differ from the text by more
than colour, and images with a text alternative. A link check of the same site must find
no dead link. Screenshots of a handout, the index and a 3D figure go to
``test-artifacts/browser/``.

Like the other browser tests it needs the Debian package ``chromium`` and skips without it
outside CI (``CI=true`` makes a missing browser a failure).
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from test_browser import ARTIFACTS, CHROMIUM_FLAGS, _non_background_fraction, _require_browser

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"),
                                reason="Linux only: Debian's Chromium")

VIEWPORT = {"width": 1280, "height": 720}
WCAG_21_AA = ["wcag2a", "wcag2aa", "wcag21a", "wcag21aa"]


@pytest.fixture(scope="module")
def browser():
    chromium = _require_browser()
    pytest.importorskip("axe_playwright_python", reason="axe-playwright-python is not installed")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=chromium, headless=True,
                                              args=CHROMIUM_FLAGS)
        try:
            yield launched
        finally:
            launched.close()


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    from course import export

    out = tmp_path_factory.mktemp("course-page") / "site"
    export.build_site(out, log=lambda line: None)
    return out


def _pages(site: Path) -> list[Path]:
    return sorted(path for path in site.rglob("*.html")
                  if not any(part.startswith(".") for part in path.relative_to(site).parts))


def test_the_exported_site_has_no_dead_links(site):
    from course import export

    assert len(_pages(site)) >= 15
    assert export.dead_links(site) == []


def test_axe_finds_no_serious_or_critical_violation_on_any_page(browser, site):
    from axe_playwright_python.sync_playwright import Axe

    axe = Axe()
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    context = browser.new_context(viewport=VIEWPORT)
    found: list[str] = []
    try:
        for path in _pages(site):
            shown = path.relative_to(site).as_posix()
            page = context.new_page()
            page.goto(path.as_uri(), timeout=30_000, wait_until="load")
            if path.parent.name == "figures":
                page.locator("canvas").first.wait_for(timeout=30_000)
                page.locator(".course-legend").wait_for(timeout=10_000)
            else:
                page.evaluate("() => window.MathJax && MathJax.startup"
                              " ? MathJax.startup.promise.then(() => true) : true")
            results = axe.run(page, options={"runOnly": {"type": "tag", "values": WCAG_21_AA}})
            for violation in results.response["violations"]:
                if violation["impact"] in ("serious", "critical"):
                    targets = [node["target"] for node in violation["nodes"][:3]]
                    found.append(f"{shown}: {violation['id']} ({violation['impact']}) on "
                                 f"{len(violation['nodes'])} elements, e.g. {targets}")
            if shown in ("index.html", "handouts/01_point_onto_plane.html",
                         "figures/05_ray_sphere_intersection.html"):
                picture = page.screenshot()
                (ARTIFACTS / f"site-{path.parent.name}-{path.stem}.png").write_bytes(picture)
                assert _non_background_fraction(picture) > 0.01, shown
            page.close()
    finally:
        context.close()
    assert found == []


def test_every_picture_on_the_site_has_a_real_description(browser, site):
    """No nbconvert placeholder; a 3D figure's canvas is an image with the scene's words."""
    context = browser.new_context(viewport=VIEWPORT)
    problems: list[str] = []
    try:
        for path in _pages(site):
            shown = path.relative_to(site).as_posix()
            page = context.new_page()
            page.goto(path.as_uri(), timeout=30_000, wait_until="load")
            if path.parent.name == "figures":
                page.locator(".course-legend").wait_for(timeout=30_000)
                label = page.locator("canvas").first.get_attribute("aria-label") or ""
                if not label.startswith("3D figure") and "sphere" not in label:
                    problems.append(f"{shown}: canvas described as {label!r}")
            for alt in page.eval_on_selector_all("img", "images => images.map(i => i.alt)"):
                if not alt or alt.startswith("No description"):
                    problems.append(f"{shown}: an image described as {alt!r}")
            title = page.title()
            if not title or title == "Notebook":
                problems.append(f"{shown}: title {title!r}")
            page.close()
    finally:
        context.close()
    assert problems == []
