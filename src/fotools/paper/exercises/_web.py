"""The exercises as plain data for the book's static pages (private).

The site has no Python behind its pages, so an exercise whose answer is one number
or an array of numbers gets an answer box checked in the browser by
``_static/fotools-answers.js``; ``book/_ext/fotools_answers.py`` calls
:func:`answer_boxes` at build time and embeds each page's records. The records are
the registered :class:`~fotools.paper.exercises.Exercise` objects themselves (worked
answer, tolerance, each mistake's wrong value or band), so the page and
:func:`fotools.paper.exercises.check` cannot disagree.

What gets a box
---------------
Exercises of kind ``"number"`` and ``"array"`` with a real worked answer. A
``"custom"`` exercise decides with its Python ``evaluate`` (a design measured by
simulation, poles in any order, a worded answer), so none is checked identically
on a page; they, and the ``"tf"`` and ``"sympy"`` ones, get a note that points
to the notebook instead.

A mistake is exported when it is a wrong value (``Mistake.wrong``) or a band
(``Mistake.band``), in the order :func:`~fotools.paper.exercises._core.run_check` tries
them. A mistake given as a Python predicate (``Mistake.test``) cannot be: the
export stops there, so the page never gives a hint other than the notebook's, and
the record says ``"notebook_hints": true`` (the box then says that some hints are
only in the notebook).

Numbers are JSON numbers; the infinities, which JSON lacks, are the strings
``"inf"`` and ``"-inf"``.
"""

from __future__ import annotations

import math

import numpy as np

from ._core import Exercise, mistake_data

__all__ = ["answer_boxes", "answer_record"]

BOXED_KINDS = ("number", "array")
"""Exercise kinds whose answers the pages check."""

_NOT_BOXED = {
    "tf": "its answer is a transfer function",
    "sympy": "its answer is a sympy expression",
    "custom": "its answer is measured in Python",
}


def answer_boxes() -> dict[str, dict]:
    """One record per registered exercise, in book order (see :func:`answer_record`)."""
    from . import _REGISTRY

    return {label: answer_record(ex) for label, ex in _REGISTRY.items()}


def answer_record(ex: Exercise) -> dict:
    """What the page needs for exercise ``ex``, as JSON-ready data.

    Parameters
    ----------
    ex : Exercise
        A registered exercise.

    Returns
    -------
    dict
        ``{"box": False, "why": ...}`` for an exercise checked in the notebook only;
        else ``{"box": True, ...}`` with ``kind``, ``what`` (what the answer is
        called), ``expected`` (the answer type in words, with the exercise's
        ``answer_hint``), ``reference`` (a number, or a flat list), ``shape``,
        ``rtol``, ``atol``, ``tolerance`` (in words), ``mistakes`` (each a ``hint``
        and either ``wrong``, a value like ``reference``, or ``band``, a
        :meth:`~fotools.paper.exercises._core.Band.resolve` record) and
        ``notebook_hints``.
    """
    if ex.kind not in BOXED_KINDS:
        return {"box": False, "why": _NOT_BOXED[ex.kind]}
    ref = np.asarray(ex.solution())
    if np.iscomplexobj(ref):
        return {"box": False, "why": "its answer is complex"}
    mistakes, notebook_hints = [], False
    for m in ex.mistakes:
        item = _mistake_record(ex, m)
        if item is None:  # a predicate: the page stops here (see the module docstring)
            notebook_hints = True
            break
        mistakes.append(item)
    expected = ex.expected_type + (f", {ex.answer_hint}" if ex.answer_hint else "")
    return {
        "box": True, "kind": ex.kind, "what": ex.what, "expected": expected,
        "reference": _values(ref), "shape": list(ref.shape),
        "rtol": float(ex.rtol), "atol": float(ex.atol), "tolerance": ex.tolerance,
        "mistakes": mistakes, "notebook_hints": notebook_hints,
    }


def _mistake_record(ex: Exercise, m) -> dict | None:
    if m.band is not None:
        band = mistake_data(ex, m)
        return {"hint": m.hint, "band": {**band, "low": _number(band["low"]),
                                          "high": _number(band["high"])}}
    if m.wrong is None:
        return None
    wrong = np.asarray(mistake_data(ex, m))
    if np.iscomplexobj(wrong) or not np.issubdtype(wrong.dtype, np.number):
        return None
    return {"hint": m.hint, "wrong": _values(wrong), "shape": list(wrong.shape)}


def _values(arr: np.ndarray):
    """A number for a 0-d array, else the flat list of its entries."""
    flat = [_number(x) for x in np.ravel(arr)]
    return flat[0] if arr.ndim == 0 else flat


def _number(x) -> float | str:
    x = float(x)
    if math.isnan(x):
        raise ValueError(f"an exercise's number must not be nan; got x={x!r}")
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return x
