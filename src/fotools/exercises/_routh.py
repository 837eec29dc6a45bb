"""Exercises of the chapter "Routh's array and the stability ratio" (book/routh.md, eq. 14-19)."""

from __future__ import annotations

import control as ct
import numpy as np
import sympy as sp

from ._api import FO
from ._core import Exercise, Mistake

__all__ = ["EXERCISES"]

ALPHA = 20.0                # ex-routh-1/2: an integrating shaper, where K_m is finite
KP, KI, KD = 1.64, 2.64, 0  # eq. 18
CUBIC = (1, 2, 3)           # ex-routh-3: s**3 + 2 s**2 + 3 s + K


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


def _s1_entry():
    K = sp.Symbol("K")
    r = _fo().routh_array([*CUBIC, K])
    return sp.simplify(r.row(1)[0])


EXERCISES = [
    Exercise(
        label="ex-routh-1",
        chapter="routh",
        summary=f"Build the Routh array of eq. 16 for the DC-motor PI loop with alpha = {ALPHA} "
                "(the 1/alpha factor included) and find the marginal gain K_m.",
        goal="Read K_m off the s^1 row test function of the Routh array (eq. 14-16) and see "
             "what the 1/alpha factor of eq. 16 does to it.",
        kind="number",
        what="K_m",
        reference=lambda: float(km(ALPHA).K_m),
        rtol=2e-3,
        mistakes=[
            Mistake("left out the 1/alpha factor of eq. 16 (as the paper's Routh table does)",
                    "You left out the 1/alpha factor of eq. 16 (the paper's Routh table leaves "
                    "it out too); with it, every K in the array is multiplied by 1/alpha.",
                    wrong=lambda: float(km(ALPHA, inverse_alpha=False).K_m)),
            Mistake("inverted alpha (a differentiating shaper, alpha < 1)",
                    "That is the loop with 1/alpha in place of alpha: with alpha < 1 this loop "
                    "is stable for every K > 0. Check the sign convention: alpha = 20 > 1 is an "
                    "integrator (eq. 5-6).",
                    wrong=lambda: float(km(1 / ALPHA).K_m)),
        ],
    ),
    Exercise(
        label="ex-routh-2",
        chapter="routh",
        summary="For the loop of ex-routh-1, give the frequency w_pc (rad/s) at which the "
                "closed loop oscillates when K = K_m.",
        goal="The auxiliary polynomial of the s^2 row at K = K_m has the imaginary roots "
             "+-j w_pc.",
        kind="number",
        what="w_pc in rad/s",
        reference=lambda: float(km(ALPHA).w_pc),
        rtol=2e-3,
        mistakes=[
            Mistake("gave Hz instead of rad/s",
                    "That is the frequency in Hz; give w_pc in rad/s (multiply by 2 pi).",
                    wrong=lambda: float(km(ALPHA).w_pc) / (2 * np.pi)),
            Mistake("gave w_pc**2 (the root of the auxiliary polynomial in s**2)",
                    "That is w_pc**2: the auxiliary polynomial A s**2 + B = 0 gives "
                    "s = +-j sqrt(B/A).",
                    wrong=lambda: float(km(ALPHA).w_pc) ** 2),
        ],
    ),
    Exercise(
        label="ex-routh-3",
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
                    "coefficient, i.e. the product of the row above's first entry and the "
                    "next entry two rows up comes first.",
                    wrong=lambda: -_s1_entry()),
            Mistake("forgot to divide by the first entry of the row above",
                    "You forgot to divide by the first entry of the s^2 row.",
                    wrong=lambda: sp.expand(_s1_entry() * CUBIC[1])),
        ],
    ),
]
