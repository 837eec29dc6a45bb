"""Exercises of the case study "Dead-time plant" (book/dead_time.md, eq. 22-24)."""

from __future__ import annotations

import control as ct
import numpy as np
from scipy.optimize import fsolve

from ._api import FO
from ._core import Exercise, Measure, Mistake

__all__ = ["EXERCISES"]

KP, KI, KD = 0.364, 0.22, 0.149   # eq. 23
GAIN_LOW, GAIN_HIGH = 0.7, 1.4     # ex-dead-time-3: a 2x range of loop gains
N_GAINS = 5
SPREAD_MAX_PCT = 2.0               # ex-dead-time-3: iso-damped = spread below 2 points
OVERSHOOT_MIN_PCT = 5.0            # ... with a real overshoot to keep constant
T_FINAL, DT = 80.0, 0.02           # simulation horizon and step, s (exact dead time)
DESIGN_WGC, DESIGN_PM_DEG = 0.3, 60.0  # the worked design's crossover and phase margin


def _fo():
    return FO


def _iso():
    return FO


def _plant():
    return _fo().foptd()


def _loop(shaper=None):
    """The exact open loop G_c G_ph G_p e^{-s} (eq. 22-23), G_ph = 1 when shaper is None."""
    fo, P = _fo(), _plant()
    rational = fo.pid(KP, KI, KD) * P.rational
    if shaper is not None:
        rational = rational * shaper
    return fo.fractional.exact_loop(rational, delay=P.delay)


def _pm_deg(loop) -> float:
    iso = _iso()
    return iso.phase_margin_deg(loop, iso.gain_crossover(loop)[0])


def _pade_pm_deg(order: int) -> float:
    """Phase margin with the delay replaced by a Pade approximant, by python-control.

    (``Loop.phase_deg`` adds 360 degrees for right-half-plane zeros such
    as the Pade zero, so the rational loop is measured with ct.stability_margins.)
    """
    fo, P = _fo(), _plant()
    num, den = ct.pade(P.delay, order)
    return float(ct.stability_margins(fo.pid(KP, KI, KD) * P.rational * ct.tf(num, den))[1])


def _slope_deg_dec(loop) -> float:
    iso = _iso()
    return float(iso.phase_slope_deg_per_decade(loop, iso.gain_crossover(loop)[0])[0])


def _lag(q: float, wc: float) -> ct.TransferFunction:
    """First-order Carlson form of s**q, centred at wc rad/s: (s/wc + alpha)/(alpha s/wc + 1)."""
    alpha = _fo().alpha_from_q(q)
    return ct.tf([1.0 / wc, alpha], [alpha / wc, 1.0])


def _flat_phase_design() -> ct.TransferFunction:
    """Worked design: a first-order shaper K0 (s/wc + alpha)/(alpha s/wc + 1) that makes the
    phase flat (phase_slope = 0) at DESIGN_WGC with margin DESIGN_PM_DEG, K0 for |L| = 1 there."""
    iso, w = _iso(), DESIGN_WGC

    def conditions(x):
        loop = _loop(_lag(float(np.tanh(x[0])), float(np.exp(x[1]))))
        return [loop.phase_deg(w)[0] + 180.0 - DESIGN_PM_DEG, iso.phase_slope(loop, w)[0]]

    x = fsolve(conditions, [np.arctanh(-0.2), np.log(w / 3)], xtol=1e-12)
    shaper = _lag(float(np.tanh(x[0])), float(np.exp(x[1])))
    return shaper * (1.0 / _loop(shaper).magnitude(w)[0])


def _spread(shaper):
    gains = np.geomspace(GAIN_LOW, GAIN_HIGH, N_GAINS)
    # unstable gains are reported in the verdict
    return _iso().overshoot_spread(_loop(shaper), gains, t_final=T_FINAL, dt=DT, warn=False)


def _evaluate_design(shaper: ct.TransferFunction) -> Measure:
    if len(shaper.poles()) and np.any(np.real(shaper.poles()) >= 0):
        return Measure(False, "your shaper has a pole in the closed right half-plane; a "
                              "shaper must be stable.")
    res = _spread(shaper)
    if not np.all(res.stable):
        bad = ", ".join(f"{g:.3g}" for g in res.gains[~res.stable])
        return Measure(False, f"with your shaper the loop is unstable at gains {bad}.")
    over = res.overshoot_pct
    lo, hi = float(np.min(over)), float(np.max(over))
    said = (f"with your shaper the overshoot runs from {lo:.3g} % to {hi:.3g} % over gains "
            f"{GAIN_LOW:g}..{GAIN_HIGH:g} (spread {res.spread_pct:.3g} points)")
    crit = (f"(criterion: spread <= {SPREAD_MAX_PCT:g} points, overshoot >= "
            f"{OVERSHOOT_MIN_PCT:g} %; exact dead time, dt = {DT:g} s)")
    if res.spread_pct > SPREAD_MAX_PCT:
        return Measure(False, f"{said}: not yet iso-damped {crit}.")
    if lo < OVERSHOOT_MIN_PCT:
        return Measure(False, f"{said}, but the lowest overshoot is below {OVERSHOOT_MIN_PCT:g} "
                              f"%: an overdamped loop has no damping to keep constant {crit}.")
    return Measure(True, f"{said}: iso-damped {crit}.")


EXERCISES = [
    Exercise(
        label="ex-dead-time-1",
        chapter="dead_time",
        summary="Give the phase margin, in degrees, of the PID loop of eq. 22-23 with the exact "
                "dead time e^{-s}.",
        goal="Evaluate a loop with exact dead time: e^{-j w L} adds -w L rad of phase and no gain.",
        kind="number",
        what="phase margin in degrees",
        reference=lambda: _pm_deg(_loop()),
        rtol=2e-3,
        mistakes=[
            Mistake("left out the dead time",
                    "That is the margin without the dead time: e^{-s} subtracts w_gc * 1 s "
                    "(in radians) of phase at crossover.",
                    wrong=lambda: _pm_deg(_fo().exact_loop(_fo().pid(KP, KI, KD)
                                                           * _plant().rational))),
            Mistake("replaced the delay by a first-order Pade approximation",
                    "That is the first-order Pade answer; the exact dead time gives a "
                    "different margin (the Pade phase lags less).",
                    wrong=lambda: _pade_pm_deg(1)),
            Mistake("gave radians instead of degrees",
                    "That is the margin in radians; give it in degrees.",
                    wrong=lambda: float(np.radians(_pm_deg(_loop())))),
        ],
    ),
    Exercise(
        label="ex-dead-time-2",
        chapter="dead_time",
        summary="Give the phase slope d(phase)/d(log10 w), in degrees per decade, of the same "
                "loop at its gain crossover.",
        goal="Measure how far a loop is from flat phase (the iso-damping condition) at crossover.",
        kind="number",
        what="phase slope in degrees per decade",
        reference=lambda: _slope_deg_dec(_loop()),
        rtol=2e-3,
        mistakes=[
            Mistake("gave rad per neper (d phase/d ln w) instead of degrees per decade",
                    "That is the slope in radians per unit of ln w; multiply by "
                    "180 ln(10)/pi for degrees per decade.",
                    wrong=lambda: float(_iso().phase_slope(
                        _loop(), _iso().gain_crossover(_loop())[0])[0])),
            Mistake("left out the dead time's slope -w L",
                    "The dead time's phase -w L also slopes: its contribution is -w L rad per "
                    "neper at w.",
                    wrong=lambda: _slope_deg_dec(_loop()) + float(
                        _iso().gain_crossover(_loop())[0]) * _plant().delay
                    * 180.0 * np.log(10) / np.pi),
        ],
    ),
    Exercise(
        label="ex-dead-time-3",
        chapter="dead_time",
        summary=f"Design a shaper G_ph (a transfer function; it may include a gain) that makes "
                f"the loop G_c G_ph G_p e^{{-s}} iso-damped over the 2x gain range "
                f"{GAIN_LOW:g}..{GAIN_HIGH:g}: measured overshoot spread <= "
                f"{SPREAD_MAX_PCT:g} points, overshoot >= {OVERSHOOT_MIN_PCT:g} %.",
        goal="Use the flat-phase condition as a design rule and verify it in the time domain, "
             "with the exact dead time, by the measured overshoot spread.",
        kind="custom",
        what="your shaper G_ph",
        expected="a control.TransferFunction (stable)",
        reference=_flat_phase_design,
        evaluate=_evaluate_design,
        mistakes=[
            Mistake("no shaper at all (G_ph = 1): the overshoot grows with the gain",
                    "Without shaping, the phase of this loop falls steeply through crossover, "
                    "so the margin changes with the gain: make the phase flat (phase slope 0) "
                    "at the crossover.",
                    test=lambda s: s.poles().size == 0 and s.zeros().size == 0),
            Mistake("used the paper's eq. 24 shaper in first-order form",
                    "The first-order form of eq. 24 adds lag but does not flatten the phase "
                    "over this range: the spread stays large. Aim for phase slope 0 at "
                    "crossover.",
                    test=lambda s: s.poles().size == 1 and _matches_eq24(s)),
        ],
    ),
]


def _eq24_first_order() -> ct.TransferFunction:
    """1/(s**0.66 + 1) with s**0.66 in its first-order form (eq. 9 with a = 1, inverted)."""
    return 1 / _fo().offset_shaper(0.66, 1.0)


def _matches_eq24(shaper) -> bool:
    w = np.logspace(-2, 2, 21)
    ref = _eq24_first_order()
    return bool(np.allclose(shaper(1j * w), ref(1j * w), rtol=1e-3))
