"""The GainExplorer on the built site, in headless Chromium (local server, other requests blocked).

Uses the ``open_page`` fixture of tests/conftest.py (the session build, or
``FOTOOLS_SITE_HTML``). Checks that the explorer renders on both case-study
pages with no failed request and no console error, that moving K changes the
unshaped loop's overshoot, that both live overshoot numbers match fotools at
three gains to 0.1 percentage points, and that an unstable gain is marked and
not drawn. A JupyterLab smoke test (marker ``jupyterlab``) runs the same widget
with a kernel and checks that the Python observer's numbers follow the slider.
"""

from __future__ import annotations

import re
from functools import cache

import pytest
from conftest import redrawn

from fotools.paper.cases import dc_motor_case, foptd_case
from fotools.widgets import GainExplorer

pytestmark = pytest.mark.browser

PAGES = {"dead_time": "book/dead_time.html", "dc_motor": "book/dc_motor.html"}
TOL_POINTS = 0.1  # issue 9: the live numbers match fotools to 0.1 percentage points


@cache
def _reference(name: str) -> GainExplorer:
    """The explorer the chapter builds (same cases, so the same models, gains and step)."""
    if name == "dead_time":
        return GainExplorer.from_cases(foptd_case("pid"), foptd_case("carlson3"))
    return GainExplorer.from_cases(dc_motor_case("pi"), dc_motor_case("cascade_exact"))


def _box(page):
    # the gain explorer's own title (the loop explorer on the same page says "Loop gain" too)
    box = page.locator(".fo-explorer", has_text="step responses of the unshaped and the shaped")
    box.locator("path.fo-line").first.wait_for(state="attached", timeout=20000)
    assert box.count() == 1
    return box


def _value(box, key: str) -> str:
    return box.locator(f".fo-value[data-key='{key}']").inner_text()


def _percent(text: str) -> float:
    m = re.fullmatch(r"(-?\d+(?:\.\d+)?) %", text.strip())
    assert m, f"not a percentage: {text!r}"
    return float(m.group(1))


def _set_gain(page, box, value: float):
    """Type a gain into the number box, as a reader would, commit it, and wait for the
    explorer's redraw."""
    inp = box.locator("input[type=number][data-name='K']")
    inp.fill(str(value))
    redrawn(box, lambda: inp.dispatch_event("change"))


def _main_path(box, i: int) -> str:
    return box.locator(f"path.fo-line-main-{i}").get_attribute("d") or ""


@pytest.mark.parametrize("name", list(PAGES))
def test_renders_offline_without_errors(open_page, name):
    page, log = open_page(PAGES[name])
    box = _box(page)
    assert "order" in _value(box, "model") and "3000 steps" in _value(box, "model")
    assert _main_path(box, 0) and _main_path(box, 1)
    assert not log.problems(), "\n".join(log.problems())


def test_moving_K_changes_the_unshaped_overshoot(open_page):
    page, log = open_page(PAGES["dead_time"])
    box = _box(page)
    before, path = _value(box, "os0"), _main_path(box, 0)
    slider = box.locator("input[type=range][data-name='K']")
    redrawn(box, lambda: slider.evaluate("el => { el.value = String(Math.log10(1.4)); "
                                         "el.dispatchEvent(new Event('input', {bubbles: true}));"
                                         " }"))
    assert _percent(_value(box, "os0")) > _percent(before) + 1.0
    assert _main_path(box, 0) != path
    assert not log.problems(), "\n".join(log.problems())


@pytest.mark.parametrize("name, gains", [("dead_time", [0.6, 1.3, 1.6]),
                                         ("dc_motor", [0.5, 1.2, 2.0])])
def test_live_overshoot_matches_fotools(open_page, name, gains):
    page, log = open_page(PAGES[name])
    box = _box(page)
    ref = _reference(name)
    for K in gains:
        _set_gain(page, box, K)
        for i in (0, 1):
            res = ref.spread(i, [K])
            assert bool(res.stable[0]), (name, K, i)
            shown = _percent(_value(box, f"os{i}"))
            assert shown == pytest.approx(float(res.overshoot_pct[0]), abs=TOL_POINTS), (name, K, i)
    assert not log.problems(), "\n".join(log.problems())


def test_unstable_gain_is_marked_not_drawn(open_page):
    page, log = open_page(PAGES["dead_time"])
    box = _box(page)
    ref = _reference("dead_time")
    assert not ref.spread(0, [1.9]).stable[0] and ref.spread(1, [1.9]).stable[0]
    _set_gain(page, box, 1.9)
    assert _value(box, "os0") == "unstable"
    assert _main_path(box, 0) == "" and _main_path(box, 1)
    assert "unstable at this gain" in box.locator(".fo-unstable-note").text_content()
    edge = ref.loops[0]["stable_intervals"][0][1]
    assert f"({edge:.3f}, 2]" in _value(box, "unstable0")
    assert not log.problems(), "\n".join(log.problems())


def test_typed_gain_outside_the_range_is_clamped(open_page):
    page, _ = open_page(PAGES["dead_time"])
    box = _box(page)
    _set_gain(page, box, 5)
    assert "clamped to 2" in box.locator(".fo-message").inner_text()
    assert box.locator("input[type=number][data-name='K']").input_value() == "2"


# ---- JupyterLab: the same widget, with a kernel behind it -----------------------------

_NOTEBOOK = """---
kernelspec:
  display_name: Python 3
  language: python
  name: python3
---

```{code-cell} ipython3
import fotools as fo
from fotools.paper.cases import foptd_case
fo.widgets.GainExplorer.from_cases(foptd_case("pid"), foptd_case("first_order"))
```
"""


@pytest.fixture
def gain_lab(lab_server, tmp_path):
    """JupyterLab on 127.0.0.1 (random port, no token) with a one-cell GainExplorer notebook."""
    md = tmp_path / "gain.md"
    md.write_text(_NOTEBOOK)
    with lab_server(tmp_path, md) as url:
        yield url


@pytest.mark.jupyterlab
def test_jupyterlab_runs_the_explorer_and_the_kernel_follows_the_slider(chromium, gain_lab,
                                                                         run_in_lab):
    ctx = chromium.new_context(viewport={"width": 1280, "height": 900})
    ctx.route("**/*", lambda r: r.continue_() if r.request.url.startswith(gain_lab)
              else r.abort())
    page = ctx.new_page()
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    try:
        run_in_lab(page, gain_lab, "gain.ipynb", ".fo-explorer", 1)
        box = _box(page)
        before = _value(box, "os0")
        redrawn(box, lambda: box.locator("input[type=range][data-name='K']").evaluate(
            "el => { el.value = String(Math.log10(1.3)); el.dispatchEvent(new Event('input')); }"))
        assert _value(box, "os0") != before
        # the Python observer recomputes both overshoots with fotools for the new K
        box.locator(".fo-value[data-key='kernel']").wait_for(state="attached", timeout=30000)
        kernel = [_percent(x) for x in _value(box, "kernel").split(", ")]
        assert kernel == pytest.approx([_percent(_value(box, "os0")),
                                        _percent(_value(box, "os1"))], abs=0.006)
        assert not errors, errors
    finally:
        ctx.close()
