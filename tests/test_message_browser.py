"""The explorers' clamping messages in Chromium, on the built page (issue 15).

A value out of range, typed or set with a slider, gives a message on the explorer's
message line with rounded values (no "q = 0.00007438158792232628"); a valid value clears
it. The line is a polite live region (``role="status"``) that stays in place, so a screen
reader announces each message without interrupting. ``tests/js/messages.test.mjs`` checks
the same logic against a stand-in for the DOM; this runs the real page.
"""

from __future__ import annotations

import re

import pytest
import test_browser
from conftest import PAGE_TIMEOUT_MS
from playwright.sync_api import expect
from test_browser import _explorer, _type

pytestmark = pytest.mark.browser

explorers = test_browser.explorers  # the fixture: the explorers page, loaded and drawn

#: A float printed in full: more than 6 significant digits after the leading zeros.
_LONG_FLOAT = re.compile(r"\.0*[1-9]\d{6,}")


def _message(box) -> str:
    return box.locator(".fo-message").inner_text().strip()


def _await_message(box, text: str):
    """Wait until the explorer's message line says ``text`` ("" for cleared): the line
    is updated by the control's own event handler, so this is an event, not a delay."""
    want = re.compile(r"^\s*$") if text == "" else text
    expect(box.locator(".fo-message")).to_have_text(want, timeout=PAGE_TIMEOUT_MS)


def _slide(box, name, value):
    """Move a range input to ``value`` (slider units), as dragging it would."""
    box.locator(f"input[type=range][data-name='{name}']").evaluate(
        "(el, v) => { el.value = String(v);"
        " el.dispatchEvent(new Event('input', {bubbles: true})); }", value)


@pytest.mark.parametrize("index, name, bad, message, good", [
    # ShaperExplorer: q too close to 0 (the kernel's "identity shaper" clamp, in JS)
    (1, "q", "0.00007438158792232628",
     "q = 0.00007438 is too close to 0 (identity shaper); set to 0.01", "0.5"),
    # ShaperExplorer: below the slider's range
    (1, "a", "-3.14159265358979", "a = -3.142 is below 0; clamped to 0", "1.5"),
    # LoopExplorer: above the gain range
    (2, "K", "123456789.123456", "K = 123500000 is above 100000; clamped to 100000", "300"),
    # LoopExplorer: a stage order too close to 0
    (2, "q1", "-0.000123456789", "q1 = -0.0001235 is too close to 0; set to -0.01", "0.33"),
])
def test_typed_message_is_rounded_and_clears(explorers, index, name, bad, message, good):
    page, log = explorers
    box = _explorer(page, index)
    line = box.locator(".fo-message")
    assert line.get_attribute("role") == "status" or line.get_attribute("aria-live") == "polite"
    handle = line.element_handle()
    assert _message(box) == ""
    _type(box, name, bad)
    _await_message(box, message)
    shown = _message(box)
    assert shown == message
    assert not _LONG_FLOAT.search(shown), shown
    _type(box, name, good)
    _await_message(box, "")
    assert _message(box) == "", f"the message stayed after {name} = {good}"
    # the same live region, not a new node (a new region would not be announced)
    assert line.element_handle().evaluate("(a, b) => a === b", handle)
    assert not log.problems(), "\n".join(log.problems())


def test_slider_at_zero_gives_a_message_that_the_next_move_clears(explorers):
    page, log = explorers
    box = _explorer(page, 1)  # ShaperExplorer's q slider: its middle position is q = 0
    _slide(box, "q", 0)
    _await_message(box, "q = 0 is too close to 0 (identity shaper); set to 0.01")
    assert _message(box) == "q = 0 is too close to 0 (identity shaper); set to 0.01"
    assert box.locator("input[type=number][data-name='q']").input_value() == "0.01"
    _slide(box, "q", 0.37)
    _await_message(box, "")
    assert _message(box) == ""
    assert box.locator("input[type=number][data-name='q']").input_value() == "0.37"
    assert not log.problems(), "\n".join(log.problems())
