"""Exercises of the chapter "What would you use instead?" (book/alternatives.md)."""

from __future__ import annotations

from ._api import FO
from ._core import Exercise, Mistake

__all__ = ["EXERCISES"]

WGC1, PM1 = 0.5, 60.0  # ex-alternatives-1


def _kd(flat=True):
    return float(FO.pid_tuning(FO.foptd(), wgc=WGC1, pm_deg=PM1, flat=flat).Kd)


def _ideal_overshoot(wrong=False):
    pm = FO.paper.cases.foptd_case("exact").pm_deg
    gamma = pm / 90.0 if wrong else (180.0 - pm) / 90.0
    return float(FO.bodeideal.ideal_overshoot_pct(gamma))


EXERCISES = [
    Exercise(
        label="ex-alternatives-1",
        chapter="alternatives",
        summary="Tune the iso-damping PID (crossover, margin, flat phase) for the dead-time "
                "plant at wgc = 0.5 rad/s and a 60 degree margin; give Kd.",
        goal="See that the three conditions fix the three PID gains by a linear solve.",
        kind="number",
        what="Kd",
        reference=_kd,
        rtol=1e-3,
        mistakes=[
            Mistake("dropped the flat-phase condition",
                    "That is a PI meeting crossover and margin only (Kd = 0); the flat phase "
                    "is the third condition that sets Kd.",
                    wrong=lambda: _kd(flat=False)),
        ],
    ),
    Exercise(
        label="ex-alternatives-2",
        chapter="alternatives",
        summary="Give the step overshoot (%) of Bode's ideal loop with the dead-time case's "
                "phase margin.",
        goal="See that Bode's ideal loop fixes the overshoot by its margin alone.",
        kind="number",
        what="the overshoot in %",
        reference=_ideal_overshoot,
        rtol=1e-3,
        mistakes=[
            Mistake("gamma from the margin instead of from 180 - margin",
                    "The phase of (wgc/s)^gamma is -90 gamma, so the margin is 180 - 90 gamma: "
                    "gamma = (180 - PM)/90.",
                    wrong=lambda: _ideal_overshoot(wrong=True)),
        ],
    ),
]
