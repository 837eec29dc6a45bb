"""Tests of fotools.approximations: five rational approximations of s^q.

References: the exact (j w)^q; the interpolation conditions that define
Matsuda's method; the identity CFE [1/1] = Carlson's first-order form; the
refined Oustaloup filter's published gain (d/b)^q at the band centre; and the
existing carlson/oustaloup modules.
"""

from __future__ import annotations

import math
import re
from fractions import Fraction

import control as ct
import numpy as np
import pytest

import fotools as fo
from fotools.approximations import (
    APPROXIMATION_METHODS,
    approximate,
    approximation_error,
    approximation_zpk,
)

BAND = (1e-2, 1e2)
INNER = (1e-1, 1e1)
ORDERS = {
    "carlson": (1, 2, 3),
    "oustaloup": (1, 2, 4, 8),
    "refined-oustaloup": (1, 2, 4, 8),
    "matsuda": (1, 2, 4, 6, 8),
    "cfe": (1, 2, 4, 6, 8),
}
QS = (0.25, 1 / 3, 0.5, 2 / 3, 0.75, -0.25, -1 / 3, -0.5, -2 / 3, -0.75)


@pytest.mark.parametrize("method", APPROXIMATION_METHODS)
@pytest.mark.parametrize("q", QS)
def test_stable_and_minimum_phase(method, q):
    for order in ORDERS[method]:
        if method == "carlson" and order == 3 and abs(q) in (0.25, 0.75):
            continue  # degree 93: fine, but slow; orders 1-2 cover p = 4
        h = approximation_zpk(q, method=method, band=BAND, order=order)
        assert h.degree == h.zeros.size  # biproper
        origin = 1e-12 * max(1.0, float(np.max(np.abs(h.poles))))
        if method == "refined-oustaloup":
            # the published filter has a zero (q > 0) or pole (q < 0) exactly at s = 0
            at0 = h.zeros if q > 0 else h.poles
            assert np.sum(np.abs(at0) < origin) == 1
            poles = h.poles[np.abs(h.poles) >= origin]
            zeros = h.zeros[np.abs(h.zeros) >= origin]
        else:
            poles, zeros = h.poles, h.zeros
        assert np.all(poles.real < 0), (order, poles)
        assert np.all(zeros.real < 0), (order, zeros)
        # the system returned by approximate() has the same response
        sys = approximate(q, method=method, band=BAND, order=order)
        w = np.geomspace(*INNER, 7)
        got = np.asarray(sys(1j * w)).reshape(-1)
        assert np.allclose(got, h.response(w), rtol=1e-8)


@pytest.mark.parametrize(
    "method, order, phase_deg, gain_db",
    [
        # measured bounds inside [0.1, 10] for a band [1e-2, 1e2], q = 1/2
        ("carlson", 3, 0.01, 0.01),
        ("oustaloup", 8, 3.0, 0.05),      # edge effect reaches one decade in
        ("refined-oustaloup", 8, 0.3, 0.5),  # gain offset (d/b)^q = -0.46 dB, see below
        ("matsuda", 6, 0.5, 0.1),
        ("cfe", 6, 0.2, 0.1),
    ],
)
def test_accuracy_inside_the_band(method, order, phase_deg, gain_db):
    h = approximation_zpk(0.5, method=method, band=BAND, order=order)
    e = approximation_error(0.5, h, band=INNER)
    assert e.phase_deg < phase_deg
    assert e.gain_db < gain_db


@pytest.mark.parametrize("method", ["carlson", "refined-oustaloup", "matsuda", "cfe"])
def test_error_falls_with_order(method):
    errs = [approximation_error(0.5, approximation_zpk(0.5, method=method, band=BAND, order=n),
                                band=INNER).phase_deg for n in ORDERS[method][:3]]
    assert errs[0] > errs[1] > errs[2]


def test_oustaloup_two_decades_inside():
    h = approximation_zpk(0.5, method="oustaloup", band=(1e-3, 1e3), order=4)
    assert approximation_error(0.5, h, band=INNER).phase_deg < 0.6


def test_refined_oustaloup_published_gain():
    # at the centre the correcting factor is ~1, so |H| = (d/b)^q |(j wc)^q| with b = 10, d = 9
    h = approximation_zpk(0.5, method="refined-oustaloup", band=BAND, order=8)
    assert abs(h.response(1.0)[0]) == pytest.approx(0.9**0.5, rel=2e-3)


@pytest.mark.parametrize("q", [0.3, 0.5, -0.6])
def test_matsuda_interpolates_at_its_points(q):
    N = 4
    h = approximation_zpk(q, method="matsuda", band=BAND, order=N)
    x = np.geomspace(*BAND, 2 * N + 1)
    val = h.gain * np.prod(x[:, None] - h.zeros, axis=1) / np.prod(x[:, None] - h.poles, axis=1)
    assert np.allclose(val, x**q, rtol=1e-9)


@pytest.mark.parametrize("q", [0.5, 1 / 3, -0.5])
def test_cfe_first_order_is_carlsons(q):
    a = approximate(q, method="cfe", band=(0.5, 2.0), order=1)
    b = fo.carlson_first_order(q)
    w = np.geomspace(0.01, 100, 9)
    ref = ((1 + q) * 1j * w + (1 - q)) / ((1 - q) * 1j * w + (1 + q))
    assert np.allclose(np.asarray(a(1j * w)).reshape(-1), ref, rtol=1e-12)
    assert np.allclose(np.asarray(b(1j * w)).reshape(-1), ref, rtol=1e-12)


def test_same_as_existing_modules():
    w = np.geomspace(0.1, 10, 5)
    c = approximate(0.5, method="carlson", band=(0.25, 4.0), order=2)
    assert np.allclose(np.asarray(c(1j * w)).reshape(-1), fo.carlson_response(0.5, 2, w),
                       rtol=1e-9)
    o = approximate(0.5, method="oustaloup", band=BAND, order=3)
    ref = fo.approximations.oustaloup(0.5, w_low=BAND[0], w_high=BAND[1], order=3)
    assert np.allclose(np.asarray(o(1j * w)).reshape(-1), np.asarray(ref(1j * w)).reshape(-1))


def test_high_order_is_state_space():
    sys = approximate(2 / 3, method="carlson", band=(0.1, 10.0), order=3)
    assert isinstance(sys, ct.StateSpace) and sys.nstates == 42
    assert np.all(np.linalg.eigvals(sys.A).real < 0)
    e = approximation_error(2 / 3, sys, band=(0.1, 10.0))
    assert e.phase_deg < 0.05


def test_bad_input():
    with pytest.raises(ValueError, match="method"):
        approximate(0.5, method="grunwald", band=BAND, order=2)
    with pytest.raises(ValueError, match="q"):
        approximate(1.2, method="cfe", band=BAND, order=2)
    with pytest.raises(ValueError, match="band"):
        approximate(0.5, method="cfe", band=(10.0, 1.0), order=2)
    with pytest.raises(ValueError, match="band must span at most 30 decades, got 40"):
        approximation_zpk(0.5, method="matsuda", band=(1e-20, 1e20), order=2)
    with pytest.raises(ValueError, match="order"):
        approximate(0.5, method="matsuda", band=BAND, order=13)
    with pytest.raises(ValueError, match=r"p <= 10 for Carlson's approximant here"):
        approximate(Fraction(33, 50), method="carlson", band=BAND, order=1)
    with pytest.raises(TypeError, match="approximation"):
        approximation_error(0.5, "H", band=BAND)
    assert math.isfinite(approximation_error(0.5, approximate(0.5, method="cfe", band=BAND,
                                                              order=2), band=BAND).phase_deg)


@pytest.mark.parametrize("M", [1, 2, 4])
def test_refined_oustaloup_is_fomcons_formula(M):
    # FOMCON's oustapp(..., 'ref') / new_fod, written out here independently: 2M + 1 pairs
    # w'_k, w_k = wb mu^((k + M + 1/2 -+ r/2)/(2M + 1)), k = -M..M, mu = wh/wb, times
    # (d wh/b)^r (d s^2 + b wh s)/(d (1 - r) s^2 + b wh s + d r), b = 10, d = 9
    r, (wb, wh), b, d = 0.4, BAND, 10.0, 9.0
    k = np.arange(-M, M + 1)
    wkp = (wh / wb) ** ((k + M + 0.5 - 0.5 * r) / (2 * M + 1)) * wb
    wk = (wh / wb) ** ((k + M + 0.5 + 0.5 * r) / (2 * M + 1)) * wb
    w = np.geomspace(1e-4, 1e4, 41)
    s = 1j * w
    ref = ((d * wh / b) ** r * np.prod((s[:, None] + wkp) / (s[:, None] + wk), axis=1)
           * (d * s**2 + b * wh * s) / (d * (1 - r) * s**2 + b * wh * s + d * r))
    h = approximation_zpk(r, method="refined-oustaloup", band=BAND, order=2 * M + 1)
    assert np.allclose(h.response(w), ref, rtol=1e-12)


@pytest.mark.parametrize("method", APPROXIMATION_METHODS)
def test_frequency_scale_invariance(method):
    # s^q on the band c*(w_low, w_high) at c*w equals c^q times s^q on (w_low, w_high) at w;
    # every method's approximant must share this (the refined filter as printed does not,
    # its constant term d q assumes w_low w_high = 1: it is applied in s/wc here)
    q, c = 0.33 if method != "carlson" else 1 / 3, 0.265
    w = np.geomspace(1e-3, 1e3, 25)
    h1 = approximation_zpk(q, method=method, band=BAND, order=3)
    h2 = approximation_zpk(q, method=method, band=(c * BAND[0], c * BAND[1]), order=3)
    assert np.allclose(h2.response(c * w), c**q * h1.response(w), rtol=1e-9)


def test_refined_oustaloup_printed_formula_is_tied_to_one_rad_per_s():
    # the printed constant term d q assumes w_low w_high = 1: on [wc/100, 100 wc], wc = 0.265,
    # FOMCON's formula errs by about 21 degrees at wc/10 for q = 0.33 (2M + 1 = 5 pairs);
    # approximation_zpk, which applies it in s/wc, stays within a degree there
    r, M, wc, b, d = 0.33, 2, 0.265, 10.0, 9.0
    wb, wh = wc / 100, wc * 100
    k = np.arange(-M, M + 1)
    wkp = (wh / wb) ** ((k + M + 0.5 - 0.5 * r) / (2 * M + 1)) * wb
    wk = (wh / wb) ** ((k + M + 0.5 + 0.5 * r) / (2 * M + 1)) * wb
    s = 1j * wc / 10
    printed = ((d * wh / b) ** r * np.prod((s + wkp) / (s + wk))
               * (d * s**2 + b * wh * s) / (d * (1 - r) * s**2 + b * wh * s + d * r))
    assert abs(np.degrees(np.angle(printed)) - 90 * r) == pytest.approx(21.3, abs=0.1)
    h = approximation_zpk(r, method="refined-oustaloup", band=(wb, wh), order=2 * M + 1)
    assert abs(np.degrees(np.angle(h.response(wc / 10)[0])) - 90 * r) < 1.0


def test_one_order_limit_per_method_stated_in_one_table():
    # the module docstring's table holds each method's limits; every route obeys them
    import fotools.approximations as A

    table = re.findall(r'^``"([\w-]+)"``\s+.*?\s(\d+) to (\d+)', A.__doc__, re.M)
    rows = {method: (int(lo), int(hi)) for method, lo, hi in table}
    assert sorted(rows) == sorted(fo.APPROXIMATION_METHODS)
    loop = fo.Loop(factors=(fo.FractionalFactor(0.5),))
    for method, (lo, hi) in rows.items():
        band = (0.01, 100.0) if method != "matsuda" else (1e-3, 1e3)
        for bad in (lo - 1, hi + 1):
            with pytest.raises(ValueError, match=rf"order must be an integer in \[{lo}, {hi}\]"):
                approximation_zpk(0.5, method=method, band=band, order=bad)
            with pytest.raises(ValueError, match=rf"order must be an integer in \[{lo}, {hi}\]"):
                fo.realise(loop, bad, band=band, method=method)
        assert approximation_zpk(0.5, method=method, band=band, order=lo).degree >= 1
        assert fo.realise(loop, lo, band=band, method=method).factor_orders[0] >= 1
