"""The built site in headless Chromium, served from 127.0.0.1 with every other request blocked.

Uses the session ``built_site`` build (through the ``site_html`` fixture of
conftest). Checks that every internal link resolves, that search works, that the
explorer pages serve their fonts and fit a phone, and that each explorer is live:
its sliders redraw the curve and its numbers match fotools. Every page of the table
of contents loading offline, its math, its width and axe: tests/test_pages.py.
Where Chromium is missing the tests skip with the reason; under CI=true they fail.
"""

from __future__ import annotations

import json
import math
import re
from fractions import Fraction
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urldefrag

import numpy as np
import pytest
from conftest import PAGE_TIMEOUT_MS, line_paths, numbers_in

import fotools as fo
from fotools import carlson_response
from fotools.widgets import LoopExplorer, ShaperExplorer, Stage

pytestmark = pytest.mark.browser

ROOT = Path(__file__).resolve().parents[1]
EXPLORERS = "book/explorers.html"



# ---- every page -------------------------------------------------------------------

class _Links(HTMLParser):
    def __init__(self):
        super().__init__()
        self.hrefs: list[str] = []
        self.ids: set[str] = set()

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if a.get("id"):
            self.ids.add(a["id"])
        if tag == "a" and a.get("name"):
            self.ids.add(a["name"])
        if tag == "a" and a.get("href"):
            self.hrefs.append(a["href"])


def test_internal_links_resolve(site_html):
    parsed: dict[Path, _Links] = {}

    def parse(p: Path) -> _Links:
        if p not in parsed:
            parser = _Links()
            parser.feed(p.read_text(encoding="utf-8", errors="replace"))
            parsed[p] = parser
        return parsed[p]

    pages = [p for p in site_html.rglob("*.html") if "_static" not in p.parts]
    bad = []
    for page in pages:
        for href in parse(page).hrefs:
            if re.match(r"^[a-z][a-z0-9+.-]*:", href, re.I):  # http:, mailto:, javascript:
                continue
            target, frag = urldefrag(href)
            if not target:
                path = page
            elif target.startswith("/"):  # absolute from the site root (the 404 page)
                path = (site_html / unquote(target).lstrip("/")).resolve()
            else:
                path = (page.parent / unquote(target)).resolve()
            if path.is_dir():
                path = path / "index.html"
            if not path.exists():
                bad.append(f"{page.relative_to(site_html)}: {href} (no such file)")
            elif frag and path.suffix == ".html" and unquote(frag) not in parse(path).ids:
                bad.append(f"{page.relative_to(site_html)}: {href} (no such anchor)")
    assert pages
    assert not bad, "broken internal links:\n" + "\n".join(bad[:40])


def _wait_for_search(page):
    """Wait for the search's own signal (Sphinx's searchtools.js): its status says it
    has finished listing the results, and every result has its snippet (fetched, one
    page after another) or its description."""
    page.wait_for_function("""() => {
        const status = document.querySelector('#search-results .search-summary');
        return status && /^Search finished|did not match/.test(status.textContent)
          && [...document.querySelectorAll('#search-results li')]
            .every((li) => li.querySelector('p.context') || li.querySelector(':scope > span'));
    }""")


@pytest.mark.parametrize("word", ["Routh", "Carlson"])
def test_search_finds(open_page, word):
    page, log = open_page(f"search.html?q={word}")
    _wait_for_search(page)
    assert page.locator("#search-results li").count() > 0
    assert not log.problems()


#: what the article's toolbar, its navigation and a code cell put into a page's text
TOOLBAR_TEXT = re.compile(r"\.ipynb|\.pdf\b|Fullscreen|Print to PDF|Show code cell|Previous\s*$"
                          r"|\bContents(?:\s+\d+\.\d+\.|\.\.\.|\s*$)|glue\(|import fotools")


def test_search_snippets_start_with_the_sections_text(open_page):
    """A result's snippet is the page's prose around the word (_static/fotools-search.js),
    not the toolbar's button labels or a cell's code (issue 30)."""
    page, log = open_page("search.html?q=Newton")
    _wait_for_search(page)  # every snippet: each page is fetched in turn
    snippets = page.locator("#search-results li p.context").all_inner_texts()
    assert len(snippets) >= 3, snippets
    bad = [s for s in snippets if TOOLBAR_TEXT.search(s)]
    assert not bad, bad[:3]
    assert any("Newton" in s for s in snippets), snippets[:3]
    assert not log.problems()


def test_search_ranks_a_chapter_above_a_private_module(open_page):
    """`fotools._carlson` exports its functions under public names; a search for "Carlson"
    opens with the chapter, and every result from a private module comes after the rest."""
    page, log = open_page("search.html?q=Carlson")
    _wait_for_search(page)  # the list is complete, so its order is final
    titles = page.locator("#search-results li > a").all_inner_texts()
    # an entry (fotools._carlson.carlson) or the module's own page (_carlson, tests/test_search.py)
    private = [i for i, t in enumerate(titles) if re.search(r"^_[A-Za-z]|\b\w+\._[A-Za-z]", t)]
    assert titles and not re.search(r"\._", titles[0]), titles[:5]
    assert "Carlson" in titles[0], titles[:5]
    assert private == list(range(len(titles) - len(private), len(titles))), titles
    assert not log.problems()


@pytest.mark.parametrize("path", [EXPLORERS, "book/dead_time.html"])
def test_every_font_the_page_declares_is_served(open_page, path):
    """The widgets' icon fonts (declared by the html-manager's CSS) are fetched only when an
    icon shows, e.g. the spinner of a slow render; so fetch every @font-face source."""
    page, _ = open_page(path)  # ready: every explorer has drawn
    assert page.locator(".fo-explorer svg path.fo-line").count()
    results = page.evaluate("""async () => {
        const urls = new Set();
        const walk = (rules, base) => { for (const r of rules) {
            if (r instanceof CSSFontFaceRule) {
                for (const m of r.style.getPropertyValue("src").matchAll(/url\\("?([^")]+)"?\\)/g))
                    if (!m[1].startsWith("data:")) urls.add(new URL(m[1], base).href);
            } else if (r.cssRules) walk(r.cssRules, base);
        } };
        for (const sheet of document.styleSheets) {
            try { walk(sheet.cssRules, sheet.href || document.baseURI); } catch (e) {}
        }
        const out = [];
        for (const u of urls) out.push([u, (await fetch(u)).status]);
        return out;
    }""")
    widget_fonts = [u for u, _ in results if "html-manager" in u]
    assert len(widget_fonts) >= 4, results
    missing = [f"{u} (HTTP {status})" for u, status in results if status != 200]
    assert not missing, missing


def test_explorers_fit_a_phone_screen(open_page):
    page, _ = open_page(EXPLORERS, width=390)  # ready: every explorer has drawn
    overflow = page.evaluate(
        "() => [...document.querySelectorAll('.fo-explorer')]"
        ".map(e => e.scrollWidth - e.clientWidth)")
    assert len(overflow) == 4 and max(overflow) <= 1
    wide = page.evaluate("() => document.documentElement.scrollWidth - window.innerWidth")
    assert wide <= 1, f"the page scrolls sideways by {wide}px on a 390px screen"


# ---- the ready signal (_static/fotools-ready.js) -------------------------------------

_RECORD_READY = """document.addEventListener('fotools:ready', (e) => {
    const all = (sel) => [...document.querySelectorAll(sel)];
    window.foReadyAt = {detail: e.detail,
      views: all('script[type="application/vnd.jupyter.widget-view+json"]').length,
      drawn: all('.fo-explorer[data-update-ms]').filter((x) => x.querySelector('svg path'))
        .length,
      math: all('.math').length, typeset: all('.math mjx-container').length};
});"""


@pytest.mark.parametrize("path, explorers", [(EXPLORERS, 4), ("book/dead_time.html", 2),
                                             ("book/routh.html", 0)])
def test_the_ready_signal_comes_after_every_explorer_and_formula(chromium, site_url, path,
                                                                 explorers):
    """What the page tests wait for: the "fotools:ready" event fires once, when every
    explorer has drawn and MathJax has typeset every formula, as it was at that moment."""
    from conftest import goto_ready

    ctx = chromium.new_context()
    try:
        page = ctx.new_page()
        page.add_init_script(_RECORD_READY)
        goto_ready(page, f"{site_url}/{path}")
        at = page.evaluate("window.foReadyAt")
        assert at["detail"] == {"explorers": explorers, "failed": 0}
        assert at["views"] == at["drawn"] == explorers
        assert at["typeset"] == at["math"], at
        assert at["math"] > 0 or path == EXPLORERS, at  # the chapters have formulas
        assert page.evaluate("document.documentElement.dataset.foPending") is None
    finally:
        ctx.close()


def test_the_ready_signal_says_error_when_the_explorers_cannot_load(chromium, site_url):
    """With anywidget's front end refused, no explorer can draw: the signal comes at
    once as an error that says why, instead of never (a test would wait its full
    timeout)."""
    ctx = chromium.new_context()
    try:
        ctx.route("**/fotools-vendor/anywidget/**", lambda route: route.abort())
        page = ctx.new_page()
        page.add_init_script(_RECORD_READY)
        page.set_default_timeout(PAGE_TIMEOUT_MS)
        page.goto(f"{site_url}/{EXPLORERS}", wait_until="load")
        page.wait_for_function("() => document.documentElement.dataset.foReady")
        ready, pending = page.evaluate("[document.documentElement.dataset.foReady,"
                                       " document.documentElement.dataset.foPending]")
        assert ready == "error"
        assert pending.startswith("4 of 4 explorers not displayed"), pending
        assert "anywidget" in pending, pending
        assert page.evaluate("window.foReadyAt.detail") == {"explorers": 4, "failed": 4}
    finally:
        ctx.close()


# ---- the explorers -----------------------------------------------------------------

def _explorer(page, i):
    return page.locator(".fo-explorer").nth(i)


def _value(box, key) -> str:
    return box.locator(f".fo-value[data-key='{key}']").inner_text()


def _type(box, name, value):
    """Type a value into a control's number box (as a reader would) and commit it."""
    inp = box.locator(f"input[type=number][data-name='{name}']")
    inp.fill(str(value))
    inp.dispatch_event("change")


def _choose(box, name, value):
    box.locator(f"input[type=radio][data-name='{name}'][value='{value}']").check()


@pytest.fixture
def explorers(open_page):
    page, log = open_page(EXPLORERS)  # ready: every explorer has drawn
    assert page.locator(".fo-explorer svg path.fo-line").count()
    assert page.locator(".fo-explorer").count() == 4
    return page, log


@pytest.mark.parametrize("index", [0, 1, 2, 3])
def test_every_slider_redraws(explorers, index):
    page, log = explorers
    box = _explorer(page, index)
    sliders = box.locator("input[type=range]")
    assert sliders.count() >= 2
    moved = 0
    for k in range(sliders.count()):
        s = sliders.nth(k)
        # ShaperExplorer shows the q or the alpha slider; one stage has no stage count
        if not s.is_visible() or s.get_attribute("min") == s.get_attribute("max"):
            continue
        before = line_paths(box)
        s.evaluate(_MOVE)
        _wait_for_redraw(box, before, f"explorer {index}: slider {s.get_attribute('data-name')}")
        assert line_paths(box) != before
        moved += 1
        if s.get_attribute("data-name") == "n_stages":  # switch every stage back on
            s.evaluate("el => { el.value = el.max; el.dispatchEvent(new Event('input')); }")
    assert moved >= 2
    assert not log.problems(), "\n".join(log.problems())


def _wait_for_redraw(box, before: list[str], what: str):
    """Wait until the explorer's curves differ from ``before`` (its redraw, not a time)."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    try:
        box.page.wait_for_function(
            """([el, before]) => JSON.stringify([...el.querySelectorAll('path.fo-line')]
                .map(e => e.getAttribute('d'))) !== before""",
            arg=[box.element_handle(), json.dumps(before)], timeout=PAGE_TIMEOUT_MS)
    except PlaywrightTimeout:
        pytest.fail(f"{what}: the curves did not change")


# Move a range input to another value inside its bounds, as dragging it would.
_MOVE = """el => {
    const lo = +el.min, hi = +el.max, v = +el.value;
    let t = lo + 0.37 * (hi - lo);
    if (el.step === "1") t = Math.round(t) === v ? (v === lo ? hi : lo) : Math.round(t);
    else if (Math.abs(t - v) < 0.05 * (hi - lo)) t = lo + 0.81 * (hi - lo);
    el.value = String(t);
    el.dispatchEvent(new Event('input', {bubbles: true}));
}"""


@pytest.mark.parametrize("q, n", [("0.5", 2), ("-0.6666666666666666", 3)])
def test_carlson_numbers_match_fotools(explorers, q, n):
    page, log = explorers
    box = _explorer(page, 0)
    _type(box, "q", q)
    _type(box, "n", n)
    H = carlson_response(Fraction(q).limit_denominator(6), n, 1.0)
    got = numbers_in(_value(box, "phase1"))[0]
    assert got == pytest.approx(math.degrees(np.angle(H[0])), rel=1e-5)
    order = fo.approximations.carlson_order(Fraction(q).limit_denominator(6), n)
    assert int(_value(box, "order")) == order
    assert not log.problems()


@pytest.mark.parametrize("form, q, a", [("shifted", 0.5, 1.0), ("offset", -0.4, 2.5)])
def test_shaper_numbers_match_fotools(explorers, form, q, a):
    page, log = explorers
    box = _explorer(page, 1)
    _choose(box, "form", form)
    _type(box, "q", q)
    _type(box, "a", a)
    ref = ShaperExplorer(q=q, a=a, form=form).kernel_numbers()
    assert numbers_in(_value(box, "peak_omega"))[0] == pytest.approx(ref["peak_omega"], rel=1e-5)
    assert numbers_in(_value(box, "peak_phase"))[0] == pytest.approx(ref["peak_phase_deg"],
                                                                      rel=1e-5)
    assert not log.problems()


@pytest.mark.parametrize("K, n_stages", [(300.0, 3), (1000.0, 2)])
def test_loop_numbers_match_fotools(explorers, K, n_stages):
    page, log = explorers
    box = _explorer(page, 2)
    _type(box, "K", K)
    _type(box, "n_stages", n_stages)
    ref = LoopExplorer(fo.dc_motor(), fo.pid(1.64, 2.64, 0.0),
                       stages=[(0.33, 0.0), (-0.8, 5.8), (-0.99, 58.0)], K=K,
                       n_stages=n_stages).numbers()
    assert numbers_in(_value(box, "wgc"))[0] == pytest.approx(ref.wgc, rel=1e-5)
    assert numbers_in(_value(box, "pm"))[0] == pytest.approx(ref.pm_deg, rel=1e-5)
    assert numbers_in(_value(box, "slope"))[0] == pytest.approx(ref.slope_deg_per_decade, rel=1e-4)
    assert not log.problems()


def test_dead_time_loop_numbers_match_fotools(explorers):
    page, log = explorers
    box = _explorer(page, 3)
    _choose(box, "realisation", "first-order")
    ref = LoopExplorer(fo.foptd(), fo.pid(0.364, 0.22, 0.149),
                       stages=[Stage(0.66, 1.0, form="offset", power=-1)],
                       realisation="first-order").numbers()
    assert numbers_in(_value(box, "wgc"))[0] == pytest.approx(ref.wgc, rel=1e-5)
    assert numbers_in(_value(box, "pm"))[0] == pytest.approx(ref.pm_deg, rel=1e-5)
    band = numbers_in(_value(box, "band"))
    assert band[:2] == pytest.approx(list(ref.band), rel=1e-3)  # shown to 4 digits
    assert not log.problems()


@pytest.mark.parametrize("index, name, typed, shown", [
    (1, "q", 5, "0.95"), (1, "a", -3, "0"), (2, "K", 1e9, "100000"), (0, "n", 17, "4")])
def test_typed_values_outside_the_bounds_are_clamped_with_a_message(explorers, index, name,
                                                                    typed, shown):
    page, log = explorers
    box = _explorer(page, index)
    _type(box, name, typed)
    assert "clamped" in box.locator(".fo-message").inner_text()
    assert box.locator(f"input[type=number][data-name='{name}']").input_value() == shown
    assert not log.problems()
