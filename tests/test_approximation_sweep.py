"""Every approximation of s^q is what the documentation says, on a grid of q, band and order.

For each method, q in QS, each band of DECADES (placed at several centres) and every
order from 1 to the method's maximum, ``approximation_zpk`` either refuses with a
ValueError that gives the reason, or returns an approximant that

* has the documented degree (module table of :mod:`fotools.approximations`);
* is stable and minimum phase: every pole and zero has Re < 0, except the refined
  Oustaloup filter's one documented root at s = 0 (a zero for q > 0, a pole for q < 0);
* has the phase and gain error that ``approximation_error`` reports, recomputed here
  independently from the zeros, poles and gain (sums of the factors' angles and log
  magnitudes, not the complex ratio that ``approximation_error`` forms);
* for Matsuda, interpolates s^q at its 2N + 1 points.

The refusals are exactly those the documented rules predict (Carlson: q = m/p with
p <= 10, and a 1/p approximant of degree ((p+1)^n - 1)/p <= 40); nothing else on this
grid is refused. Before the fix, Matsuda's double-precision inverse differences put
right-half-plane pole-zero pairs on bands of up to two decades from order 7, while the
phase error looked tiny (0.0003 degrees).
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from fotools.approximations import (
    _MAX_ORDER,
    APPROXIMATION_METHODS,
    approximation_error,
    approximation_zpk,
)

QS = (-0.9, -0.5, 0.3, 0.66, 0.9)
DECADES = (0.5, 1, 2, 4, 8, 12)
CENTRES = (1.0, 1e-3, 30.0, 1.0, 1e2, 0.1)  # one per band: the scale must not matter
POINTS = 201


def _band(i):
    half = 10.0 ** (DECADES[i] / 2)
    return CENTRES[i] / half, CENTRES[i] * half


def _carlson_refused(q, order):
    """The documented rule: q is read as the nearest m/p with p <= 10 (0.66 as 2/3, never
    refused for that), and the degree of 1/p's approximant is at most 40."""
    p = Fraction(q).limit_denominator(10).denominator
    return ((p + 1) ** order - 1) // p > 40


def _degree(method, q, order):
    if method == "carlson":
        frac = Fraction(q).limit_denominator(10)
        return abs(frac.numerator) * ((frac.denominator + 1) ** order - 1) // frac.denominator
    return {"oustaloup": 2 * order + 1, "refined-oustaloup": order + 2,
            "matsuda": order, "cfe": order}[method]


def _errors_from_factors(h, q, lo, hi):
    """Largest |phase - 90 q| (degrees) and |20 log10(|H| / w^q)| (dB) on the band, from the
    angles and log magnitudes of the factors (jw - z), (jw - p) and of the gain."""
    w = np.geomspace(lo, hi, POINTS)
    jw = 1j * w[:, None]
    phase = (np.sum(np.angle(jw - h.zeros), axis=1) - np.sum(np.angle(jw - h.poles), axis=1)
             + (0.0 if h.gain > 0 else np.pi))
    dphi = (phase - q * np.pi / 2 + np.pi) % (2 * np.pi) - np.pi
    logmag = (np.sum(np.log10(np.abs(jw - h.zeros)), axis=1)
              - np.sum(np.log10(np.abs(jw - h.poles)), axis=1)
              + np.log10(abs(h.gain)) - q * np.log10(w))
    return float(np.degrees(np.max(np.abs(dphi)))), float(20 * np.max(np.abs(logmag)))


@pytest.mark.parametrize("q", QS)
@pytest.mark.parametrize("method", APPROXIMATION_METHODS)
def test_every_accepted_approximation_is_stable_minimum_phase_and_measured_right(method, q):
    refused, accepted = [], 0
    for i in range(len(DECADES)):
        lo, hi = _band(i)
        for order in range(1, _MAX_ORDER[method] + 1):
            where = (method, q, DECADES[i], order)
            try:
                h = approximation_zpk(q, method=method, band=(lo, hi), order=order)
            except ValueError as err:
                assert "order" in str(err) or "q=" in str(err), (where, str(err))
                refused.append(order)
                continue
            accepted += 1
            assert h.degree == h.zeros.size == _degree(method, q, order), where
            zeros, poles = h.zeros, h.poles
            if method == "refined-oustaloup":  # the published filter's root exactly at s = 0
                at0 = zeros if q > 0 else poles
                origin = at0 == 0
                assert origin.sum() == 1 and np.sum(np.concatenate([zeros, poles]) == 0) == 1, \
                    where
                if q > 0:
                    zeros = zeros[~origin]
                else:
                    poles = poles[~origin]
            assert np.all(poles.real < 0), (where, poles[poles.real >= 0])
            assert np.all(zeros.real < 0), (where, zeros[zeros.real >= 0])
            # the reported error is the error, recomputed from the factors
            e = approximation_error(q, h, band=(lo, hi), points=POINTS)
            phase_deg, gain_db = _errors_from_factors(h, q, lo, hi)
            assert np.isfinite(e.phase_deg) and np.isfinite(e.gain_db), where
            assert e.phase_deg == pytest.approx(phase_deg, abs=1e-8), where
            assert e.gain_db == pytest.approx(gain_db, abs=1e-8), where
            if method == "matsuda":  # it interpolates s^q at its 2N + 1 points
                x = np.geomspace(lo, hi, 2 * order + 1)
                val = h.gain * np.prod((x[:, None] - h.zeros) / (x[:, None] - h.poles), axis=1)
                np.testing.assert_allclose(val, x**q, rtol=1e-8, err_msg=str(where))
    # refused exactly where the documented rules say, the same on every band
    expected = [n for n in range(1, _MAX_ORDER[method] + 1)
                if method == "carlson" and _carlson_refused(q, n)]
    assert refused == expected * len(DECADES)
    assert accepted == len(DECADES) * (_MAX_ORDER[method] - len(expected))
