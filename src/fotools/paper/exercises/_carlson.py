"""Exercises of the chapter "Carlson's Newton iteration" (book/carlson.md, eq. 1-8).

All five (ex-carlson-1 to -5) are printed in the chapter's Exercises section.
"""

from __future__ import annotations

from fractions import Fraction

import control as ct
import numpy as np
import sympy as sp

from ._api import FO
from ._core import Exercise, Measure, Mistake, plain_symbols

__all__ = ["EXERCISES"]

Q1 = (-0.66, 0.25)       # ex-carlson-1: the integrator of eq. 24 and a differentiator
M3, P3 = 1, 3            # ex-carlson-5: one step of the iteration for q = m/p = 1/3
Q4 = -0.5                # ex-carlson-4: an integrator


def _fo():
    return FO


def _q_of(alpha) -> str:
    if alpha == 1:
        return "q = 0 (alpha = 1 is no fractional order)"
    if alpha <= 0:
        return f"no order (alpha = {alpha:.4g} is not > 0)"
    try:
        return f"q = {_fo().q_from_alpha(alpha):.4g}"
    except ValueError as e:  # alpha so far from 1 that q rounds to -1 or 1
        return f"no order ({e})"


def _G():
    return sp.Symbol("G")


def _m():
    return sp.Symbol("m")


def _p():
    return sp.Symbol("p")


def _n():
    return sp.Symbol("n")


def _is(e, ref) -> bool:
    if not isinstance(e, sp.Expr):
        return False
    return sp.simplify(plain_symbols(e) - plain_symbols(ref)) == 0


def _eq3_fixed_point():
    """The positive non-zero fixed point H of eq. 3 exactly as printed, solved by sympy."""
    H, G, m, p = sp.symbols("H G m p", positive=True)
    step = H * ((p - m) * H**2 + (p + m) * G) / ((p + m) * H**2 + (p - m) * G)
    return [r for r in sp.solve(sp.Eq(step, H), H) if r != 0][0]


def _evaluate_fixed_point(ans) -> Measure:
    if isinstance(ans, list | tuple) and len(ans) == 1:
        ans = ans[0]  # the list sympy.solve returns
    if isinstance(ans, list | tuple):
        return Measure(False, f"this exercise expects one fixed point (the positive one); "
                              f"got {len(ans)} values.")
    if not isinstance(ans, sp.Expr):
        return Measure(False, "this exercise expects the fixed point H (or H**2) as a sympy "
                              f"expression in G, m, p; got {type(ans).__name__}. Build it "
                              "from symbols, e.g. G = sympy.Symbol('G').")
    ref = _eq3_fixed_point()
    if _is(ans, ref):
        return Measure(True, f"your fixed point H = {ans} (H**2 = G) matches the worked "
                             "solution (tolerance: exact, sympy.simplify).")
    if _is(ans, ref**2):
        return Measure(True, f"your H**2 = {ans} matches the worked solution (tolerance: exact, "
                             "sympy.simplify).")
    return Measure(False, f"your answer {ans} is neither the fixed point H nor H**2 of eq. 3 "
                          "as printed.")


def _order_formula():
    """Order after n steps: the degree recurrence d_n = (p+1) d_{n-1} + 1, d_0 = 0, by rsolve."""
    n, p = sp.symbols("n p", positive=True, integer=True)
    d = sp.Function("d")
    return sp.simplify(sp.rsolve(d(n) - (p + 1) * d(n - 1) - 1, d(n), {d(0): 0}))


def _tf_inverse(sys: ct.TransferFunction) -> ct.TransferFunction:
    return ct.tf(sys.den[0][0], sys.num[0][0])


EXERCISES = [
    Exercise(
        label="ex-carlson-1",
        chapter="carlson",
        summary="Derive alpha of the first-order form (s + alpha)/(alpha s + 1) for q = -0.66 "
                "(eq. 24) and for q = 0.25; answer [alpha(-0.66), alpha(0.25)].",
        goal="Use the unified relation alpha = (1 - q)/(1 + q) (eq. 8) and its sign convention: "
             "alpha < 1 is a differentiator, alpha > 1 an integrator.",
        kind="array",
        what="[alpha for q = -0.66, alpha for q = 0.25]",
        reference=lambda: np.array([_fo().alpha_from_q(q) for q in Q1]),
        rtol=1e-3,
        describe=lambda a: "your alphas give " + ", ".join(_q_of(x) for x in np.ravel(a)),
        target=lambda: "the targets were " + ", ".join(f"q = {q:g}" for q in Q1),
        mistakes=[
            Mistake("swapped the integrator and differentiator relations (eq. 6 vs eq. 8)",
                    "Check the sign convention of eq. 8: alpha = (1 - q)/(1 + q) for both "
                    "signs of q, so a differentiator (q > 0) has alpha < 1 and an integrator "
                    "alpha > 1; eq. 6 gives the integrator's |q|.",
                    wrong=lambda: np.array([_fo().alpha_from_q(-q) for q in Q1])),
            Mistake("entered q itself instead of alpha",
                    "You entered the orders q themselves; alpha is the parameter of "
                    "(s + alpha)/(alpha s + 1), found from q by eq. 8.",
                    wrong=lambda: np.array(Q1)),
            Mistake("sign slip: (q - 1)/(q + 1), negative alphas",
                    "alpha must be positive: it is (1 - q)/(1 + q), not (q - 1)/(q + 1).",
                    wrong=lambda: -np.array([_fo().alpha_from_q(q) for q in Q1])),
        ],
    ),
    Exercise(
        label="ex-carlson-2",
        chapter="carlson",
        summary="Show that eq. 3, exactly as printed, has the fixed point H**2 = G and not "
                "H**p = G**m: solve the fixed-point equation with sympy and give the non-zero "
                "fixed point H (or H**2) in terms of G, m, p.",
        goal="See that the printed recurrence squares H where Carlson's iteration raises it to "
             "the power p, so it converges to sqrt(G) for every q.",
        kind="custom",
        what="the fixed point H (or H**2)",
        expected="a sympy expression (or the list sympy.solve returns)",
        reference=_eq3_fixed_point,
        evaluate=_evaluate_fixed_point,
        mistakes=[
            Mistake("gave the intended root G**(m/p) instead of solving the printed recurrence",
                    "G**(m/p) is what the iteration is meant to converge to, but eq. 3 as "
                    "printed has H**2 where Carlson's iteration has H**p: solve "
                    "H = H*N(H)/D(H), i.e. N(H) = D(H), for the printed N and D.",
                    test=lambda e: _is(e, _G() ** (_m() / _p()))
                    or _is(e, _G() ** (2 * _m() / _p()))),
            Mistake("gave the negative root -sqrt(G)",
                    "-sqrt(G) is a fixed point too, but the iteration from H_0 = 1 with G = s "
                    "> 0 stays positive: give the positive root.",
                    test=lambda e: _is(e, -sp.sqrt(_G()))),
        ],
    ),
    Exercise(
        label="ex-carlson-3",
        chapter="carlson",
        summary="Show that the order of Carlson's iteration for the 1/p root after n steps is "
                "((p+1)**n - 1)/p; give it as a sympy expression in n and p.",
        goal="Set up the degree recurrence d_n = (p+1) d_{n-1} + 1, d_0 = 0, and see why the "
             "order explodes with n (4**n for p = 3).",
        kind="sympy",
        what="the order after n steps",
        reference=_order_formula,
        answer_hint="built from sympy symbols n and p",
        mistakes=[
            Mistake("forgot the +1 of each step (order (p+1)**n)",
                    "Each step multiplies the degree by p + 1 and adds 1 (the factor G = s): "
                    "with d_0 = 0 the solution is not (p+1)**n.",
                    wrong=lambda: (_p() + 1) ** _n()),
            Mistake("forgot to divide by p",
                    "Sum the geometric series: 1 + (p+1) + ... + (p+1)**(n-1) = "
                    "((p+1)**n - 1)/p.",
                    wrong=lambda: (_p() + 1) ** _n() - 1),
            Mistake("used p**n (degree multiplied by p per step)",
                    "H**p has degree p*d, but H times it has degree (p+1)*d, plus 1 for G.",
                    wrong=lambda: _p() ** _n()),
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
    Exercise(
        label="ex-carlson-5",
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
]
