"""Exercises of the chapter "Shaping the phase" (book/shaping.md, eq. 9-13)."""

from __future__ import annotations

from fractions import Fraction

import control as ct
import numpy as np
from scipy.optimize import brentq, minimize_scalar

from ._api import FO
from ._core import Exercise, Measure, Mistake

__all__ = ["EXERCISES"]

Q = Fraction(1, 3)   # the order of the paper's G_ph1 (alpha = 0.5)
WR = 3.0             # ex-shaping-1/2: the peak frequency asked for, rad/s
WR3 = 5.0            # ex-shaping-3: the design target, rad/s
PEAK_RTOL = 0.02     # ex-shaping-3: the peak may sit within 2 % of WR3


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


def _a_for_peak(wr: float) -> float:
    """The shift a >= 0 that puts the peak of K(s + a)**q (eq. 11) at wr, found numerically."""
    shaper = _fo().shifted_shaper
    return float(brentq(lambda a: _peak(shaper(Q, a))[0] - wr, 0.0, 10 * wr**2, xtol=1e-12))


def _describe_a(a: float) -> str:
    if a < 0:
        return f"your a = {a:.4g} is negative (eq. 11 needs a >= 0)"
    return f"your a puts the peak phase at w = {_peak(_fo().shifted_shaper(Q, a))[0]:.4g} rad/s"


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
        summary=f"For q = 1/3 (alpha = 0.5), find the shift a of K(s + a)**q (eq. 11) that puts "
                f"the peak phase at w_r = {WR:g} rad/s (eq. 13).",
        goal="Move the phase peak with the shift a: the peak sits at the geometric mean of the "
             "zero and pole corners, eq. 13.",
        kind="number",
        what="the shift a",
        reference=lambda: _a_for_peak(WR),
        rtol=1e-3,
        describe=_describe_a,
        target=lambda: f"the target was w_r = {WR:g} rad/s",
        mistakes=[
            Mistake("put the zero corner (alpha + a), not the peak, at w_r",
                    "You placed the zero at w_r; the peak is at the geometric mean of the "
                    "zero and the pole, sqrt((alpha + a)(1 + alpha a)/alpha), eq. 13.",
                    wrong=lambda: WR - float(_fo().alpha_from_q(Q))),
            Mistake("solved eq. 13 without the square root (peak at w_r**2)",
                    "Your peak sits at w_r**2: eq. 13 gives w_r as a square root.",
                    wrong=lambda: _a_for_peak(WR**2)),
        ],
    ),
    Exercise(
        label="ex-shaping-2",
        chapter="shaping",
        summary="Give the peak phase, in degrees, of the shaper of ex-shaping-1 (eq. 12).",
        goal="The peak phase of a first-order shaper follows from alpha and w_r (eq. 12) and is "
             "less than the exact q*90 degrees.",
        kind="number",
        what="peak phase in degrees",
        reference=lambda: _peak(_fo().shifted_shaper(Q, _a_for_peak(WR)))[1],
        rtol=2e-3,
        mistakes=[
            Mistake("gave radians instead of degrees",
                    "That is the peak phase in radians; give it in degrees.",
                    wrong=lambda: float(np.radians(_peak(_fo().shifted_shaper(
                        Q, _a_for_peak(WR)))[1]))),
            Mistake("gave the exact operator's phase q*90 degrees",
                    "q*90 degrees is the phase of the exact s**q; the first-order realisation "
                    "reaches less. Use eq. 12.",
                    wrong=lambda: 90.0 * float(Q)),
        ],
    ),
    Exercise(
        label="ex-shaping-3",
        chapter="shaping",
        summary=f"Design a first-order shaper (one zero, one pole, stable, minimum phase) that "
                f"adds phase lead with its peak at w_r = {WR3:g} rad/s (within "
                f"{PEAK_RTOL:.0%}).",
        goal="Turn the closed forms of eq. 9-13 into a design: choose q (or alpha) and the "
             "shift so that the lead lands where the loop needs it.",
        kind="custom",
        what="your shaper",
        expected="a control.TransferFunction (first order)",
        reference=lambda: _fo().shifted_shaper(Q, _a_for_peak(WR3)),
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
