"""Live explorers for the book: anywidgets that redraw in the browser, with or without a kernel.

Each explorer is an :class:`anywidget.AnyWidget`. Its front end is a
self-contained ES module (no imports; see :mod:`fotools.widgets._esm`) that
draws SVG, so it stays live on the static site where no kernel runs. Python
describes, the page evaluates: a loop travels as its list of factors
(:func:`describe`), which ``fomath.js``, one evaluator of the product, multiplies
out at each frequency; the page adds the factors its sliders move. A discrete
grid (Carlson's m/p and n) travels as values computed with fotools. The gain
explorer's step responses come from ``simulate.js`` (on ``linalg.js``); the
controls and SVG helpers from ``ui.js``. ``tests/js`` checks them against fotools
on shared vectors.

A chapter embeds one in one line::

    fo.widgets.CarlsonExplorer(q=0.5, n=2)
"""

from ._describe import describe
from .carlson import CarlsonExplorer, fraction_grid
from .gain import GAIN_LIMITS, GainExplorer, GainNumbers
from .loop import LOOP_LIMITS, LoopExplorer, LoopNumbers, Stage
from .shaper import SHAPER_LIMITS, ShaperExplorer

__all__ = [
    "CarlsonExplorer",
    "ShaperExplorer",
    "LoopExplorer",
    "Stage",
    "LoopNumbers",
    "fraction_grid",
    "SHAPER_LIMITS",
    "LOOP_LIMITS",
    "GainExplorer",
    "GainNumbers",
    "GAIN_LIMITS",
    "describe",
]
