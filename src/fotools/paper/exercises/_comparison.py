"""Exercises of the chapter comparing shaper designs (book/comparison.md)."""

from __future__ import annotations

import numpy as np

from ._api import FO
from ._core import Exercise, Mistake

__all__ = ["EXERCISES"]

Q2, BAND2, CHECK2, TOL2_DEG = -0.8, (1e-3, 1e3), (0.1, 10.0), 1.0  # ex-comparison-2


def _fo():
    return FO


def _dead_time_design(*, wgc_factor: float, stages: int = 3):
    """fotools.flat_phase for the dead-time case at wgc_factor times the paper's crossover."""
    fo = _fo()
    case = fo.paper.cases.foptd_case("exact")
    return fo.flat_phase(fo.foptd(), fo.paper.cases.foptd_controller(), wgc=case.wgc * wgc_factor,
                         pm_deg=case.pm_deg, stages=stages, warn=False)


def _half_spread() -> float:
    return float(_dead_time_design(wgc_factor=0.5).spread.spread_pct)


def _oustaloup_order() -> int:
    """Smallest order N whose Oustaloup filter of s^Q2 stays within TOL2_DEG on CHECK2."""
    fo = _fo()
    w = np.geomspace(*CHECK2, 801)
    for n in range(1, 31):
        H = fo.approximations.oustaloup_zpk(Q2, w_low=BAND2[0], w_high=BAND2[1], order=n)
        if np.max(np.abs(np.degrees(np.angle(H.response(w))) - 90 * Q2)) < TOL2_DEG:
            return n
    raise RuntimeError("no Oustaloup order up to 30 meets the tolerance")  # pragma: no cover


def _overshoots() -> np.ndarray:
    """[Bode's ideal overshoot at the case's margin, 3-stage design overshoot at nominal gain]."""
    fo = _fo()
    case = fo.paper.cases.foptd_case("exact")
    d3 = _dead_time_design(wgc_factor=1.0)
    nominal = int(np.argmin(np.abs(np.asarray(d3.spread.gains) - 1.0)))
    return np.array([fo.bodeideal.ideal_overshoot_pct((180.0 - case.pm_deg) / 90.0),
                     d3.spread.overshoot_pct[nominal]])


EXERCISES = [
    Exercise(
        label="ex-comparison-1",
        chapter="comparison",
        summary="Redesign the dead-time loop with three stages at half the paper's crossover "
                "and the same margin; give the overshoot spread (percentage points) over "
                "0.5x-2x gain.",
        goal="See that where the flat band sits matters: placed so that it covers the "
             "crossovers of the whole gain range, the flat phase keeps the overshoot nearly "
             "constant.",
        kind="number",
        what="the overshoot spread in points",
        reference=_half_spread,
        rtol=0.05,
        atol=0.2,
        mistakes=[
            Mistake("designed at the paper's crossover instead of half of it",
                    "That is the three-stage design at the paper's own crossover; redesign at "
                    "half of it.",
                    wrong=lambda: float(_dead_time_design(wgc_factor=1.0).spread.spread_pct)),
        ],
    ),
    Exercise(
        label="ex-comparison-2",
        chapter="comparison",
        summary=f"How many zero-pole pairs does Oustaloup's filter need for s^{Q2:g} to stay "
                f"within {TOL2_DEG:g} degree of {90 * Q2:g} degrees over "
                f"[{CHECK2[0]:g}, {CHECK2[1]:g}] rad/s, with band [{BAND2[0]:g}, {BAND2[1]:g}] "
                "rad/s?",
        goal="Relate Oustaloup's order N to the filter size (2N + 1 zero-pole pairs) and to "
             "the ripple of its phase.",
        kind="number",
        what="the number of zero-pole pairs",
        reference=lambda: float(2 * _oustaloup_order() + 1),
        atol=1e-9,
        rtol=0.0,
        answer_hint="an integer",
        mistakes=[
            Mistake("gave the order N instead of the number of pairs 2N + 1",
                    "That is Oustaloup's order N; the filter has 2N + 1 zero-pole pairs.",
                    wrong=lambda: float(_oustaloup_order())),
        ],
    ),
    Exercise(
        label="ex-comparison-3",
        chapter="comparison",
        summary="Give [overshoot of Bode's ideal loop with the dead-time case's margin, "
                "overshoot of the three-stage design at the nominal gain], both in percent.",
        goal="Use Bode's ideal loop as the benchmark: a perfectly flat phase fixes the "
             "overshoot by the margin alone.",
        kind="array",
        what="[ideal overshoot in %, design overshoot in %]",
        reference=_overshoots,
        rtol=0.01,
        atol=0.2,
        mistakes=[
            Mistake("gave the design's overshoot spread instead of its nominal overshoot",
                    "Your second number is the design's overshoot *spread*; the exercise asks "
                    "for its overshoot at the nominal gain (K = 1).",
                    wrong=lambda: _overshoots() * [1, 0] + [0, float(
                        _dead_time_design(wgc_factor=1.0).spread.spread_pct)]),
            Mistake("gave the two overshoots as fractions instead of percent",
                    "Give the overshoots in percent, not as fractions.",
                    wrong=lambda: _overshoots() / 100),
        ],
    ),
]
