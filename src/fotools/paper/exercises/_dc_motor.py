"""Exercises of the case study "DC motor speed control" (book/dc_motor.md, eq. 17-21).

All five (ex-dc-1 to ex-dc-5) are printed in the chapter's Exercises section.
"""

from __future__ import annotations

import control as ct
import numpy as np
import sympy as sp

from ._api import FO
from ._core import Band, Exercise, Measure, Mistake
from ._routh import km

__all__ = ["EXERCISES"]

KP, KI, KD = 1.64, 2.64, 0   # eq. 18
SPREAD_GAINS = (0.5, 0.71, 1.0, 1.41, 2.0)  # ex-dc-3: 0.5x to 2x, as in the chapter
T_FINAL, DT = 10.0, 0.002    # ex-dc-3: step-response horizon and step, s
ZETA_CLAIM, WN_CLAIM = 0.8, 3.0  # the paper's claim for the PI loop (Section III-A)
ALPHA_PAPER = 0.5            # eq. 20: the paper's "best" alpha


def _fo():
    return FO


def pi_for_pair(zeta: float, wn: float) -> tuple[float, float]:
    """PI gains (Kp, Ki) that put a closed-loop pole pair at (zeta, wn) for the plant of eq. 17.

    Matching (s^2 + 2 zeta wn s + wn^2)(s + c) with s(a2 s^2 + a1 s + a0) + k(Kp s + Ki).
    """
    G = _fo().dc_motor()
    k = float(G.num[0][0][-1])
    a2, a1, a0 = (float(c) for c in G.den[0][0])
    c = a1 / a2 - 2 * zeta * wn
    return (a2 * (wn**2 + 2 * zeta * wn * c) - a0) / k, a2 * wn**2 * c / k


def _spreads(*, inverse_alpha: bool = True, gains=None) -> np.ndarray:
    """[spread without shaper, spread with (1/alpha) G_ph1] in points, for the fixed PI loop."""
    fo = _fo()
    kp, ki = gains or pi_for_pair(ZETA_CLAIM, WN_CLAIM)
    loop = fo.pid(kp, ki, 0.0) * fo.dc_motor()
    gph1 = fo.carlson_first_order(fo.q_from_alpha(ALPHA_PAPER))
    shaped = gph1 * loop * ((1 / ALPHA_PAPER) if inverse_alpha else 1.0)
    return np.array([fo.isodamping.overshoot_spread(x, np.array(SPREAD_GAINS), t_final=T_FINAL,
                                         dt=DT).spread_pct for x in (loop, shaped)])


def _alpha_star() -> float:
    """alpha above which K_m of eq. 16 is finite: the sign change, for large K, of the leading
    K-coefficient of the s^2 entry of the symbolic Routh array."""
    fo = _fo()
    K, a, s = sp.symbols("K alpha s", positive=True)
    G = fo.dc_motor()

    def poly(c):
        return sum(sp.nsimplify(float(x)) * s**i for i, x in enumerate(reversed(c)))

    char = (a * s + 1) * poly(G.den[0][0]) * s + K * (s + a) * poly(
        fo.pid(KP, KI, KD).num[0][0]) * poly(G.num[0][0])
    table = fo.routh_array(sp.Poly(sp.expand(char), s).all_coeffs())
    entry = sp.together(table.first_column[2])
    lead = sp.together(sp.Poly(sp.numer(entry), K).LC() / sp.denom(entry))
    roots = [complex(r) for r in sp.Poly(sp.numer(lead), a).nroots()]
    return max(r.real for r in roots if abs(r.imag) < 1e-12 and r.real > 0)



def _cl_poles() -> np.ndarray:
    fo = _fo()
    return np.asarray(fo.controllers.closed_loop_modes(fo.pid(KP, KI, KD) * fo.dc_motor()).poles)


def _claimed_poles() -> np.ndarray:
    """The poles the paper's claim implies: a pair with zeta = 0.8, wn = 3 rad/s."""
    wd = WN_CLAIM * np.sqrt(1 - ZETA_CLAIM**2)
    return np.array([-ZETA_CLAIM * WN_CLAIM + 1j * wd, -ZETA_CLAIM * WN_CLAIM - 1j * wd])


def _describe_poles(p: np.ndarray) -> str:
    return "your poles are " + ", ".join(f"{complex(x):.4g}" for x in np.ravel(p))


def _sorted_poles(p) -> np.ndarray:
    p = np.asarray(p, dtype=complex).ravel()
    return p[np.lexsort((p.imag, np.abs(p)))]


def _same_poles(ans, ref, rtol: float = 1e-3) -> bool:
    a, r = _sorted_poles(ans), _sorted_poles(ref)
    return a.shape == r.shape and bool(np.all(np.abs(a - r) <= rtol * np.abs(r) + 1e-9))


def _evaluate_poles(ans):
    want = "this exercise expects the closed-loop poles as an array of numbers"
    if isinstance(ans, str | bool | dict | set) or np.ndim(ans) == 0:
        return Measure(False, f"{want}; got {type(ans).__name__} {ans!r}.")
    try:
        arr = np.asarray(ans, dtype=complex).ravel()
    except (TypeError, ValueError):
        return Measure(False, f"{want}; got {type(ans).__name__}.")
    if not np.all(np.isfinite(arr)):
        return Measure(False, f"{want}, all finite.")
    ref = _cl_poles()
    if arr.size != ref.size:
        return Measure(False, f"you gave {arr.size} pole(s); the closed loop has {ref.size} "
                              "(its order is that of G_c G_p).")
    if _same_poles(arr, ref):
        return Measure(True, _describe_poles(_sorted_poles(arr)) + "; they match the worked "
                             "solution (relative tolerance 1e-3, any order).")
    return Measure(False, _describe_poles(arr) + "; they are not the closed-loop poles.")


EXERCISES = [
    Exercise(
        label="ex-dc-1",
        chapter="dc_motor",
        summary="Derive the speed transfer function w(s)/V(s) of the DC motor from J = 0.01, "
                "b = 0.1, K = 0.01, R = 1, L = 0.5 and enter it as a transfer function (eq. 17).",
        goal="Build a plant model from physics: K/((J s + b)(L s + R) + K**2).",
        kind="tf",
        what="G_p(s)",
        reference=lambda: _fo().dc_motor(),
        omega=lambda: np.logspace(-2, 3, 51),
        rtol=1e-5,
        mistakes=[
            Mistake("gave the position transfer function (an extra integrator 1/s)",
                    "That is the position (angle) transfer function: the speed one has no "
                    "pole at s = 0.",
                    wrong=lambda: _fo().dc_motor() * ct.tf([1], [1, 0])),
            Mistake("forgot the back-emf term K**2 in the denominator",
                    "The denominator misses the back-emf coupling K**2: it is "
                    "(J s + b)(L s + R) + K**2 (0.1001, not 0.1, in eq. 17).",
                    wrong=lambda: ct.tf([0.01], np.polymul([0.01, 0.1], [0.5, 1.0]))),
        ],
    ),
    Exercise(
        label="ex-dc-2",
        chapter="dc_motor",
        summary="Compute the closed-loop poles of the PI loop G_c G_p/(1 + G_c G_p) (eq. 17-18) "
                "and enter them as an array (any order). Are they what the paper claims "
                "(zeta = 0.8, wn = 3 rad/s)?",
        goal="Test a published tuning claim by computing the closed-loop poles instead of "
             "trusting the text.",
        kind="custom",
        what="the closed-loop poles",
        expected="an array of complex or real numbers (the poles)",
        reference=_cl_poles,
        evaluate=_evaluate_poles,
        mistakes=[
            Mistake("gave the pair the paper claims (zeta = 0.8, wn = 3 rad/s)",
                    "Those are the poles the paper's claim implies; the loop of eq. 17-18 "
                    "does not have them: compute the roots of den + num of G_c G_p.",
                    test=lambda ans: _same_poles(ans, _claimed_poles())),
            Mistake("gave the open-loop poles (of G_c G_p)",
                    "Those are the open-loop poles of G_c G_p; the closed-loop poles are the "
                    "roots of 1 + G_c G_p = 0.",
                    test=lambda ans: _same_poles(
                        ans, (_fo().pid(KP, KI, KD) * _fo().dc_motor()).poles())),
        ],
    ),
    Exercise(
        label="ex-dc-3",
        chapter="dc_motor",
        summary="With PI gains that really give zeta = 0.8, wn = 3 rad/s, measure the overshoot "
                "spread over 0.5x to 2x the gain without a shaper and with (1/alpha) G_ph1 "
                "(eq. 16, 20); answer [spread without, spread with] in percentage points.",
        goal="Measure iso-damping instead of judging it from a plot, and see whether the "
             "first-order shaper of eq. 20 reduces the overshoot spread.",
        kind="array",
        what="[spread without, spread with] in points",
        reference=_spreads,
        rtol=0.05,
        atol=0.2,
        mistakes=[
            Mistake("left out the 1/alpha factor of eq. 16 in the shaped loop",
                    "Your second spread is that of G_ph1 without the 1/alpha factor of "
                    "eq. 16 (here a gain of 2).",
                    wrong=lambda: _spreads(inverse_alpha=False)),
            Mistake("used the paper's eq. 18 gains (an overdamped loop, no overshoot)",
                    "Those are the spreads with the gains of eq. 18, whose loop is overdamped; "
                    "use the gains that place the pair at zeta = 0.8, wn = 3 rad/s.",
                    wrong=lambda: _spreads(gains=(KP, KI))),
            Mistake("gave the two spreads in the wrong order",
                    "The order is [without shaper, with shaper].",
                    wrong=lambda: _spreads()[::-1]),
        ],
    ),
    Exercise(
        label="ex-dc-4",
        chapter="dc_motor",
        summary="Find alpha*, the alpha above which the marginal gain of eq. 16 is finite, from "
                "the symbolic Routh array: the sign change, for large K, of the s^2 entry.",
        goal="Read stability for large gains off the leading K-terms of the symbolic first "
             "column.",
        kind="number",
        what="alpha*",
        reference=_alpha_star,
        rtol=1e-3,  # 4 significant figures pass; the figure's alpha grid does not
        mistakes=[
            Mistake("read alpha* off the figure's alpha grid",
                    "That is close, but at the resolution of the figure's alpha grid: solve "
                    "the leading K-coefficient of the s^2 entry for alpha exactly.",
                    band=Band(low=0, high=0.15, centres=lambda: [_alpha_star()],
                              relative=True)),
            Mistake("gave 1/alpha* (the differentiator's reading of the shaper)",
                    "That is 1/alpha*: alpha* > 1 here, an integrating shaper.",
                    wrong=lambda: 1 / _alpha_star()),
        ],
    ),
    Exercise(
        label="ex-dc-5",
        chapter="dc_motor",
        summary=f"Find the marginal gain K_m of eq. 16 for the DC-motor PI loop with the paper's "
                f"alpha = {ALPHA_PAPER} (enter float('inf') if no K > 0 destabilises the loop).",
        goal="Check the paper's claim that alpha = 0.5 maximises K_m (eq. 19) against the Routh "
             "array: here every first-column entry stays positive for all K > 0.",
        kind="number",
        what="K_m",
        reference=lambda: float(km(ALPHA_PAPER).K_m),
        rtol=2e-3,
        mistakes=[
            Mistake("reported a finite K_m where the loop is stable for every K > 0",
                    "Look at the first column for large K: does any entry really change sign "
                    "for some K > 0? Check your K_m on the closed-loop poles at a gain just "
                    "above it.",
                    band=Band(low=0, high=np.inf)),
        ],
    ),
]
