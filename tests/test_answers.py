"""The book's answer boxes agree with fotools.paper.exercises.check (no browser, no build).

The site has no Python: an exercise whose answer is a number or an array gets an answer
box checked by ``_static/fotools-answers.js`` from the records that
``fotools.paper.exercises._web`` exports (book/_ext/fotools_answers.py embeds them). Here, for
every boxed exercise, one set of answers (the worked answer, in full and to 4
significant figures, each mistake's wrong value or a point of its band and the band's
ends, the worked answer scaled by 1.3 and 0.6, an array of the wrong length, junk,
"inf", "-inf", nothing) goes through both ``check`` and the page's
checker, run under node in one call: the verdicts must be the same, a known mistake must
get the same hint (and the page no hint that Python does not give), a gap must be told in
the same words, and what the page shows must never hold the worked answer. The page's
parser and comparisons alone are tested in tests/js/answers.test.mjs; the boxes in the
built pages and in Chromium in tests/test_answers_browser.py.
"""

from __future__ import annotations

import json
import math
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import load_script, run_node_tests

from fotools.paper import exercises as E
from fotools.paper.exercises._core import Band
from fotools.paper.exercises._web import answer_boxes, answer_record

ROOT = Path(__file__).resolve().parents[1]
RUNNER = ROOT / "tests" / "js" / "answers_node.mjs"
EXT = load_script(ROOT / "book" / "_ext" / "fotools_answers.py")
NOTEBOOK_NOTE = ("Check this one in the notebook: "
                 "<code>fo.paper.exercises.check(\"{}\", answer)</code>")

#: answers that the predicate mistakes (``Mistake.test``, not exported) recognise, so
#: that the test sees a hint the page leaves to the notebook
PREDICATE_ANSWERS = {
    # a from eq. 13 for the extremum at sqrt(w_r) = sqrt(10), alpha = 3 (q = -1/2):
    # a^2 + (alpha + 1/alpha) a + 1 - 10 = 0
    "ex-shaping-1": [[(-(3 + 1 / 3) + math.sqrt((3 + 1 / 3) ** 2 + 36)) / 2, -7.59]],
}


@pytest.fixture(scope="module")
def records():
    return answer_boxes()


@pytest.fixture(scope="module")
def boxed(records):
    return {label: r for label, r in records.items() if r["box"]}


def _text(value) -> str:
    """A Python answer as a student types it: full precision, comma separated."""
    def one(x):
        return repr(float(x)) if math.isfinite(x) else ("inf" if x > 0 else "-inf")
    return ", ".join(one(x) for x in np.ravel(np.asarray(value, dtype=float)))


def _decode(x):
    if isinstance(x, list):
        return [_decode(v) for v in x]
    return {"inf": math.inf, "-inf": -math.inf}.get(x, x)


def _in_band(band: dict, ref) -> list[float] | float:
    """A value inside a band, in the answer's form."""
    low, high = _decode(band["low"]), _decode(band["high"])
    if band["centres"] is None:
        x = low if band["closed"] else (low + 1.0 if math.isinf(high) else (low + high) / 2)
    elif band["relative"]:
        x = band["centres"][0] * (1 + (max(low, 0.0) + min(high, 1.0)) / 2)
    else:
        x = band["centres"][0] + (max(low, 0.0) + min(high, 1.0)) / 2
    return _at(band, ref, x)


def _at(band: dict, ref, x: float):
    """``x`` as the answer a band looks at (an array's other entries: the worked answer's)."""
    if band["entry"] is None:
        return x
    value = list(np.ravel(ref))
    value[band["entry"]] = x
    return value


def _cases(label: str, record: dict) -> list[tuple[object, str]]:
    """(the answer for check, the text typed in the box) for one boxed exercise."""
    ref = _decode(record["reference"])
    rounded = [float(f"{x:.4g}") for x in np.ravel(ref)]
    values = [ref, rounded if np.ndim(ref) else rounded[0]]
    for m in record["mistakes"]:
        values.append(_decode(m["wrong"]) if "wrong" in m else _in_band(m["band"], ref))
        if "band" in m and m["band"]["centres"] is None:  # its ends: open or closed
            values += [_at(m["band"], ref, _decode(m["band"][end])) for end in ("low", "high")
                       if math.isfinite(_decode(m["band"][end]))]
    values += PREDICATE_ANSWERS.get(label, [])
    arr = np.asarray(ref, dtype=float)
    if record["kind"] == "number" and math.isinf(ref):
        values += [5.0, 0.2, -1.0]
    else:
        values += [arr * 1.3, arr * 0.6]
    values.append(list(np.ravel(arr)) + [1.0] if arr.ndim else [ref, ref])  # wrong length
    cases = [(v, _text(v)) for v in values]
    cases += [(math.inf, "inf"), (-math.inf, "-inf"), ("abc", "abc"), ("", ""),
              ("0.5 rad/s", "0.5 rad/s")]
    return cases


def _run_js(node, specs: dict, cases: list[tuple[str, str]]) -> list[dict]:
    proc = subprocess.run([node, str(RUNNER)], input=json.dumps({"specs": specs, "cases": cases}),
                          capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout)


def _numbers(text: str) -> list[float]:
    return [float(x) for x in re.findall(r"(?<![\w.])[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?", text)]


#: phrases of a verdict whose numbers are not values: the indices of the entries that are
#: off, the counts of entries, the tolerance (Python's messages say them alike)
_STRUCTURE = re.compile(r"entries [\d, ]+ \(counting from 0\)|\(tolerance: [^)]*\)"
                        r"|has \d+ entries, the answer has \d+")


def _own_words(message: str, hint: str | None, record: dict) -> str:
    """What the page itself says in a verdict: without the mistake's hint (Python's), the
    exercise's own words and the structural phrases."""
    for words in (hint, record["what"], record["expected"]):
        message = message.replace(words or "\0", "")
    return _STRUCTURE.sub("", message)


def test_the_page_and_check_agree_on_every_boxed_exercise(node, boxed):
    python, typed = [], []
    for label, record in boxed.items():
        for value, text in _cases(label, record):
            python.append((label, value))
            typed.append((label, text))
    results = _run_js(node, boxed, typed)
    assert len(results) == len(typed) >= 10 * len(boxed)
    for (label, value), (_, text), js in zip(python, typed, results, strict=True):
        where = f"{label}, typed {text!r}: page {js}"
        assert "error" not in js, where  # bad input never throws in the page
        ex, record = E.exercise(label), boxed[label]
        py = E.check(label, value)
        where += f", check: {py.message!r}"
        assert js["passed"] is py.passed, where
        exported = [m["hint"] for m in record["mistakes"]]
        hint = next((m.hint for m in ex.mistakes if m.hint in py.message), None)
        if hint in exported:
            assert js["hint"] == hint and js["message"] == f"not yet. {hint}", where
        else:  # no hint, or one the page leaves to the notebook (said in the box)
            assert js["hint"] is None, where
            assert hint is None or record["notebook_hints"], where
        if py.passed:
            assert js["message"] == ("correct: matches the worked solution "
                                     f"(tolerance: {ex.tolerance})."), where
        elif js["message"].startswith("not yet: this exercise expects"):  # not an answer
            want = js["message"].removeprefix("not yet: ").split(";")[0]
            assert py.message.startswith(want + ";") or py.message.startswith(want + ","), where
        elif js["hint"] is None and hint is None:  # the same gap words
            gap = js["message"].removeprefix("not yet: ").split(" (tolerance")[0].rstrip(".")
            assert gap in py.message, where
        if not py.passed:  # the page never shows the worked answer (its own words)
            for x in _numbers(_own_words(js["message"], js["hint"], record)):
                leaks = [r for r in np.ravel(_decode(record["reference"]))
                         if math.isfinite(r) and math.isclose(x, r, rel_tol=5e-4)]
                assert not leaks or x in _numbers(text), f"{where}: tells {leaks}"


def test_every_exercise_of_every_chapter_is_boxed_or_sent_to_the_notebook(records):
    printed = [lab for md in sorted((ROOT / "book").glob("*.md"))
               for lab in re.findall(r"^:label:\s*(ex-[\w-]+)", md.read_text(), flags=re.M)]
    assert printed and set(printed) == set(records) == set(E.labels())
    for label in printed:
        record = records[label]
        if record["box"]:
            html = EXT.box_html(label, record)
            assert f'<label for="fo-answer-{label}-input">' in html
            assert '<input type="text"' in html and ">Check</button>" in html
            assert 'aria-live="polite"' in html
        else:
            html = EXT.note_html(label, record)
            assert NOTEBOOK_NOTE.format(label) in html and "<input" not in html
        assert "http" not in html  # no link out of the page


def test_which_exercises_have_boxes(records):
    """The numeric kinds have boxes, nothing else; ex-shaping-1's last hint is a Python
    predicate (the measured peak of the student's shaper), so its box says that some
    hints are only in the notebook."""
    boxed = {lab for lab, r in records.items() if r["box"]}
    assert boxed == {lab for lab in E.labels() if E.exercise(lab).kind in ("number", "array")}
    assert {lab for lab in boxed if records[lab]["notebook_hints"]} == {"ex-shaping-1"}
    assert "Some hints for this exercise are only in the notebook" in EXT.box_html(
        "ex-shaping-1", records["ex-shaping-1"])
    assert "only in the notebook" not in EXT.box_html("ex-carlson-1", records["ex-carlson-1"])
    for lab, r in records.items():  # every value and band mistake of a box is exported
        if r["box"]:
            ex = E.exercise(lab)
            kept = [m.hint for m in ex.mistakes if m.test is None]
            assert [m["hint"] for m in r["mistakes"]] == kept[:len(r["mistakes"])]
            assert r["notebook_hints"] == (len(r["mistakes"]) < len(ex.mistakes))


def test_the_records_are_plain_json_and_the_box_shows_no_answer(boxed):
    text = EXT.data_html(boxed)
    assert text.startswith('<script type="application/json" id="fo-answers-data">')
    body = text.split(">", 1)[1].rsplit("</script>", 1)[0]
    assert "<" not in body and json.loads(body) == boxed  # no </script> inside, round trip
    assert boxed["ex-dc-5"]["reference"] == "inf"  # JSON has no infinity
    for label, record in boxed.items():
        html = EXT.box_html(label, record)
        shown = re.sub(r"<[^>]+>", " ", html).replace(record["what"], "").replace(label, "")
        for x in _numbers(shown):
            assert not any(math.isclose(x, r, rel_tol=5e-4)
                           for r in np.ravel(_decode(record["reference"])) if math.isfinite(r)), \
                f"{label}: the box shows {x}"


def test_a_predicate_mistake_stops_the_export_where_it_stands():
    ex = E.Exercise("ex-x-1", "x", "s", "g", "number", lambda: 2.0, "x", mistakes=[
        E.Mistake("a", "Hint a.", wrong=lambda: 3.0),
        E.Mistake("b", "Hint b.", test=lambda x: x > 10),
        E.Mistake("c", "Hint c.", wrong=lambda: 20.0),  # shadowed by b for 20: not exported
    ])
    record = answer_record(ex)
    assert [m["hint"] for m in record["mistakes"]] == ["Hint a."] and record["notebook_hints"]
    custom = E.Exercise("ex-x-2", "x", "s", "g", "custom", lambda: 1.0, "x",
                        evaluate=lambda a: None, expected="a real number (int or float)")
    assert answer_record(custom) == {"box": False, "why": "its answer is measured in Python"}


def test_mistakes_take_one_kind_of_test_and_bands_are_checked():
    with pytest.raises(ValueError, match="one of wrong, test or band; got wrong and band"):
        E.Mistake("m", "h", wrong=lambda: 1.0, band=Band(high=1.0))
    with pytest.raises(ValueError, match="low must not exceed high; got low=2, high=1"):
        Band(low=2, high=1)
    with pytest.raises(ValueError, match="relative=True needs centres"):
        Band(high=1, relative=True)


def test_answer_checker_under_node(node):
    run_node_tests(node, "answers.test.mjs")
