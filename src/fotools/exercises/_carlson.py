"""Exercises of the chapter "Carlson's Newton iteration" (book/carlson.md, eq. 1-8)."""

from __future__ import annotations

from fractions import Fraction

import control as ct
import numpy as np
import sympy as sp

from ._api import FO
from ._core import Exercise, Mistake

__all__ = ["EXERCISES"]

Q1 = Fraction(1, 3)      # ex-carlson-1: the order of the paper's G_ph1 (eq. 20)
M3, P3 = 1, 3            # ex-carlson-3: one step of the iteration for q = m/p = 1/3
Q4 = -0.5                # ex-carlson-4: an integrator


def _fo():
    return FO


def _q_of(alpha) -> str:
    try:
        return f"q = {_fo().q_from_alpha(alpha):.4g}"
    except ValueError:
        return f"no admissible order (alpha must be > 0 and not 1, got {alpha:.4g})"


def _eq3_fixed_point_h2():
    """H**2 at the non-zero fixed point of eq. 3 exactly as printed (solved by sympy)."""
    H, G, m, p = sp.symbols("H G m p", positive=True)
    step = H * ((p - m) * H**2 + (p + m) * G) / ((p + m) * H**2 + (p - m) * G)
    roots = [r for r in sp.solve(sp.Eq(step, H), H) if r != 0]
    return sp.simplify(roots[0] ** 2)


def _tf_inverse(sys: ct.TransferFunction) -> ct.TransferFunction:
    return ct.tf(sys.den[0][0], sys.num[0][0])


EXERCISES = [
    Exercise(
        label="ex-carlson-1",
        chapter="carlson",
        summary="Find alpha of the first-order form (s + alpha)/(alpha s + 1) for q = 1/3.",
        goal="Use the unified relation alpha = (1 - q)/(1 + q) (eq. 8) and its sign convention: "
             "alpha < 1 is a differentiator.",
        kind="number",
        what="alpha",
        reference=lambda: _fo().alpha_from_q(Q1),
        rtol=1e-3,
        describe=lambda a: f"your alpha gives {_q_of(a)}",
        target=lambda: f"the target was q = {float(Q1):.4g}",
        mistakes=[
            Mistake("used the integrator relation (eq. 4-6, alpha > 1) for a differentiator",
                    "Check the sign convention of eq. 8: a differentiator (q > 0) has "
                    "alpha = (1 - q)/(1 + q) < 1; eq. 6 is the integrator's relation.",
                    wrong=lambda: _fo().alpha_from_q(-Q1)),
            Mistake("entered q itself instead of alpha",
                    "You entered the order q itself; alpha is the parameter of "
                    "(s + alpha)/(alpha s + 1), found from q by eq. 8.",
                    wrong=lambda: float(Q1)),
            Mistake("sign slip: (q - 1)/(q + 1), a negative alpha",
                    "alpha must be positive: it is (1 - q)/(1 + q), not (q - 1)/(q + 1).",
                    wrong=lambda: -_fo().alpha_from_q(Q1)),
        ],
    ),
    Exercise(
        label="ex-carlson-2",
        chapter="carlson",
        summary="Show that eq. 3, exactly as printed, has the fixed point H**2 = G: set "
                "H_i = H_{i-1} = H and give H**2 at the non-zero fixed point (sympy, in G, m, p).",
        goal="See that the printed recurrence squares H where Carlson's iteration raises it to "
             "the power p, so it converges to sqrt(G) for every q.",
        kind="sympy",
        what="H**2 at the fixed point",
        reference=_eq3_fixed_point_h2,
        answer_hint="built from sympy symbols G, m, p",
        mistakes=[
            Mistake("gave the intended root G**(m/p) instead of solving the printed recurrence",
                    "G**(m/p) is what the iteration is meant to converge to, but eq. 3 as "
                    "printed has H**2 where Carlson's iteration has H**p: solve "
                    "H = H*N(H)/D(H), i.e. N(H) = D(H), for the printed N and D.",
                    wrong=lambda: sp.Symbol("G") ** (sp.Symbol("m") / sp.Symbol("p"))),
            Mistake("gave H instead of H**2",
                    "That is H at the fixed point; the exercise asks for H**2.",
                    wrong=lambda: sp.sqrt(sp.Symbol("G"))),
        ],
    ),
    Exercise(
        label="ex-carlson-3",
        chapter="carlson",
        summary="Do one step of Carlson's iteration by hand for q = 1/3 (m = 1, p = 3), with "
                "H_0 = 1 and G = s, and enter H_1 as a transfer function.",
        goal="Carry out the Newton step once and recognise the result as the first-order form "
             "of eq. 5/7.",
        kind="tf",
        what="H_1(s)",
        reference=lambda: _fo().carlson(Fraction(M3, P3), 1),
        omega=lambda: np.logspace(-2, 2, 41),
        rtol=1e-3,
        mistakes=[
            Mistake("swapped numerator and denominator (got the integrator s**(-q))",
                    "Numerator and denominator are swapped: that approximates s**(-1/3), an "
                    "integrator (its phase is negative).",
                    wrong=lambda: _tf_inverse(_fo().carlson(Fraction(M3, P3), 1))),
            Mistake("swapped m and p in the coefficients (p - m), (p + m)",
                    "m and p are swapped: with q = m/p = 1/3 the coefficients are p - m = 2 "
                    "and p + m = 4.",
                    wrong=lambda: ct.tf([P3 + M3, P3 - M3], [M3 - P3, P3 + M3])),
        ],
    ),
    Exercise(
        label="ex-carlson-4",
        chapter="carlson",
        summary="Give the valid band [w_low, w_high] (rad/s) of the first-order form for the "
                "integrator q = -1/2.",
        goal="Know where the first-order form actually adds phase: between its zero and pole "
             "corners, [1/alpha, alpha] for an integrator (Section II-B).",
        kind="array",
        what="band [w_low, w_high] in rad/s",
        reference=lambda: np.array(_fo().valid_band(Q4), dtype=float),
        rtol=1e-3,
        mistakes=[
            Mistake("gave the band as [alpha, 1/alpha], high end first",
                    "Those are the right corners in the wrong order: give [w_low, w_high] "
                    "with w_low < w_high (for an integrator alpha > 1, so the band is "
                    "[1/alpha, alpha]).",
                    wrong=lambda: np.array(_fo().valid_band(Q4), dtype=float)[::-1]),
            Mistake("used the band of the first-order form in log10 units",
                    "These look like log10 of the corners; give the frequencies in rad/s.",
                    wrong=lambda: np.log10(np.array(_fo().valid_band(Q4), dtype=float))),
        ],
    ),
]
