"""Every page of the table of contents in headless Chromium: it loads offline, its math
renders, it does not scroll sideways, and axe-core finds no serious violation, in the
light and the dark colour mode.

A page is loaded once per width, in the light mode, and every check at that width
reads the same load, once the page's own ready signal has fired (``_static/fotools-ready.js``:
loaded, fonts in, math typeset, every explorer drawn; conftest.wait_for_ready), never
after a fixed time:

* desktop (1280 px): the page loads with no failed or blocked request and no console
  error, its math is typeset by the site's own MathJax with no raw TeX left, and no
  table or cell output scrolls sideways;
* phone (390 px): the page does not scroll sideways;
* at both widths, the full axe audit (WCAG 2.1 AA) in the light mode; then the
  reader's system turns to dark, the theme follows (its ``prefers-color-scheme``
  listener, as for a reader whose system switches at dusk), and axe's colour rules
  (:data:`COLOUR_RULES`) audit the dark page. Only colours change with the mode, so
  the colour rules are the ones whose verdict can differ. The images a theme shows
  in one mode only are checked for a text alternative in the HTML itself
  (tests/test_a11y.py, every ``<img>``), and the explorers' own colours after a page
  loads in dark (tests/test_a11y.py). No axe rule is excluded.

The view is a module fixture with the page and width as its parameter, so pytest runs
all the checks of one view together: two page loads per page (each check opening its
own page took eight). The pages include the API reference's, one per module. The
checks only read the page, except the dark audit, which runs last. Where Chromium is
missing the tests skip with the reason; under CI=true they fail.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import (
    PAGE_TIMEOUT_MS,
    PageLog,
    goto_ready,
    goto_settled,
    toc_pages,
    wait_for_transitions,
)

pytestmark = pytest.mark.browser

ROOT = Path(__file__).resolve().parents[1]
AXE = ROOT / "node_modules" / "axe-core" / "axe.min.js"
PAGES = [f"{p}.html" for p in toc_pages()]
#: name: viewport width in px
WIDTHS = {"desktop": 1280, "phone": 390}
#: axe's rules whose verdict depends on colours: what the dark views are audited with
COLOUR_RULES = ("color-contrast", "link-in-text-block")
# No axe rule is disabled. Were one ever needed, it would be listed here with the reason.
EXCLUDED_RULES: dict[str, str] = {}


def _views(*widths):
    return pytest.mark.parametrize(
        "view", [(path, w) for path in PAGES for w in widths], indirect=True,
        ids=[f"{path}-{w}" for path in PAGES for w in widths])


@pytest.fixture(scope="module")
def view(request, chromium, site_url):
    """(page, PageLog, path, width name) of one page at one width, opened once, in the
    light mode, for every check at that width; requests off 127.0.0.1 fail and are
    logged (conftest.OFFLINE). The dark audit, last, switches the same page to dark."""
    path, name = request.param
    ctx = chromium.new_context(viewport={"width": WIDTHS[name], "height": 900},
                               color_scheme="light")
    page = ctx.new_page()
    log = PageLog().watch(page, site_url + "/")
    goto_settled(page, f"{site_url}/{path}", mode="light")
    yield page, log, path, name
    ctx.close()


# ---- desktop ------------------------------------------------------------------------

@_views("desktop")
def test_page_loads_offline_without_errors(view):
    page, log, path, _ = view
    assert page.title(), path
    assert not log.problems(), f"{path}:\n" + "\n".join(log.problems())


@_views("desktop")
def test_math_renders(view):
    page, log, path, _ = view
    n_math = page.locator(".math").count()
    if n_math == 0:
        pytest.skip(f"{path} has no math")
    # the page is ready (goto_settled): MathJax has typeset it, so every formula is done
    done = page.evaluate("() => [...document.querySelectorAll('.math')]"
                         ".filter(e => !e.querySelector('mjx-container')).length")
    assert done == 0, f"{path}: {done} of {n_math} formulas not typeset"
    raw = page.evaluate("""() => [...document.querySelectorAll('article p, article li, article td')]
        .filter(e => !e.closest('pre, code, .highlight, .cell_output'))
        .map(e => e.innerText).filter(t => t.includes('$$') || /\\\\\\(|\\\\\\[/.test(t))""")
    assert not raw, f"raw TeX left in {path}: {raw[:3]}"
    assert not [u for u in log.blocked if "mathjax" in u.lower()]


@_views("desktop")
def test_no_table_or_output_scrolls_sideways_on_a_desktop(view):
    page, _, path, _ = view
    wide = page.evaluate("""() => [...document.querySelectorAll(
            'article table, article div.cell_output pre')]
        .filter(e => e.scrollWidth > e.clientWidth + 1)
        .map(e => `${e.tagName} ${e.scrollWidth - e.clientWidth}px: ${e.innerText.slice(0, 60)}`)
        """)
    assert not wide, f"{path} at 1280px: " + " | ".join(wide)


# ---- phone --------------------------------------------------------------------------

@_views("phone")
def test_page_does_not_scroll_sideways_on_a_phone(view):
    page, _, path, _ = view
    wide = page.evaluate("() => document.documentElement.scrollWidth - window.innerWidth")
    assert wide <= 1, f"{path} scrolls sideways by {wide}px on a 390px screen"


# ---- axe, every view -----------------------------------------------------------------

def _axe(page, *, only=None):
    """axe's violations on ``page``: every rule, or the rules ``only`` names."""
    if not AXE.exists():
        pytest.fail(f"{AXE} is missing: run `npm ci` (package.json pins axe-core)")
    if not page.evaluate("typeof window.axe !== 'undefined'"):
        page.add_script_tag(path=str(AXE))
    options = {"resultTypes": ["violations"],
               "rules": {r: {"enabled": False} for r in EXCLUDED_RULES}}
    if only is not None:
        options["runOnly"] = {"type": "rule", "values": list(only)}
    return page.evaluate(
        """async (options) => (await axe.run(document, options))
        .violations.map(v => ({id: v.id, impact: v.impact, help: v.help,
          nodes: v.nodes.slice(0, 5).map(n => n.target.join(' ') + ': '
            + (n.failureSummary || '').replace(/\\s+/g, ' ').slice(0, 240))}))""", options)


def _no_serious(violations, path, what):
    bad = [v for v in violations if v["impact"] in ("critical", "serious")]
    assert not bad, f"{path} ({what}):\n" + "\n".join(
        f"{v['impact']} {v['id']} ({v['help']}):\n    " + "\n    ".join(v["nodes"]) for v in bad)


@_views(*WIDTHS)
def test_axe_finds_no_serious_violation_in_light(view):
    page, _, path, name = view
    _no_serious(_axe(page), path, f"light, {name}")


@_views(*WIDTHS)
def test_axe_finds_no_serious_violation_in_dark(view):
    """The reader's system turns to dark while the page is open: the theme follows
    (its ``prefers-color-scheme`` listener) and axe's colour rules audit the page."""
    page, _, path, name = view
    page.emulate_media(color_scheme="dark")
    page.wait_for_function("document.documentElement.dataset.theme === 'dark'")
    wait_for_transitions(page)
    r, g, b = page.evaluate("""() => getComputedStyle(document.body).backgroundColor
        .match(/[\\d.]+/g).slice(0, 3).map(Number)""")
    assert max(r, g, b) < 80, f"{path}: the body is still light ({r}, {g}, {b}) in dark"
    _no_serious(_axe(page, only=COLOUR_RULES), path, f"dark, {name}")


def test_a_request_off_the_local_server_fails_and_is_logged(chromium, site_url):
    """What the offline check rests on: a script or an image from a CDN cannot load, and
    the page's log says so (conftest.OFFLINE, PageLog.watch)."""
    image, script = "https://cdn.jsdelivr.net/npm/x/logo.png", "https://unpkg.com/axe-core/axe.min.js"
    ctx = chromium.new_context()
    try:
        page = ctx.new_page()
        log = PageLog().watch(page, site_url + "/")
        goto_ready(page, f"{site_url}/{PAGES[0]}")
        # the page's own events, awaited: the image's error, the fetch's rejection; and the
        # two failed requests reaching the log (its listener runs before these, as it was
        # registered first), so nothing depends on when the network goes quiet
        with page.expect_event("requestfailed", lambda r: r.url == image,
                               timeout=PAGE_TIMEOUT_MS), \
                page.expect_event("requestfailed", lambda r: r.url == script,
                                  timeout=PAGE_TIMEOUT_MS):
            outcome = page.evaluate("""async ([image, script]) => {
                const img = new Image();
                const loaded = new Promise((resolve) => {
                    img.addEventListener("error", () => resolve("error"));
                    img.addEventListener("load", () => resolve("load")); });
                img.src = image;
                document.body.append(img);
                let fetched;
                try { await fetch(script); fetched = "fetched"; } catch (e) { fetched = "failed"; }
                return [await loaded, fetched]; }""", [image, script])
        assert outcome == ["error", "failed"]
        assert set(log.blocked) == {image, script}, log.blocked
        assert not log.failed
    finally:
        ctx.close()


def test_the_colour_rules_are_axe_rules_and_find_low_contrast(chromium):
    """The dark views' rules exist in the pinned axe-core, and they flag grey on grey."""
    ctx = chromium.new_context()
    try:
        page = ctx.new_page()
        page.set_content('<html lang="en"><head><title>t</title></head><body><main>'
                         '<p style="color:#777;background:#888">grey on grey</p>'
                         '</main></body></html>')
        assert {v["id"] for v in _axe(page, only=COLOUR_RULES)} == {"color-contrast"}
        rules = set(page.evaluate("axe.getRules().map(r => r.ruleId)"))
        assert set(COLOUR_RULES) <= rules
    finally:
        ctx.close()
