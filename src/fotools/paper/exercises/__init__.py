"""Checked answers for the book's exercises: ``check(label, answer)``.

Each chapter's exercises are registered in a small private module
(``_carlson.py``, ``_routh.py``, ...). A registered exercise knows its worked
answer, *computed with fotools* when first needed, how to compare a student's
answer with it (numbers, arrays, transfer functions by frequency response,
sympy expressions symbolically, or a measured design criterion) and the typical
mistakes it can recognise, each with a specific hint.

:func:`check` never prints and never raises on a wrong answer or a wrong type:
it returns a :class:`CheckResult` whose ``message`` says what the answer gives
and what to look at. It raises :class:`NotAnsweredError` ("not answered yet")
only while the answer is still ``None`` or ``...``, and :class:`ValueError`
for a label that is not registered.

Examples
--------
>>> from fotools.paper import exercises
>>> exercises.check("ex-carlson-1", [4.882, 0.6]).passed
True
>>> r = exercises.check("ex-carlson-1", [0.2048, 1.667])   # eq. 6 used for both
>>> r.passed, "sign convention of eq. 8" in r.message
(False, True)
>>> exercises.check("ex-carlson-1", None)
Traceback (most recent call last):
...
fotools.paper.exercises._core.NotAnsweredError: not answered yet (ex-carlson-1)
"""

from __future__ import annotations

import difflib
from typing import NamedTuple

from . import (
    _alternatives,
    _approximation,
    _carlson,
    _comparison,
    _dc_motor,
    _dead_time,
    _fractional,
    _routh,
    _shaping,
    _single_stage,
)
from ._core import CheckResult, Exercise, Mistake, NotAnsweredError, run_check

__all__ = ["CatalogueRow", "CheckResult", "Exercise", "Mistake", "NotAnsweredError", "check",
           "exercise", "labels", "catalogue"]

_CHAPTERS = (_fractional, _carlson, _shaping, _routh, _dc_motor, _dead_time, _single_stage,
             _comparison, _approximation, _alternatives)
_REGISTRY: dict[str, Exercise] = {ex.label: ex for mod in _CHAPTERS for ex in mod.EXERCISES}


def check(label, answer) -> CheckResult:
    """Compare a student's ``answer`` to exercise ``label`` with the worked solution.

    Parameters
    ----------
    label : str
        The exercise label as printed in the book, e.g. ``"ex-carlson-1"``.
    answer : number, array_like, control.TransferFunction or sympy expression
        The student's answer; which type is expected is said in the exercise
        and in the message returned for a wrong type.

    Returns
    -------
    CheckResult
        ``passed`` (bool) and ``message``: what the answer gives, the target,
        the tolerance, and a specific hint when the answer matches a typical
        mistake. Shown as a coloured note in a notebook.

    Raises
    ------
    NotAnsweredError
        If ``answer`` is ``None`` or ``...`` (the empty answer cell).
    ValueError
        If ``label`` is not a registered exercise; the message lists them.

    Examples
    --------
    >>> print(check("ex-carlson-1", [5.0, 0.6]).message)  # doctest: +NORMALIZE_WHITESPACE
    your alphas give q = -0.6667, q = 0.25, the targets were q = -0.66, q = 0.25;
    entries 0 (counting from 0) are off (tolerance: relative 0.001).
    """
    return run_check(exercise(label), answer)


def exercise(label) -> Exercise:
    """The registered :class:`Exercise` for ``label`` (raises ValueError listing valid labels)."""
    if not isinstance(label, str) or label not in _REGISTRY:
        close = difflib.get_close_matches(str(label), labels(), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise ValueError(f"label must be one of {', '.join(labels())}; got {label!r}{hint}")
    return _REGISTRY[label]


def labels(chapter: str | None = None) -> list[str]:
    """Registered labels, in book order, optionally for one chapter (``"carlson"``)."""
    return [lab for lab, ex in _REGISTRY.items() if chapter is None or ex.chapter == chapter]


class CatalogueRow(NamedTuple):
    """One exercise as the lecturer's notes show it."""

    label: str
    chapter: str
    summary: str
    goal: str
    answer: str
    tolerance: str
    mistakes: tuple[str, ...]


def catalogue() -> list[CatalogueRow]:
    """One row per exercise, in book order: label, chapter, summary, learning goal, answer
    type, tolerance and the typical mistakes the checker recognises."""
    return [
        CatalogueRow(ex.label, ex.chapter, ex.summary, ex.goal, ex.expected_type, ex.tolerance,
                     tuple(m.description for m in ex.mistakes))
        for ex in _REGISTRY.values()
    ]
