"""Answer boxes after the exercises, checked in the page (the site has no Python).

A local Sphinx extension (``_config.yml``, ``sphinx: local_extensions``). At
``doctree-resolved`` it looks up every exercise of the page (sphinx-exercise's
nodes, by their ``:label:``) in ``fotools.paper.exercises`` and writes, right after the
exercise and so before its folded solution:

* for an exercise whose answer is a number or an array of numbers, an answer box:
  a labelled text input, a Check button and a polite live output (``aria-live``),
  which ``_static/fotools-answers.js`` wires; the box is ``hidden`` until that
  script runs, and a ``<noscript>`` line points to the notebook;
* for any other exercise (a transfer function, a sympy expression, a design
  measured in Python), a one-line note saying how to check it in the notebook.

The page's records (``fotools.paper.exercises._web.answer_boxes``: worked answer,
tolerance, the mistakes' wrong values and bands, all from the registered
exercises) are embedded once per page as ``<script type="application/json"
id="fo-answers-data">``. The box shows only what the script says (correct / not
yet, a mistake's hint, the gap words), never the worked answer. jupyter-book adds
every ``.js`` of the book's ``_static/`` to every page, so the script needs no
registration here; ``_static/print.css`` leaves the boxes off paper.

An exercise in a page that is not registered in ``fotools.paper.exercises`` is logged as a
warning (tests/test_exercises.py fails on it first).
"""

from __future__ import annotations

import functools
import json
from html import escape

from docutils import nodes
from sphinx.util import logging

__all__ = ["setup", "box_html", "note_html", "data_html", "DATA_ID"]

DATA_ID = "fo-answers-data"
"""``id`` of the page's ``<script type="application/json">`` with the records."""

_log = logging.getLogger(__name__)


@functools.cache
def _records() -> dict:
    """Every exercise's record, computed once per build (the worked answers take ~10 s)."""
    from fotools.paper.exercises._web import answer_boxes

    return answer_boxes()


def _call(label: str) -> str:
    return f'<code>fo.paper.exercises.check("{escape(label)}", answer)</code>'


def _format_words(record: dict) -> str:
    if record["kind"] == "number":
        return "One number, such as 2.5, -1e-3 or inf."
    n = 1
    for k in record["shape"]:
        n *= k
    return f"{n} numbers, separated by commas or spaces."


def box_html(label: str, record: dict) -> str:
    """The answer box of a boxed exercise (``record["box"]`` is true).

    Parameters
    ----------
    label : str
        The exercise's label, e.g. ``"ex-carlson-1"``.
    record : dict
        Its record from ``fotools.paper.exercises._web.answer_record``.
    """
    if not record.get("box"):
        raise ValueError(f"record must be that of a boxed exercise; got {record!r} for {label!r}")
    base = f"fo-answer-{escape(label)}"
    more = (f'<p class="fo-answer-note">Some hints for this exercise are only in the notebook: '
            f"{_call(label)}.</p>") if record["notebook_hints"] else ""
    return (
        f'<div class="fo-answer" data-label="{escape(label)}" hidden>\n'
        f'<label for="{base}-input">Your answer: {escape(record["what"])}</label>\n'
        f'<p class="fo-answer-format" id="{base}-format">{_format_words(record)}</p>\n'
        '<div class="fo-answer-row">'
        f'<input type="text" id="{base}-input" aria-describedby="{base}-format" '
        'autocomplete="off" autocapitalize="off" spellcheck="false">'
        '<button type="button">Check</button></div>\n'
        f'<p class="fo-answer-result" id="{base}-result" aria-live="polite"></p>\n'
        f"{more}</div>\n"
        f'<noscript><p class="fo-answer-note">Check this one in the notebook: '
        f"{_call(label)}.</p></noscript>\n"
    )


def note_html(label: str, record: dict) -> str:
    """The note for an exercise checked in the notebook only (``record["box"]`` is false)."""
    return (f'<p class="fo-answer-note" data-label="{escape(label)}">Check this one in the '
            f"notebook: {_call(label)} ({escape(record['why'])}).</p>\n")


def data_html(records: dict) -> str:
    """The page's records as a JSON script element (``<``, ``>`` and ``&`` escaped)."""
    text = json.dumps(records, allow_nan=False, separators=(",", ":"))
    text = text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")
    return f'<script type="application/json" id="{DATA_ID}">{text}</script>\n'


def _add_boxes(app, doctree, docname):
    from sphinx_exercise.nodes import exercise_enumerable_node, exercise_node

    on_page = {}
    for node in list(doctree.findall(lambda n: isinstance(
            n, exercise_enumerable_node | exercise_node))):
        label = node.get("label", "")
        record = _records().get(label)
        if record is None:
            _log.warning(f"{docname}: exercise {label!r} is not registered in "
                         "fotools.paper.exercises; "
                         "it gets no answer box")
            continue
        html = box_html(label, record) if record["box"] else note_html(label, record)
        node.parent.insert(node.parent.index(node) + 1, nodes.raw("", html, format="html"))
        if record["box"]:
            on_page[label] = record
    if on_page:
        doctree.append(nodes.raw("", data_html(on_page), format="html"))


def setup(app):
    app.connect("doctree-resolved", _add_boxes)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
