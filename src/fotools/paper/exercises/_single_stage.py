"""Exercises of the chapter on the single-stage question (book/single_stage.md)."""

from __future__ import annotations

import math

import numpy as np
import sympy as sp

from ._api import FO
from ._core import Exercise, Measure, Mistake

__all__ = ["EXERCISES"]

WGC1 = 3.0   # ex-single-stage-1: the DC motor's crossover, rad/s


def _fo():
    return FO


def _pm_min_parts() -> tuple[float, float]:
    """(base phase margin, smallest lead in degrees) of one flat-phase stage at WGC1."""
    fo = _fo()
    tg = fo.design.shaper_targets(fo.dc_motor(), fo.paper.cases.dc_motor_controller(), wgc=WGC1)
    q_max = fo.design.Q_MAX
    lead = 0.5 * q_max * math.asin(2 * abs(tg.base_slope) / q_max)
    return float(tg.base_pm_deg), math.degrees(lead)


def _stage_optimum() -> np.ndarray:
    """[u at the largest slope u/(1+u^2), phase per unit order atan(1/u) there], by sympy."""
    u = sp.symbols("u", positive=True)
    slope = u / (1 + u**2)
    crit = sp.solve(sp.diff(slope, u), u)[0]
    return np.array([float(crit), float(sp.atan(1 / crit))])


def _which_condition(ans) -> Measure:
    if not isinstance(ans, str | int) or isinstance(ans, bool):
        return Measure(False, "this exercise expects the condition in words (a string such as "
                              f"'roll-off') or its number; got {type(ans).__name__}.")
    word = str(ans).strip().lower()
    if "roll" in word or word in ("2", "second", "the second"):
        return Measure(True, "right: the second condition, the loop must still roll off; a "
                             "net lead makes the biproper loop cross over again.")
    return Measure(False, f"your answer {ans!r} does not name the condition that stops the "
                          "multi-stage designs.")


EXERCISES = [
    Exercise(
        label="ex-single-stage-1",
        chapter="single_stage",
        summary=f"For the DC motor with its PI controller at w_gc = {WGC1:g} rad/s, give the "
                "smallest phase margin (degrees) that one flat-phase stage can give.",
        goal="Use the single-stage condition: one stage must add a lead of at least "
             "(q_max/2) asin(2|sigma_0|/q_max) to cancel the loop's phase slope sigma_0.",
        kind="number",
        what="the smallest phase margin in degrees",
        reference=lambda: sum(_pm_min_parts()),
        rtol=1e-3,
        mistakes=[
            Mistake("gave the smallest lead only, without the loop's own margin",
                    "That is the smallest lead the stage must add; the margin is the loop's "
                    "own margin at w_gc plus that lead.",
                    wrong=lambda: _pm_min_parts()[1]),
            Mistake("gave the loop's own margin (no lead)",
                    "That is the margin without a shaper; one flat-phase stage must add a "
                    "lead to cancel the slope.",
                    wrong=lambda: _pm_min_parts()[0]),
            Mistake("added the lead in radians",
                    "The lead from the asin formula is in radians: convert it to degrees "
                    "before adding it to the margin.",
                    wrong=lambda: _pm_min_parts()[0] + math.radians(_pm_min_parts()[1])),
        ],
    ),
    Exercise(
        label="ex-single-stage-2",
        chapter="single_stage",
        summary="For the slope per unit order of a stage, u/(1+u^2) with u = a/w, give [the u "
                "where it is largest, the phase per unit order there in radians].",
        goal="A shifted stage flattens most where its shift equals the frequency (u = 1), and "
             "there it gives pi/4 of phase per unit order.",
        kind="array",
        what="[u, phase per unit order in radians]",
        reference=_stage_optimum,
        rtol=1e-3,  # 0.7854 for pi/4 (4 significant figures) passes
        mistakes=[
            Mistake("gave the phase in degrees",
                    "Your phase is in degrees; give it in radians (pi/4).",
                    wrong=lambda: _stage_optimum() * [1, 180 / np.pi]),
            Mistake("gave the largest slope 1/2 instead of the phase",
                    "1/2 is the largest slope u/(1+u^2); the phase per unit order is "
                    "atan(1/u).",
                    wrong=lambda: np.array([1.0, 0.5])),
        ],
    ),
    Exercise(
        label="ex-single-stage-3",
        chapter="single_stage",
        summary="Which of the two conditions (the single-stage slope condition, or that the "
                "loop must still roll off) stops the two- and three-stage designs for the "
                "dead-time loop at its own crossover? Answer in words.",
        goal="See that flattening needs a net lead, and that a net lead on a biproper loop "
             "breaks the roll-off: the second condition, not the first, is the limit.",
        kind="custom",
        what="the condition",
        expected="a string (or the condition's number)",
        reference=lambda: "roll-off",
        evaluate=_which_condition,
        mistakes=[
            Mistake("named the slope condition (the phase to add can be found)",
                    "More stages can supply the slope; what fails is the roll-off: a net lead "
                    "makes the biproper loop cross over again.",
                    test=lambda a: isinstance(a, str) and ("slope" in a.lower()
                                                           or "flat" in a.lower())),
        ],
    ),
]
