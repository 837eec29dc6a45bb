"""Exercises of the chapter "Fractional operators" (book/fractional.md)."""

from __future__ import annotations

import numpy as np

from ._api import FO
from ._core import Exercise, Mistake

__all__ = ["EXERCISES"]

Q1 = 0.4           # ex-fractional-1: the order whose phase is asked
GAMMA, WC = 1.5, 2.0   # ex-fractional-2: Bode's ideal loop (wc/s)**gamma
Q3, W3 = 0.5, 10.0     # ex-fractional-3: |s**q| in dB at w


def _fo():
    return FO


def _phase_deg(q) -> float:
    return float(np.degrees(np.angle(_fo().fractional_response(q, 1.0)[0])))


def _ideal_pm_deg() -> float:
    # L(jw) = (wc/(jw))**gamma = wc**gamma (jw)**(-gamma); its phase at crossover w = wc
    L = _fo().fractional_response(-GAMMA, WC, K=WC**GAMMA)[0]
    return 180.0 + float(np.degrees(np.angle(L)))


def _mag_db() -> float:
    return float(20 * np.log10(abs(_fo().fractional_response(Q3, W3)[0])))


EXERCISES = [
    Exercise(
        label="ex-fractional-1",
        chapter="fractional",
        summary=f"Give the phase, in degrees, of s**q for q = {Q1} (at any frequency).",
        goal="The phase of s**q is the constant q*90 degrees: a fractional operator is a "
             "constant-phase element.",
        kind="number",
        what="phase in degrees",
        reference=lambda: _phase_deg(Q1),
        rtol=1e-3,
        mistakes=[
            Mistake("gave radians instead of degrees",
                    "That is the phase in radians (q*pi/2); the exercise asks for degrees.",
                    wrong=lambda: float(np.radians(_phase_deg(Q1)))),
            Mistake("used q*180 degrees",
                    "The phase of j**q is q*90 degrees (j = e^{j pi/2}), not q*180.",
                    wrong=lambda: 2 * _phase_deg(Q1)),
            Mistake("wrong sign (q > 0 is a differentiator: phase lead)",
                    "Check the sign: q > 0 is a differentiator and adds phase lead.",
                    wrong=lambda: -_phase_deg(Q1)),
        ],
    ),
    Exercise(
        label="ex-fractional-2",
        chapter="fractional",
        summary=f"Give the phase margin, in degrees, of Bode's ideal loop (wc/s)**gamma with "
                f"gamma = {GAMMA}, wc = {WC} rad/s.",
        goal="Bode's ideal loop has phase -gamma*90 degrees at every frequency, so its phase "
             "margin 180 - gamma*90 does not depend on the gain.",
        kind="number",
        what="phase margin in degrees",
        reference=_ideal_pm_deg,
        rtol=1e-3,
        mistakes=[
            Mistake("gave the phase at crossover instead of the margin",
                    "That is the loop's phase at crossover; the phase margin is 180 degrees "
                    "plus that phase.",
                    wrong=lambda: _ideal_pm_deg() - 180.0),
            Mistake("gave radians instead of degrees",
                    "That is the margin in radians; give it in degrees.",
                    wrong=lambda: float(np.radians(_ideal_pm_deg()))),
            Mistake("gave |phase| = gamma*90 instead of 180 - gamma*90",
                    "gamma*90 is the phase lag; the margin is what is left to -180 degrees.",
                    wrong=lambda: 180.0 - _ideal_pm_deg()),
        ],
    ),
    Exercise(
        label="ex-fractional-3",
        chapter="fractional",
        summary=f"Give the magnitude, in dB, of s**q for q = {Q3} at w = {W3} rad/s.",
        goal="The magnitude of s**q rises by 20*q dB per decade.",
        kind="number",
        what="magnitude in dB",
        reference=_mag_db,
        rtol=1e-3,
        mistakes=[
            Mistake("dropped the order q (20 dB per decade)",
                    "That is the slope of s itself: s**q rises 20*q dB per decade.",
                    wrong=lambda: _mag_db() / Q3),
            Mistake("gave |H| instead of dB",
                    "That is |H| as a ratio; in dB it is 20*log10|H|.",
                    wrong=lambda: float(10 ** (_mag_db() / 20))),
            Mistake("used 10*log10 (power) instead of 20*log10",
                    "For an amplitude ratio the decibel value is 20*log10|H|, not 10*log10.",
                    wrong=lambda: _mag_db() / 2),
        ],
    ),
]
