"""The explorers and the display equations on a phone (390 x 844), and explorers on paper.

Against the built site (the session build, or ``FOTOOLS_SITE_HTML``), served from
127.0.0.1 with every other host unresolvable (conftest's Chromium). Checks, at the
width of a phone:

* each explorer of the book keeps the plot its controls drive in view while its first
  and its last slider are dragged (mouse down on the slider, then moved): the plot is
  inside the viewport and not under the page's sticky header (issue 30);
* every slider's hit target is at least 24 px high (WCAG 2.2, 2.5.8);
* no display equation of any page overflows its column sideways;

and, on a desktop screen: the Carlson explorer's phase axis stays fixed as n grows
until its zoom switch is on, its corner lines are dotted in the legend and the
readout alike; number boxes keep their value on empty input and report their rounding;
the step plot's time axis ends where the static figure's does; a printed explorer shows
its static figure and the values it is drawn at, not its sliders.
Where Chromium is missing the tests skip with the reason; under CI=true they fail.
"""

from __future__ import annotations

import re
from fractions import Fraction
from functools import cache

import pytest
from conftest import PageLog, line_paths

import fotools as fo
from fotools.paper.cases import dc_motor_case, foptd_case
from fotools.widgets import GainExplorer

pytestmark = pytest.mark.browser

PHONE = {"width": 390, "height": 844}
TIMEOUT_MS = 120_000  # a page under load (two cores, several builds) can take long
#: every page of the book with an explorer, and how many it has
EXPLORER_PAGES = {"book/explorers.html": 4, "book/carlson.html": 1, "book/shaping.html": 1,
                  "book/dc_motor.html": 2, "book/dead_time.html": 2, "book/comparison.html": 1}
MIN_TARGET_PX = 24

# every explorer of the page drawn (as many as the page has widget views)
_VIEWS = 'script[type="application/vnd.jupyter.widget-view+json"]'
_DRAWN = """(views) => {
  const n = document.querySelectorAll(views).length;
  const drawn = [...document.querySelectorAll('.fo-explorer')]
    .filter((e) => e.querySelector('path.fo-line'));
  return n > 0 && drawn.length === n;
}"""


@pytest.fixture
def open_at(chromium, site_url):
    """``open_at(path, viewport)`` -> (page, PageLog), once every explorer has drawn and
    MathJax has typeset the page."""
    contexts = []

    def _open(path: str, viewport: dict = PHONE):
        ctx = chromium.new_context(viewport=viewport)
        contexts.append(ctx)
        page = ctx.new_page()
        page.set_default_timeout(TIMEOUT_MS)
        log = PageLog().watch(page, site_url + "/")
        page.goto(f"{site_url}/{path}", wait_until="load", timeout=TIMEOUT_MS)
        if page.locator(_VIEWS).count():
            page.wait_for_function(_DRAWN, arg=_VIEWS, timeout=TIMEOUT_MS)
        if page.evaluate("() => Boolean(window.MathJax && MathJax.startup)"):
            page.evaluate("() => MathJax.startup.promise")
        return page, log

    yield _open
    from playwright.sync_api import Error as PlaywrightError

    for ctx in contexts:
        try:
            ctx.close()
        except PlaywrightError:  # closed already by the test
            pass


def test_the_pages_checked_are_every_page_with_an_explorer(site_html):
    found = {}
    for page in sorted((site_html / "book").glob("*.html")):
        n = page.read_text(encoding="utf-8").count(
            'type="application/vnd.jupyter.widget-view+json"')
        if n:
            found[f"book/{page.name}"] = n
    assert found == EXPLORER_PAGES


# ---- the driven plot stays in view while a slider moves ------------------------------

# The rectangle of the explorer's first plot (the one its controls drive), and whether the
# page shows the plot at its centre (not the theme's sticky header, not a control).
_PLOT_IN_VIEW = """([index]) => {
  const box = document.querySelectorAll('.fo-explorer')[index];
  const plot = box.querySelector('svg.fo-plot');
  const r = plot.getBoundingClientRect();
  const hit = document.elementFromPoint((r.left + r.right) / 2, (r.top + r.bottom) / 2);
  return {top: r.top, bottom: r.bottom, height: r.height, inner: window.innerHeight,
          shown: Boolean(hit && plot.contains(hit))};
}"""

# The visible sliders of an explorer: [name, height] in document order.
_SLIDERS = """([index]) => [...document.querySelectorAll('.fo-explorer')[index]
  .querySelectorAll('input[type=range]')].filter((s) => s.offsetParent !== null)
  .map((s) => [s.dataset.name, s.getBoundingClientRect().height])"""

# Whether the slider's own centre hits the slider (no pinned plot or header above it).
_SLIDER_HIT = """([index, name]) => {
  const s = document.querySelectorAll('.fo-explorer')[index]
    .querySelector(`input[type=range][data-name='${name}']`);
  const r = s.getBoundingClientRect();
  return document.elementFromPoint((r.left + r.right) / 2, (r.top + r.bottom) / 2) === s;
}"""


def _drag_and_look(page, index: int, name: str) -> tuple[dict, str, str]:
    """Press the slider ``name`` of explorer ``index`` and move the mouse along it; while
    the button is down, read where the driven plot is. Returns that, and the slider's
    value before and after."""
    slider = page.locator(".fo-explorer").nth(index).locator(
        f"input[type=range][data-name='{name}']")
    slider.scroll_into_view_if_needed()
    assert page.evaluate(_SLIDER_HIT, [index, name]), (
        f"explorer {index}: slider {name} is covered where a finger would press it")
    before = slider.input_value()
    b = slider.bounding_box()
    x, y = b["x"] + 0.3 * b["width"], b["y"] + b["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    try:
        page.mouse.move(x + 0.35 * b["width"], y, steps=4)
        where = page.evaluate(_PLOT_IN_VIEW, [index])
    finally:
        page.mouse.up()
    return where, before, slider.input_value()


@pytest.mark.parametrize("path", list(EXPLORER_PAGES))
def test_each_explorer_keeps_its_plot_in_view_while_a_slider_is_dragged(open_at, path):
    page, log = open_at(path)
    count = page.locator(".fo-explorer").count()
    assert count == EXPLORER_PAGES[path]
    for index in range(count):
        sliders = page.evaluate(_SLIDERS, [index])
        assert sliders, f"{path}: explorer {index} has no visible slider"
        # the first slider, and the last (furthest from the plot, without the pin)
        for name in dict.fromkeys([sliders[0][0], sliders[-1][0]]):
            where, before, after = _drag_and_look(page, index, name)
            what = f"{path}: explorer {index}, dragging {name}"
            assert after != before, f"{what}: the drag did not move the slider"
            assert 0 <= where["top"] and where["bottom"] <= where["inner"], f"{what}: {where}"
            assert where["shown"], f"{what}: the plot is covered ({where})"
    assert not log.problems(), "\n".join(log.problems())


@pytest.mark.parametrize("path", list(EXPLORER_PAGES))
def test_slider_targets_are_at_least_24_px_high(open_at, path):
    page, _ = open_at(path)
    for index in range(page.locator(".fo-explorer").count()):
        low = [(name, h) for name, h in page.evaluate(_SLIDERS, [index]) if h < MIN_TARGET_PX]
        assert not low, f"{path}: explorer {index}: sliders lower than {MIN_TARGET_PX} px: {low}"
    checks = page.evaluate("""() => [...document.querySelectorAll(
        '.fo-explorer input[type=checkbox], .fo-explorer input[type=radio]')].map(
        (c) => c.closest('label').getBoundingClientRect().height)""")
    assert all(h >= MIN_TARGET_PX for h in checks), checks


# ---- display equations ---------------------------------------------------------------

def _math_pages(site_html) -> list[str]:
    pages = sorted(p for p in site_html.rglob("*.html") if "_static" not in p.parts
                   and '<div class="math' in p.read_text(encoding="utf-8"))
    return [p.relative_to(site_html).as_posix() for p in pages]


def test_no_display_equation_scrolls_sideways_on_a_phone(open_at, site_html):
    pages = _math_pages(site_html)
    assert "book/carlson.html" in pages and "book/fractional.html" in pages
    wide, seen = [], 0
    for path in pages:
        page, _ = open_at(path)
        rows = page.evaluate("""() => [...document.querySelectorAll(
            'mjx-container[display="true"]')].map((m) => {
              const box = m.closest('div.math') || m.parentElement;
              return [box.id || box.className, m.scrollWidth - m.clientWidth,
                      box.scrollWidth - box.clientWidth]; })""")
        seen += len(rows)
        wide += [f"{path} {label}: {max(a, b)} px too wide" for label, a, b in rows
                 if max(a, b) > 1]
        page.context.close()
    assert seen > 20
    assert not wide, "\n".join(wide)


# ---- the Carlson explorer's phase axis and legend -------------------------------------

def _ticks(box) -> list[str]:
    return box.locator("svg.fo-phase text.fo-ytick").all_text_contents()


def _set(box, name, value):
    inp = box.locator(f"input[type=number][data-name='{name}']")
    inp.fill(str(value))
    inp.dispatch_event("change")


def test_carlson_phase_axis_stays_fixed_as_n_grows_until_zoomed(open_at):
    page, log = open_at("book/explorers.html", {"width": 1280, "height": 900})
    box = page.locator(".fo-explorer").nth(0)
    _set(box, "n", 1)
    fixed = _ticks(box)
    curves = line_paths(box)
    _set(box, "n", 4)
    assert line_paths(box) != curves
    assert _ticks(box) == fixed  # the same axis at n = 1 and n = 4
    lo, hi = float(fixed[0]), float(fixed[-1])
    assert lo <= 0 and hi >= 40, fixed  # q = 1/2: ticks from 0 on an axis past 53 deg
    box.locator("input[type=checkbox][data-name='zoom']").check()
    zoomed = [float(t) for t in _ticks(box)]
    assert zoomed[-1] - zoomed[0] < 5, zoomed  # n = 4 keeps within about 1.6 deg of 45
    assert 40 < zoomed[0] < 50
    box.locator("input[type=checkbox][data-name='zoom']").uncheck()
    assert _ticks(box) == fixed
    legend = box.locator(".fo-legend").inner_text()
    assert "corners" in legend and "(dotted)" in legend
    assert "(dotted)" in box.locator(".fo-readout").inner_text()
    dashes = box.locator("svg.fo-phase .fo-marks line").evaluate_all(
        "ls => ls.map(l => l.getAttribute('stroke-dasharray'))")
    assert dashes == ["1.5 3", "1.5 3"]  # the two corners, in the legend's dotted style
    assert not log.problems(), "\n".join(log.problems())


# ---- number boxes ---------------------------------------------------------------------

def test_number_boxes_keep_their_value_on_empty_input_and_report_rounding(open_at):
    page, log = open_at("book/explorers.html", {"width": 1280, "height": 900})
    carlson, loop = page.locator(".fo-explorer").nth(0), page.locator(".fo-explorer").nth(2)
    message = loop.locator(".fo-message")
    k_box = loop.locator("input[type=number][data-name='K']")
    kept = k_box.input_value()
    _set(loop, "K", "")
    assert k_box.input_value() == kept
    assert re.fullmatch(r"K: the box is empty; kept K = [\d.]+", message.inner_text())
    assert message.get_attribute("aria-live") == "polite"
    _set(carlson, "q", "")
    assert carlson.locator("input[type=number][data-name='q']").input_value() == "0.5"
    # its own displayed value: 5/6 shows as 0.833333, and typing that is 5/6
    _set(carlson, "q", 0.833333)
    assert carlson.locator(".fo-message").inner_text() == ""
    assert carlson.locator(".fo-value[data-key='q']").inner_text().startswith("5/6")
    _set(carlson, "n", 2.5)
    assert carlson.locator(".fo-message").inner_text() == "n = 2.5 is not a whole number; using 3"
    assert carlson.locator(".fo-value[data-key='order']").inner_text() == str(
        fo.approximations.carlson_order(Fraction(5, 6), 3))
    _set(carlson, "n", 1)
    n_slider = carlson.locator("input[type=range][data-name='n']")
    assert n_slider.get_attribute("aria-valuetext") == "1 step"
    _set(loop, "n_stages", 1)
    assert loop.locator("input[type=range][data-name='n_stages']").get_attribute(
        "aria-valuetext") == "1 stage"
    assert not log.problems(), "\n".join(log.problems())


# ---- the step plot's time axis --------------------------------------------------------

@cache
def _static_end(name: str) -> float:
    """Where the chapter's static figure ends its time axis (GainExplorer.plot)."""
    if name == "dead_time":
        w = GainExplorer.from_cases(foptd_case("pid"), foptd_case("carlson3"))
    else:
        w = GainExplorer.from_cases(dc_motor_case("pi"), dc_motor_case("cascade_exact"))
    return w.plot().get_xlim()[1]


@pytest.mark.parametrize("name", ["dead_time", "dc_motor"])
def test_step_plot_ends_its_time_axis_where_the_static_figure_does(open_at, name):
    page, _ = open_at(f"book/{name}.html", {"width": 1280, "height": 900})
    box = page.locator(".fo-explorer", has_text="step responses of the unshaped and the shaped")
    assert float(box.get_attribute("data-t-show")) == pytest.approx(_static_end(name), abs=1e-9)


def test_comparison_step_plot_ends_near_the_settling_not_at_the_simulation_end(open_at):
    # the simulation runs 100 s (for the overshoot); every response has settled (2 %)
    # by 26 s, and the axis used to run to 50 s
    page, _ = open_at("book/comparison.html", {"width": 1280, "height": 900})
    box = page.locator(".fo-explorer", has_text="step responses of the unshaped and the shaped")
    shown = float(box.get_attribute("data-t-show"))
    steps = re.search(r"step ([\d.]+) s, (\d+) steps", box.locator(
        ".fo-value[data-key='model']").inner_text())
    t_end = float(steps[1]) * int(steps[2])
    assert shown <= 0.35 * t_end, (shown, t_end)


# ---- print ----------------------------------------------------------------------------

# For each explorer on paper: its height, whether any control shows, its printed note,
# and whether the next figure after it (its static view) shows.
_PRINTED = """() => [...document.querySelectorAll('.fo-explorer')].map((box) => {
  const shown = (e) => e.getClientRects().length > 0 && getComputedStyle(e).visibility !== 'hidden';
  const controls = [...box.querySelectorAll('input, svg')].filter(shown).length;
  const note = box.querySelector('.fo-print');
  const after = [...document.querySelectorAll('figure img, div.cell_output img')].find(
    (img) => box.compareDocumentPosition(img) & Node.DOCUMENT_POSITION_FOLLOWING);
  return {height: box.getBoundingClientRect().height, controls,
          note: note && shown(note) ? note.textContent : null,
          figure: Boolean(after && shown(after) && after.getBoundingClientRect().height > 50)};
})"""


def test_a_printed_explorer_shows_its_static_figure_and_values_not_its_sliders(open_at):
    page, log = open_at("book/explorers.html", {"width": 1000, "height": 900})
    page.emulate_media(media="print")
    printed = page.evaluate(_PRINTED)
    assert len(printed) == 4
    for i, p in enumerate(printed):
        assert p["controls"] == 0, f"explorer {i} prints {p['controls']} controls"
        assert p["note"] and "static figure below" in p["note"], p
        assert p["figure"], f"explorer {i}: its static figure is not printed"
        assert p["height"] < 150, f"explorer {i} takes {p['height']} px on paper"
    assert "q = 1/2 and n = 2 steps" in printed[0]["note"]
    assert "q = 0.5, a = 1 and K = 1, form K(s + a)^q" in printed[1]["note"]
    k_n = dc_motor_case("cascade_exact").gain
    assert f"K = {float(f'{k_n:.4g}'):g}, 3 stages (q1 = 0.33, a1 = 0;" in printed[2]["note"]
    page.emulate_media(media="screen")
    assert page.locator(".fo-explorer input[type=range]").first.is_visible()
    assert not page.locator(".fo-explorer .fo-print").first.is_visible()
    assert not log.problems(), "\n".join(log.problems())
