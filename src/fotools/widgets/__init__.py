"""Live explorers for the book: anywidgets that redraw in the browser, with or without a kernel.

Each explorer is an :class:`anywidget.AnyWidget`. Its front end is a
self-contained ES module (no imports; see :mod:`fotools.widgets._esm`) that
draws SVG from closed-form complex responses, so it stays live on the static
site where no kernel runs. The math lives in ``fomath.js``, a port of the
fotools formulas that ``tests/js`` checks against fotools on shared vectors; the
gain explorer's step responses in ``simulate.js`` (on ``linalg.js``); the
controls and SVG helpers in ``ui.js``.

A chapter embeds one in one line::

    fo.widgets.CarlsonExplorer(q=0.5, n=2)
"""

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
]
