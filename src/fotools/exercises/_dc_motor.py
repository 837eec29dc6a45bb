"""Exercises of the case study "DC motor speed control" (book/dc_motor.md, eq. 17-21)."""

from __future__ import annotations

import control as ct
import numpy as np

from ._core import Exercise, Measure, Mistake

__all__ = ["EXERCISES"]

KP, KI, KD = 1.64, 2.64, 0   # eq. 18
ZETA_CLAIM, WN_CLAIM = 0.8, 3.0  # the paper's claim for the PI loop (Section III-A)


def _fo():
    import fotools

    return fotools


def _cl_poles() -> np.ndarray:
    fo = _fo()
    return np.asarray(fo.closed_loop_modes(fo.pid(KP, KI, KD) * fo.dc_motor()).poles)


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
    try:
        arr = np.asarray(ans, dtype=complex).ravel()
    except (TypeError, ValueError):
        return Measure(False, "this exercise expects an array of numbers (the poles); got "
                              f"{type(ans).__name__}.")
    if isinstance(ans, str) or not np.all(np.isfinite(arr)):
        return Measure(False, "this exercise expects an array of finite numbers (the poles).")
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
        label="ex-dc_motor-1",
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
        label="ex-dc_motor-2",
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
]
