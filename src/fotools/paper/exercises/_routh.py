"""Exercises of the chapter "Routh's array and the stability ratio" (book/routh.md, eq. 14-19).

All four (ex-routh-1 to -4) are printed in the chapter's Exercises section.
"""

from __future__ import annotations

import control as ct
import numpy as np
import sympy as sp

from ._api import FO
from ._core import Band, Exercise, Measure, Mistake

__all__ = ["EXERCISES"]

ALPHA = 20.0                # ex-routh-1: an integrating shaper, where K_m is finite
KP, KI, KD = 1.64, 2.64, 0  # eq. 18
POLY2 = (1, 1, 2, 2, 3)     # ex-routh-2: a zero first-column entry (epsilon method)
K3 = 2.0                    # ex-routh-3: the gain for eq. 15 on 1/(s+1)^4
CUBIC = (1, 2, 3)           # ex-routh-4: s**3 + 2 s**2 + 3 s + K


def _fo():
    return FO


def eq16_loop(alpha: float, *, inverse_alpha: bool = True) -> ct.TransferFunction:
    """L(s) of eq. 16 for the DC-motor PI loop: (1/alpha)(s+alpha)/(alpha s+1) G_c G_p."""
    fo = _fo()
    shaper = ct.tf([1.0, alpha], [alpha, 1.0])
    L = shaper * fo.pid(KP, KI, KD) * fo.dc_motor()
    return L * (1.0 / alpha) if inverse_alpha else L


def km(alpha: float, *, inverse_alpha: bool = True):
    """fotools.marginal_gain of the loop of eq. 16 (fields K_m, w_pc)."""
    return _fo().marginal_gain(eq16_loop(alpha, inverse_alpha=inverse_alpha))


def _poly_text(c) -> str:
    n = len(c) - 1
    return " + ".join(f"{'' if x == 1 and n - i else x}{'s' if n - i else ''}"
                      f"{'^' + str(n - i) if n - i > 1 else ''}" for i, x in enumerate(c))


def _s1_entry():
    K = sp.Symbol("K")
    r = _fo().routh_array([*CUBIC, K])
    return sp.simplify(r.row(1)[0])


def _estimate():
    """eq. 15 against the true crossover for L = 1/(s+1)^4 at K = 2 (fotools)."""
    s = ct.tf("s")
    return _fo().gain_crossover_estimate(1 / (s + 1) ** 4, K3)


def _over_or_under(ans) -> Measure:
    est = _estimate()
    truth = "over" if est.w_gc_eq15 > est.w_gc else "under"
    if isinstance(ans, str):
        word = ans.strip().lower()
        given = "over" if word.startswith("over") else "under" if word.startswith("under") \
            else None
        if given is None:
            return Measure(False, "this exercise expects 'over' or 'under' (or the ratio "
                                  f"w_gc(eq. 15)/w_gc as a number); got {ans!r}.")
        ok = given == truth
        return Measure(ok, f"you say eq. 15 {given}estimates the crossover; "
                           + ("that matches the worked solution." if ok else
                              "compare w_pc sqrt(K/K_m) with the true crossover of K L."))
    if isinstance(ans, bool) or not isinstance(ans, int | float | np.floating | np.integer):
        return Measure(False, "this exercise expects 'over' or 'under' (or the ratio "
                              f"w_gc(eq. 15)/w_gc as a number); got {type(ans).__name__}.")
    ratio = est.w_gc_eq15 / est.w_gc
    ok = abs(float(ans) - ratio) <= 1e-3 * ratio
    return Measure(ok, f"your ratio w_gc(eq. 15)/w_gc is {float(ans):.4g}; "
                       + ("that matches the worked solution (relative 1e-3)." if ok else
                          "that is not the ratio of eq. 15's estimate to the true crossover."))


EXERCISES = [
    Exercise(
        label="ex-routh-1",
        chapter="routh",
        summary=f"Build the Routh array of eq. 16 for the DC-motor PI loop at alpha = "
                f"{ALPHA:g} without the 1/alpha factor (the paper's table), and give the upper "
                "end of the K interval of eq. 19, the marginal gain K_m.",
        goal="Read K_m off the first-column conditions of the Routh array (eq. 14-19) and see "
             "what the 1/alpha factor of eq. 16 does to it.",
        kind="number",
        what="K_m",
        reference=lambda: float(km(ALPHA, inverse_alpha=False).K_m),
        rtol=2e-3,
        mistakes=[
            Mistake("included the 1/alpha factor of eq. 16 (the exercise follows the paper's "
                    "table, without it)",
                    "You included the 1/alpha factor of eq. 16; this exercise follows the "
                    "paper's Routh table, which leaves it out (with it, K_m is alpha times "
                    "larger).",
                    wrong=lambda: float(km(ALPHA).K_m)),
            Mistake("inverted alpha (a differentiating shaper, alpha < 1)",
                    "That is the loop with 1/alpha in place of alpha: with alpha < 1 this loop "
                    "is stable for every K > 0. Check the sign convention: alpha = 20 > 1 is an "
                    "integrator (eq. 5-6).",
                    wrong=lambda: float(km(1 / ALPHA, inverse_alpha=False).K_m)),
            Mistake("gave w_pc instead of K_m",
                    "That is the oscillation frequency w_pc at the marginal gain; the exercise "
                    "asks for K_m.",
                    wrong=lambda: float(km(ALPHA, inverse_alpha=False).w_pc)),
        ],
    ),
    Exercise(
        label="ex-routh-2",
        chapter="routh",
        summary=f"How many roots of {_poly_text(POLY2)} lie in the right half-plane? (A zero "
                "first-column entry occurs: use the epsilon method.)",
        goal="Handle the first special case of Routh's array: a zero in the first column, "
             "replaced by a small epsilon > 0.",
        kind="number",
        what="the number of right-half-plane roots",
        reference=lambda: float(_fo().routh_array(list(POLY2)).sign_changes()),
        atol=1e-9,
        rtol=0.0,
        answer_hint="an integer",
        mistakes=[
            Mistake("stopped at the zero entry and called the polynomial stable",
                    "A zero in the first column is not the end: replace it by epsilon > 0, "
                    "carry on, and count the sign changes.",
                    wrong=lambda: 0.0),
            Mistake("counted the sign changes of the coefficients (Descartes) instead",
                    "All coefficients are positive; count the sign changes of the *first "
                    "column* of the array, with the zero replaced by epsilon.",
                    band=Band(low=4, high=4, closed=True)),  # exactly 4
        ],
    ),
    Exercise(
        label="ex-routh-3",
        chapter="routh",
        summary=f"For L = 1/(s+1)^4 at K = {K3:g}, does eq. 15 over- or underestimate the gain "
                "crossover? Answer 'over' or 'under' (or the ratio w_gc(eq. 15)/w_gc).",
        goal="Eq. 15, w_gc = w_pc sqrt(K/K_m), assumes a -40 dB/decade magnitude between w_gc "
             "and w_pc; see which way it errs when the slope is gentler.",
        kind="custom",
        what="'over' or 'under'",
        expected="a string 'over' or 'under' (or a number)",
        reference=lambda: "over" if _estimate().w_gc_eq15 > _estimate().w_gc else "under",
        evaluate=_over_or_under,
        mistakes=[
            Mistake("assumed the magnitude falls at -40 dB/decade (or steeper) below w_pc",
                    "Between w_gc and w_pc the four poles at 1 rad/s are only starting to act: "
                    "the magnitude falls more gently than -40 dB/decade, and eq. 15 assumes "
                    "exactly -40.",
                    test=lambda a: isinstance(a, str) and a.strip().lower().startswith("under")),
        ],
    ),
    Exercise(
        label="ex-routh-4",
        chapter="routh",
        summary="Give the first-column entry of the s^1 row of the Routh array of "
                "s**3 + 2 s**2 + 3 s + K as a sympy expression in K.",
        goal="Carry out the cross-multiplication rule b1 = (a1 a2 - a0 a3)/a1 once by hand.",
        kind="sympy",
        what="the s^1 entry",
        reference=_s1_entry,
        answer_hint="built from the sympy symbol K",
        mistakes=[
            Mistake("took the cross-products in the wrong order (sign flipped)",
                    "The sign is flipped: b1 = (a1 a2 - a0 a3)/a1 with a0 the leading "
                    "coefficient.",
                    wrong=lambda: -_s1_entry()),
            Mistake("forgot to divide by the first entry of the row above",
                    "You forgot to divide by the first entry of the s^2 row.",
                    wrong=lambda: sp.expand(_s1_entry() * CUBIC[1])),
        ],
    ),
]
