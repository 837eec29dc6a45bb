"""Exercises of the chapter "Does the approximation matter?" (book/approximation.md)."""

from __future__ import annotations

import math

import numpy as np

from ._api import FO
from ._core import Exercise, Mistake

__all__ = ["EXERCISES"]

Q1, BAND1, INNER1, TOL1_DEG = 0.5, (1e-2, 1e2), (0.1, 10.0), 1.0  # ex-approximation-1
Q2, N2 = 0.5, 8  # ex-approximation-2


def _smallest_matsuda(band):
    fo = FO
    for n in range(1, 13):
        h = fo.approximation_zpk(Q1, method="matsuda", band=BAND1, order=n)
        if fo.approximation_error(Q1, h, band=band).phase_deg < TOL1_DEG:
            return n
    raise RuntimeError("no Matsuda order up to 12 meets the tolerance")  # pragma: no cover


def _centre_gain_db():
    h = FO.approximation_zpk(Q2, method="refined-oustaloup", band=BAND1, order=N2)
    return float(20 * np.log10(abs(h.response(1.0)[0])))


EXERCISES = [
    Exercise(
        label="ex-approximation-1",
        chapter="approximation",
        summary="Find the smallest Matsuda order N whose approximation of s^0.5 over "
                "[1e-2, 1e2] rad/s keeps the phase within 1 degree of 45 on [0.1, 10] rad/s.",
        goal="See that an approximation is accurate only inside its band, so the order you need "
             "depends on where you check it.",
        kind="number",
        what="the order N",
        reference=lambda: _smallest_matsuda(INNER1),
        rtol=0.0,
        atol=0.5,
        mistakes=[
            Mistake("checked the whole design band instead of [0.1, 10]",
                    "That order keeps 1 degree over the whole band [1e-2, 1e2]; the question "
                    "asks for the inner band [0.1, 10] only.",
                    wrong=lambda: _smallest_matsuda(BAND1)),
        ],
    ),
    Exercise(
        label="ex-approximation-2",
        chapter="approximation",
        summary="Give the gain (dB) of the refined Oustaloup filter of s^0.5 (N = 8, band "
                "[1e-2, 1e2]) at the band centre, 1 rad/s, where |s^0.5| = 1.",
        goal="See the published filter's gain offset (d/b)^q, with b = 10 and d = 9.",
        kind="number",
        what="the gain in dB",
        reference=_centre_gain_db,
        rtol=0.01,
        atol=0.005,
        mistakes=[
            Mistake("sign of the offset",
                    "The filter is too low, not too high: (d/b)^q < 1 for d = 9 < b = 10.",
                    wrong=lambda: -_centre_gain_db()),
            Mistake("offset without the exponent q",
                    "The offset factor is (d/b)^q, not d/b: multiply the dB by q.",
                    wrong=lambda: 20 * math.log10(0.9)),
        ],
    ),
]
