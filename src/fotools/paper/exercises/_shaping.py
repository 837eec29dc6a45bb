"""Exercises of the chapter "Shaping the phase" (book/shaping.md, eq. 9-13).

All four (ex-shaping-1 to -4, the last a design) are printed in the chapter's Exercises
section.
"""

from __future__ import annotations

from fractions import Fraction

import control as ct
import numpy as np
import sympy as sp
from scipy.optimize import brentq, minimize_scalar

from ._api import FO
from ._core import Exercise, Measure, Mistake

__all__ = ["EXERCISES"]

Q1, WR1 = -0.5, 10.0     # ex-shaping-1: order and extremum frequency (rad/s)
Q3, A3 = -0.99, 58.0     # ex-shaping-3: G_ph3 of eq. 21
Q = Fraction(1, 3)       # ex-shaping-4: the order of the paper's G_ph1 (alpha = 0.5)
WR3 = 5.0                # ex-shaping-4: the design target, rad/s
PEAK_RTOL = 0.02         # ex-shaping-4: the peak may sit within 2 % of WR3


def _fo():
    return FO


def _corners(sys: ct.TransferFunction) -> tuple[float, float]:
    """(|zero|, |pole|) of a first-order transfer function."""
    return float(abs(sys.zeros()[0])), float(abs(sys.poles()[0]))


def _peak(sys: ct.TransferFunction) -> tuple[float, float]:
    """(frequency in rad/s, phase in degrees) of the phase extremum of a lead/lag, measured."""
    z, p = _corners(sys)
    lo, hi = np.log(min(z, p)) - 1.0, np.log(max(z, p)) + 1.0
    sign = 1.0 if p > z else -1.0  # lead: phase maximum; lag: minimum
    res = minimize_scalar(lambda u: -sign * np.angle(sys(1j * np.exp(u))), bounds=(lo, hi),
                          method="bounded", options={"xatol": 1e-10})
    w = float(np.exp(res.x))
    return w, float(np.degrees(np.angle(sys(1j * w))))


def _a_for_peak(q, wr: float) -> float:
    """The shift a >= 0 that puts the extremum of K(s + a)**q (eq. 11) at wr, found numerically
    from the measured extremum of fotools.shifted_shaper."""
    shaper = _fo().shifted_shaper
    return float(brentq(lambda a: _peak(shaper(q, a))[0] - wr, 0.0, 10 * wr**2, xtol=1e-12))


def _a_and_peak() -> np.ndarray:
    a = _a_for_peak(Q1, WR1)
    return np.array([a, _peak(_fo().shifted_shaper(Q1, a))[1]])


def _describe_a_peak(v) -> str:
    a = float(v[0])
    if a < 0:
        return f"your a = {a:.4g} is negative (eq. 11 needs a >= 0)"
    w, ph = _peak(_fo().shifted_shaper(Q1, a))
    mine = float(v[1])
    same = "is" if abs(mine - ph) <= 2e-3 * abs(ph) else "is not"
    # the phase at the student's own extremum is not printed: with the right a, it would
    # be the answer's second entry
    return (f"your a puts the extremum at w = {w:.4g} rad/s, and your peak phase of "
            f"{mine:.4g} degrees {same} the phase there")


def _offset_peak_limit():
    """lim_{a -> oo} of eq. 10, w_r = sqrt((alpha + a)/(alpha (1 + alpha a))), by sympy."""
    al, a = sp.symbols("alpha a", positive=True)
    return sp.limit(sp.sqrt((al + a) / (al * (1 + al * a))), a, sp.oo)


def _gph3() -> np.ndarray:
    fo = _fo()
    w, ph = _peak(fo.shifted_shaper(Q3, A3))
    exact = np.degrees(fo.FractionalFactor(Q3, a=A3).phase_rad(np.array([w]))[0])
    return np.array([w, ph, exact])


def _first_order(sys: ct.TransferFunction) -> str:
    """'' if sys is a stable, minimum-phase lead/lag with one zero and one pole, else why not."""
    n_z, n_p = len(sys.zeros()), len(sys.poles())
    if (n_z, n_p) != (1, 1):
        return f"a first-order shaper has one zero and one pole; yours has {n_z} and {n_p}."
    z, p = sys.zeros()[0], sys.poles()[0]
    if np.real(p) >= 0 or np.real(z) >= 0:
        return "your shaper has a zero or pole in the closed right half-plane (or at 0); " \
               "a phase shaper must be stable and minimum phase."
    return ""


def _evaluate_design(sys: ct.TransferFunction) -> Measure:
    why = _first_order(sys)
    if why:
        return Measure(False, why)
    w, ph = _peak(sys)
    if ph <= 0:
        return Measure(False, f"your shaper is a lag: its phase dips to {ph:.3g} degrees at "
                              f"{w:.4g} rad/s; the exercise asks for a lead (phase peak).")
    ok = abs(w / WR3 - 1) <= PEAK_RTOL
    verdict = "within" if ok else "outside"
    return Measure(ok, f"your shaper's phase peaks at {w:.4g} rad/s ({ph:.3g} degrees), "
                       f"{verdict} {PEAK_RTOL:.0%} of the target {WR3:g} rad/s.")


def _peak_of(sys) -> float:
    return _peak(sys)[0]


EXERCISES = [
    Exercise(
        label="ex-shaping-1",
        chapter="shaping",
        summary=f"Design a shifted shaper K(s + a)**q with q = {Q1:g} whose phase extremum lies "
                f"at w_r = {WR1:g} rad/s: answer [a, peak phase in degrees] (eq. 12, 13).",
        goal="Move the phase extremum with the shift a: it sits at the geometric mean of the "
             "zero and pole corners (eq. 13), and its size follows from alpha and w_r (eq. 12).",
        kind="array",
        what="[a, peak phase in degrees]",
        reference=_a_and_peak,
        rtol=2e-3,
        describe=_describe_a_peak,
        target=lambda: f"the target was w_r = {WR1:g} rad/s",
        mistakes=[
            Mistake("gave the peak phase in radians",
                    "Your peak phase is in radians; give it in degrees.",
                    wrong=lambda: _a_and_peak() * [1, np.pi / 180]),
            Mistake("lost the sign of the phase (q < 0 gives a phase dip)",
                    "With q < 0 the shaper is a lag: its extremum is a phase *minimum*, a "
                    "negative angle.",
                    wrong=lambda: _a_and_peak() * [1, -1]),
            Mistake("solved eq. 13 without squaring (peak at sqrt(w_r))",
                    "Your a puts the extremum at sqrt(w_r): square eq. 13 before solving for a.",
                    test=lambda v: v[0] >= 0 and abs(_peak(_fo().shifted_shaper(Q1, v[0]))[0]
                                                     - np.sqrt(WR1)) < 1e-2 * np.sqrt(WR1)),
        ],
    ),
    Exercise(
        label="ex-shaping-2",
        chapter="shaping",
        summary="Give the limit, as a -> oo, of the offset shaper's peak frequency (eq. 10) "
                "as a sympy expression in alpha.",
        goal="See that K(s**q + a) cannot move its peak beyond the pole corner 1/alpha, however "
             "large a is.",
        kind="sympy",
        what="the limit of w_r",
        reference=_offset_peak_limit,
        answer_hint="built from the sympy symbol alpha",
        mistakes=[
            Mistake("gave the limit of w_r**2 (forgot the square root of eq. 10)",
                    "That is the limit of w_r**2; eq. 10 has a square root.",
                    wrong=lambda: _offset_peak_limit() ** 2),
            Mistake("gave the zero corner alpha instead of the pole corner",
                    "As a grows the zero corner (a + alpha)/(1 + a alpha) tends to 1/alpha as "
                    "well, and the peak is squeezed against the pole at 1/alpha.",
                    wrong=lambda: sp.Symbol("alpha")),
        ],
    ),
    Exercise(
        label="ex-shaping-3",
        chapter="shaping",
        summary=f"For G_ph3 = (s + {A3:g})**({Q3:g}) of eq. 21: where does its first-order "
                "realisation (eq. 11) peak, how much phase does it give there, and how much the "
                "exact factor at that frequency? Answer [w_r in rad/s, phase of the realisation "
                "in degrees, exact phase in degrees].",
        goal="Compare a first-order realisation with the exact factor it stands for, at the "
             "frequency where the realisation acts most.",
        kind="array",
        what="[w_r, realisation phase in degrees, exact phase in degrees]",
        reference=_gph3,
        rtol=2e-3,
        mistakes=[
            Mistake("gave the phases in radians",
                    "Your phases are in radians; give them in degrees.",
                    wrong=lambda: _gph3() * [1, np.pi / 180, np.pi / 180]),
            Mistake("took the exact phase as q*90 degrees (the unshifted s**q)",
                    "q*90 degrees is the phase of s**q; the exact (s + a)**q gives "
                    "q*atan(w/a) at w.",
                    wrong=lambda: _gph3() * [1, 1, 0] + [0, 0, 90 * Q3]),
        ],
    ),
    Exercise(
        label="ex-shaping-4",
        chapter="shaping",
        summary=f"Design a first-order shaper (one zero, one pole, stable, minimum phase) that "
                f"adds phase lead with its peak at w_r = {WR3:g} rad/s (within "
                f"{PEAK_RTOL:.0%}).",
        goal="Turn the closed forms of eq. 9-13 into a design: choose q (or alpha) and the "
             "shift so that the lead lands where the loop needs it.",
        kind="custom",
        what="your shaper",
        expected="a control.TransferFunction (first order)",
        reference=lambda: _fo().shifted_shaper(Q, _a_for_peak(Q, WR3)),
        evaluate=_evaluate_design,
        mistakes=[
            Mistake("placed the peak at 1/w_r (inverted frequency)",
                    "Your peak is at 1/w_r: check the formula for the corners.",
                    test=lambda s: not _first_order(s)
                    and abs(_peak_of(s) * WR3 - 1) <= PEAK_RTOL),
            Mistake("designed a lag (q < 0 or zero and pole swapped)",
                    "Use q > 0 (alpha < 1), or swap the zero and the pole.",
                    test=lambda s: not _first_order(s) and _peak(s)[1] < 0),
        ],
    ),
]
