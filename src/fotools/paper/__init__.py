"""The book's own content, built on the core: the paper's two case studies, the ledger, the
robustness study, the exercises and the chapters' glue.

The core (``import fotools``) never imports this subpackage; it imports the core. Each
module is one part of the book:

- :mod:`fotools.paper.cases`: the DC motor under PI control and the dead-time plant under
  PID (Section III, eq. 17-24, Fig. 1-4), as tested data;
- :mod:`fotools.paper.ledger`: every equation, figure and numerical claim of the paper,
  checked, as rows of data that the ledger chapter renders;
- :mod:`fotools.paper.robustness`: whether the paper's verdicts survive every rational
  realisation of its fractional operators;
- :mod:`fotools.paper.exercises`: the checked answers of the book's exercises;
- :mod:`fotools.paper.book`: ``glue``, the chapters' way to pass a computed number to their
  text.

Examples
--------
>>> from fotools.paper import cases
>>> pid = cases.foptd_controller()  # the paper's PID for the dead-time plant
>>> [float(c) for c in pid.num[0][0]]
[0.149, 0.364, 0.22]
"""

from . import book, cases, exercises, ledger, robustness

__all__ = ["book", "cases", "exercises", "ledger", "robustness"]
