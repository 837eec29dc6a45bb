"""The exercises' answer boxes on the built site, and in headless Chromium.

book/_ext/fotools_answers.py writes a box after each exercise whose answer is numeric
(a note pointing to the notebook after every other one), before the folded solution;
_static/fotools-answers.js checks what is typed. tests/test_answers.py compares that
checker with fotools.paper.exercises.check on every boxed exercise; here the real page:

* the built HTML: every exercise of every chapter is followed by its box or its note,
  then by its solution, and the page embeds the records of exactly its boxes;
* in Chromium (ex-routh-1, K_m): the worked answer, typed as a student rounds it, shows
  "correct"; a typical mistake's value shows that mistake's hint, word for word; junk
  shows what is expected; the output is one polite live region that never shows the
  worked answer, and the solution stays folded;
* the box's input and button are at least 24 x 24 px and fit a 390 px phone, a long
  message included; axe finds no serious violation with messages shown, in the light
  and the dark mode.
"""

from __future__ import annotations

import json

import pytest
from bs4 import BeautifulSoup
from conftest import toc_pages
from test_pages import COLOUR_RULES, _axe, _no_serious

from fotools.paper import exercises as E

pytestmark = pytest.mark.browser

PAGE, LABEL = "book/routh.html", "ex-routh-1"
CHAPTERS = [f"{p}.html" for p in toc_pages()]


def _four(x: float) -> str:
    """A number as a student types it: 4 significant figures."""
    return f"{x:.4g}"


def _box(page, label=LABEL):
    return page.locator(f'.fo-answer[data-label="{label}"]')


def _check(page, label, text, *, enter=False):
    """Type ``text`` in the box of ``label``, press Check (or Enter); return the verdict
    once the output has changed."""
    box = _box(page, label)
    output = box.locator(".fo-answer-result")
    before = output.inner_text()
    box.locator("input").fill(text)
    if enter:
        box.locator("input").press("Enter")
    else:
        box.get_by_role("button", name="Check").click()
    output.evaluate("""(el, before) => new Promise(done => {
        if (el.textContent !== before) return done();
        new MutationObserver((_, obs) => { obs.disconnect(); done(); })
          .observe(el, {childList: true, characterData: true, subtree: true});
    })""", before)
    return output.inner_text().strip()


def _open_settled(open_page, path=PAGE, **kw):
    page, log = open_page(path, **kw)
    page.wait_for_selector(f'.fo-answer[data-label="{LABEL}"]:not([hidden])')
    return page, log


@pytest.mark.parametrize("path", CHAPTERS)
def test_every_exercise_has_its_box_or_note_before_its_solution(site_html, path):
    soup = BeautifulSoup((site_html / path).read_text(encoding="utf-8"), "html.parser")
    exercises = soup.select("div.exercise")
    data = soup.select_one("script#fo-answers-data")
    boxed = []
    for ex in exercises:
        label = ex["id"]
        after = ex.find_next_sibling()
        if "fo-answer" in after.get("class", []):
            boxed.append(label)
            assert after["data-label"] == label and after.has_attr("hidden")  # until the JS
            assert after.select_one(f'label[for="fo-answer-{label}-input"]').get_text().strip()
            assert after.select_one('p.fo-answer-result[aria-live="polite"]') is not None
            after = after.find_next_sibling()
            assert after.name == "noscript", path
        else:
            assert "fo-answer-note" in after.get("class", []), f"{path}: {label} has neither"
            assert f'fo.paper.exercises.check("{label}", answer)' in after.get_text()
        assert "solution" in after.find_next_sibling()["class"], f"{path}: {label}"
        kind = E.exercise(label).kind
        assert (label in boxed) == (kind in ("number", "array")), f"{label} ({kind})"
    if boxed:
        assert list(json.loads(data.string)) == boxed
    else:
        assert data is None, path


def test_typing_the_answer_a_mistake_and_junk(open_page):
    page, log = _open_settled(open_page)
    ex = E.exercise(LABEL)
    ref = float(ex.solution())
    digits = {_four(ref), f"{ref:.3g}", f"{ref:.2f}"}
    box = _box(page)
    output = box.locator(".fo-answer-result")
    assert output.get_attribute("aria-live") == "polite"
    region = output.element_handle()
    field = page.get_by_label(f"Your answer: {ex.what}", exact=True)
    assert field.get_attribute("id") == f"fo-answer-{LABEL}-input" and field.is_visible()

    said = _check(page, LABEL, _four(ref))
    assert said == f"correct: matches the worked solution (tolerance: {ex.tolerance}).", said
    assert output.get_attribute("data-state") == "correct"
    for i, m in enumerate(ex.mistakes):  # each mistake's own value, as typed
        said = _check(page, LABEL, _four(float(m.wrong())), enter=i % 2 == 1)
        assert said == f"not yet. {m.hint}", said
    said = _check(page, LABEL, "about twenty")
    assert said.startswith(f"not yet: this exercise expects {ex.what} as a real number"), said
    said = _check(page, LABEL, _four(ref * 1.5))
    assert said == f"not yet: that is too large (tolerance: {ex.tolerance}).", said
    assert output.get_attribute("data-state") == "not-yet"
    assert output.element_handle().evaluate("(a, b) => a === b", region)  # the same region
    shown = box.inner_text()
    assert not any(d in shown for d in digits if d not in _four(ref * 1.5)), shown

    solution = page.locator(f'div.solution:has(a[href="#{LABEL}"])')
    assert "toggle-hidden" in solution.get_attribute("class").split()
    assert not solution.locator("section#solution-content").is_visible()
    note = page.locator('.fo-answer-note[data-label="ex-routh-3"]')
    assert note.is_visible()
    assert 'fo.paper.exercises.check("ex-routh-3", answer)' in note.inner_text()
    assert not log.problems(), "\n".join(log.problems())


@pytest.mark.parametrize("width", [390, 1280])
def test_targets_are_large_and_the_box_fits_a_phone(open_page, width):
    page, log = _open_settled(open_page, width=width)
    _check(page, LABEL, "x" * 60 + " " + "y" * 60)  # a long message, with a long word
    box = _box(page)
    box.scroll_into_view_if_needed()
    for part in ("input", "button"):
        r = box.locator(part).bounding_box()
        assert r["width"] >= 24 and r["height"] >= 24, f"{part} at {width}px: {r}"
        assert r["x"] >= 0 and r["x"] + r["width"] <= width, f"{part} at {width}px: {r}"
    wide = page.evaluate("() => document.documentElement.scrollWidth - window.innerWidth")
    assert wide <= 1, f"{PAGE} scrolls sideways by {wide}px at {width}px with a message shown"
    over = box.evaluate("el => el.scrollWidth - el.clientWidth")
    assert over <= 1, f"the box overflows by {over}px at {width}px"
    assert not log.problems(), "\n".join(log.problems())


def test_axe_passes_with_messages_shown_in_light_and_dark(open_page):
    page, log = _open_settled(open_page, width=390)
    ref = float(E.exercise(LABEL).solution())
    _check(page, LABEL, _four(ref))             # correct
    _check(page, "ex-routh-2", "7")             # not yet
    page.locator(f'#fo-answer-{LABEL}-input').focus()
    _no_serious(_axe(page), PAGE, "light, messages shown")
    page.emulate_media(color_scheme="dark")
    page.wait_for_function("document.documentElement.dataset.theme === 'dark'", timeout=5000)
    _no_serious(_axe(page, only=COLOUR_RULES), PAGE, "dark, messages shown")
    assert not log.problems(), "\n".join(log.problems())


def test_on_paper_and_without_javascript(chromium, site_url):
    """Printed (make pdf, print.css), a page shows no box and no note; without JavaScript
    the box stays hidden and its <noscript> line sends the reader to the notebook."""
    ctx = chromium.new_context(viewport={"width": 1280, "height": 900})
    try:
        page = ctx.new_page()
        page.goto(f"{site_url}/{PAGE}", wait_until="load")
        page.wait_for_selector(f'.fo-answer[data-label="{LABEL}"]:not([hidden])')
        page.emulate_media(media="print")
        shown = page.evaluate("""() => [...document.querySelectorAll('.fo-answer, .fo-answer-note')]
            .filter(e => getComputedStyle(e).display !== 'none').length""")
        assert shown == 0, f"{shown} answer boxes or notes are printed"
        assert page.locator(f"#{LABEL}").is_visible()  # the exercise itself is printed
    finally:
        ctx.close()
    ctx = chromium.new_context(java_script_enabled=False)
    try:
        page = ctx.new_page()
        page.goto(f"{site_url}/{PAGE}", wait_until="load")
        assert not _box(page).is_visible()
        note = page.locator(f'.fo-answer[data-label="{LABEL}"] + noscript .fo-answer-note')
        assert note.is_visible()
        assert f'fo.paper.exercises.check("{LABEL}", answer)' in note.inner_text()
    finally:
        ctx.close()
