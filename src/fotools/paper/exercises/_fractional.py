"""Exercises of the chapter "Fractional operators" (book/fractional.md)."""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from ._api import FO
from ._core import Band, Exercise, Mistake

__all__ = ["EXERCISES"]

Q1 = -0.66          # ex-fractional-1: the integrator order of eq. 24
PM2_DEG = 60.0      # ex-fractional-2: the phase margin asked of Bode's ideal loop
Q3 = 0.5            # ex-fractional-3: (s + 1/3)/(s/3 + 1), the first-order form of s^(1/2)


def _fo():
    return FO


def _slope_and_phase(q: float) -> np.ndarray:
    """[magnitude slope in dB/decade, phase in degrees] of (j w)^q, from the exact response."""
    H = _fo().fractional_response(q, np.array([1.0, 10.0]))
    return np.array([20 * np.log10(abs(H[1]) / abs(H[0])), np.degrees(np.angle(H[0]))])


def _gamma_and_overshoot() -> np.ndarray:
    """[gamma, overshoot in %] of Bode's ideal loop with phase margin PM2_DEG."""
    fo = _fo()
    gamma = brentq(lambda g: fo.bodeideal.ideal_phase_margin_deg(g) - PM2_DEG, 1.0 + 1e-9,
                   2.0 - 1e-9,
                   xtol=1e-14)
    return np.array([gamma, fo.bodeideal.ideal_overshoot_pct(gamma)])


def _phase_peak_frequency() -> float:
    """Frequency (rad/s) of the largest phase of carlson_first_order(1/2), found numerically."""
    H = _fo().carlson_first_order(Q3)
    res = minimize_scalar(lambda u: -np.angle(H(1j * np.exp(u))), bounds=(-5.0, 5.0),
                          method="bounded", options={"xatol": 1e-12})
    return float(np.exp(res.x))


def _peak_phase_deg() -> float:
    H = _fo().carlson_first_order(Q3)
    return float(np.degrees(np.angle(H(1j * _phase_peak_frequency()))))


EXERCISES = [
    Exercise(
        label="ex-fractional-1",
        chapter="fractional",
        summary=f"For q = {Q1} (eq. 24), give [slope of |(jw)^q| in dB/decade, phase in "
                "degrees].",
        goal="s^q has a straight magnitude, 20 q dB per decade, and a constant phase q*90 "
             "degrees.",
        kind="array",
        what="[slope in dB/decade, phase in degrees]",
        reference=lambda: _slope_and_phase(Q1),
        rtol=1e-3,
        mistakes=[
            Mistake("gave the phase in radians",
                    "Your phase is in radians (q*pi/2); give it in degrees.",
                    wrong=lambda: _slope_and_phase(Q1) * [1, np.pi / 180]),
            Mistake("lost the sign: q < 0 is an integrator (falling magnitude, phase lag)",
                    "Check the sign convention: q < 0 is an integrator, so the magnitude falls "
                    "and the phase lags.",
                    wrong=lambda: -_slope_and_phase(Q1)),
            Mistake("used 20 dB/decade and 90 degrees per unit order wrongly (q*180 phase)",
                    "The phase of j^q is q*90 degrees (j = e^{j pi/2}), not q*180.",
                    wrong=lambda: _slope_and_phase(Q1) * [1, 2]),
            Mistake("gave the two numbers in the wrong order",
                    "The order is [slope in dB/decade, phase in degrees].",
                    wrong=lambda: _slope_and_phase(Q1)[::-1]),
        ],
    ),
    Exercise(
        label="ex-fractional-2",
        chapter="fractional",
        summary=f"Which gamma gives Bode's ideal loop (wc/s)^gamma a phase margin of "
                f"{PM2_DEG:g} degrees, and what is its step overshoot? Answer [gamma, overshoot "
                "in %].",
        goal="Bode's ideal loop has phase -gamma*90 degrees at every frequency: its margin, and "
             "so its overshoot, do not depend on the gain.",
        kind="array",
        what="[gamma, overshoot in %]",
        reference=_gamma_and_overshoot,
        rtol=2e-3,
        mistakes=[
            Mistake("solved 90 gamma = PM (the lag, not the margin)",
                    "Your gamma makes the phase lag equal to the margin; the margin is "
                    "180 - 90 gamma.",
                    band=Band(high=1e-3, centres=lambda: [PM2_DEG / 90], entry=0)),
            Mistake("gave the overshoot as a fraction instead of percent",
                    "Your overshoot looks like a fraction; give it in percent.",
                    wrong=lambda: _gamma_and_overshoot() * [1, 0.01]),
        ],
    ),
    Exercise(
        label="ex-fractional-3",
        chapter="fractional",
        summary="At which frequency (rad/s) is the phase of (s + 1/3)/(s/3 + 1), the "
                "first-order approximant of s^(1/2), largest?",
        goal="A rational function's phase returns to a multiple of 90 degrees at both ends; a "
             "lead's peak sits at the geometric mean of its corners.",
        kind="number",
        what="the frequency of the phase peak in rad/s",
        reference=_phase_peak_frequency,
        rtol=1e-3,
        mistakes=[
            Mistake("gave a corner frequency (1/3 or 3) instead of their geometric mean",
                    "That is a corner; the phase peaks at the geometric mean of the zero and "
                    "pole corners.",
                    band=Band(high=1e-3, centres=lambda: [1 / 3, 3])),
            Mistake("gave the peak phase instead of its frequency",
                    "That is the peak phase in degrees; the exercise asks where it occurs.",
                    wrong=_peak_phase_deg),
        ],
    ),
]
