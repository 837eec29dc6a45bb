"""Offset and shifted shapers (fotools.shapers, eq. 9-13).

References: the algebra of eq. 9 and 11 (s^q replaced by (s+alpha)/(alpha s+1), evaluated
independently here), a numerical argmax of the realisations' phase on a fine grid refined
by scipy's bounded minimiser (independent of the closed forms), and the exact responses
K(jw^q + a) and K(jw + a)^q from fotools.fractional.
"""

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

import fotools as fo
from fotools import shapers

CASES = [(0.5, 0.3), (Fraction(1, 3), 2.0), (-0.8, 5.8), (-0.99, 58.0), (0.66, 1.0),
         (0.2, 0.0), (-0.4, 0.01), (0.9, 100.0)]


def _numerical_peak(sys):
    """Extremum of |phase| of a TF: coarse log grid, then a bounded 1-D search."""
    w = np.logspace(-6, 6, 24001)
    ph = np.angle(sys(1j * w))
    i = int(np.argmax(np.abs(ph)))
    lo, hi = math.log(w[max(i - 1, 0)]), math.log(w[min(i + 1, w.size - 1)])
    res = minimize_scalar(lambda x: -abs(np.angle(sys(1j * math.exp(x)))), bounds=(lo, hi),
                          method="bounded", options={"xatol": 1e-10})
    return math.exp(res.x), math.degrees(np.angle(sys(1j * math.exp(res.x))))


@pytest.mark.parametrize("q, a", CASES)
@pytest.mark.parametrize("K", [1.0, 3.5])
def test_eq9_is_first_order_s_q_plus_a(q, a, K):
    alpha = (1 - float(q)) / (1 + float(q))
    s = 1j * np.logspace(-3, 3, 61)
    ref = K * ((s + alpha) / (alpha * s + 1) + a)
    np.testing.assert_allclose(fo.offset_shaper(q, a, K=K)(s), ref, rtol=1e-12)


@pytest.mark.parametrize("q, a", CASES)
@pytest.mark.parametrize("K", [1.0, 0.2])
def test_eq11_is_first_order_form_at_s_plus_a(q, a, K):
    alpha = (1 - float(q)) / (1 + float(q))
    s = 1j * np.logspace(-3, 3, 61)
    ref = K * ((s + a) + alpha) / (alpha * (s + a) + 1)
    np.testing.assert_allclose(fo.shifted_shaper(q, a, K=K)(s), ref, rtol=1e-12)


@pytest.mark.parametrize("q, a", CASES)
def test_eq10_against_numerical_argmax(q, a):
    w_num, ph_num = _numerical_peak(fo.offset_shaper(q, a))
    # optimiser tolerance ~1e-10 in ln w; flat top: frequency to 1e-5 relative
    assert shapers.offset_peak_frequency(q, a) == pytest.approx(w_num, rel=1e-5)
    assert shapers.offset_peak_phase_deg(q, a) == pytest.approx(ph_num, abs=1e-9)


@pytest.mark.parametrize("q, a", CASES)
def test_eq12_eq13_against_numerical_argmax(q, a):
    w_num, ph_num = _numerical_peak(fo.shifted_shaper(q, a))
    assert shapers.shifted_peak_frequency(q, a) == pytest.approx(w_num, rel=1e-5)
    assert shapers.shifted_peak_phase_deg(q, a) == pytest.approx(ph_num, abs=1e-9)


@settings(max_examples=60, deadline=None)
@given(q=st.floats(-0.98, 0.98).filter(lambda x: abs(x) > 0.02),
       a=st.floats(0.0, 50.0), K=st.floats(0.1, 10.0))
def test_closed_forms_match_argmax_for_any_q_and_a(q, a, K):
    for sys, peak in [(fo.offset_shaper(q, a, K=K),
                       (shapers.offset_peak_frequency(q, a), shapers.offset_peak_phase_deg(q, a))),
                      (fo.shifted_shaper(q, a, K=K),
                       (shapers.shifted_peak_frequency(q, a),
                        shapers.shifted_peak_phase_deg(q, a)))]:
        w_num, ph_num = _numerical_peak(sys)
        assert peak[0] == pytest.approx(w_num, rel=1e-4)
        assert peak[1] == pytest.approx(ph_num, abs=1e-7)
        assert shapers.bilinear_phase_peak(sys) == pytest.approx(peak, rel=1e-12)


@pytest.mark.parametrize("q", [0.5, -0.5, Fraction(1, 3), 0.9])
def test_a_zero_gives_first_order_peak(q):
    # a = 0: both shapers are (s+alpha)/(alpha s+1), peak 2*atan(q) at 1 rad/s
    for w_r, ph in [(shapers.offset_peak_frequency(q, 0.0), shapers.offset_peak_phase_deg(q, 0.0)),
                    (shapers.shifted_peak_frequency(q, 0.0),
                     shapers.shifted_peak_phase_deg(q, 0.0))]:
        assert w_r == pytest.approx(1.0, rel=1e-14)
        assert ph == pytest.approx(math.degrees(2 * math.atan(float(q))), abs=1e-12)


@pytest.mark.parametrize("q, a", CASES)
def test_exact_operators_have_no_interior_peak(q, a):
    # the exact K(jw^q + a) and (jw + a)^q are monotone in phase: the peak of eq. 10-13
    # belongs to the first-order realisation, not to the operator it stands for
    w = np.logspace(-6, 6, 6001)
    offset = np.angle(fo.fractional.fractional_response(q, w) + a)
    shifted = fo.FractionalFactor(q, a=a).phase_rad(w)
    for ph in (offset, shifted):
        d = np.diff(ph)
        assert np.all(d >= -1e-12) or np.all(d <= 1e-12)


@pytest.mark.parametrize("q, a", CASES)
def test_offset_band_is_zero_and_pole_corners(q, a):
    H = fo.offset_shaper(q, a)
    corners = sorted(np.abs(np.concatenate([H.zeros(), H.poles()])))
    band = shapers.offset_band(q, a)
    assert band == pytest.approx(tuple(corners), rel=1e-12)
    # eq. 10's peak is their geometric mean
    assert shapers.offset_peak_frequency(q, a) == pytest.approx(math.sqrt(band[0] * band[1]),
                                                                   rel=1e-12)


@pytest.mark.parametrize("q, w_r", [(0.5, 1.5), (0.5, 2.9), (-0.5, 0.5), (Fraction(1, 3), 1.0)])
def test_offset_design_round_trip(q, w_r):
    a = shapers.offset_a_for_peak(q, w_r)
    assert a >= 0
    assert shapers.offset_peak_frequency(q, a) == pytest.approx(w_r, rel=1e-10)


@pytest.mark.parametrize("q, w_r", [(0.5, 1.0), (0.5, 10.0), (-0.8, 9.3533), (-0.99, 122.0)])
def test_shifted_design_round_trip(q, w_r):
    a = shapers.shifted_a_for_peak(q, w_r)
    assert a >= 0
    assert shapers.shifted_peak_frequency(q, a) == pytest.approx(w_r, rel=1e-10)


@pytest.mark.parametrize("q, w_r", [(0.5, 0.9), (0.5, 3.0), (0.5, 5.0), (-0.5, 1.2), (-0.5, 1 / 3)])
def test_offset_design_out_of_reach(q, w_r):
    # eq. 10 ranges over [1, 1/alpha): the offset cannot move the peak past the pole corner
    with pytest.raises(ValueError, match="omega_r"):
        shapers.offset_a_for_peak(q, w_r)


def test_shifted_design_below_one_refused():
    with pytest.raises(ValueError, match="omega_r"):
        shapers.shifted_a_for_peak(0.5, 0.5)


@pytest.mark.parametrize("func", [fo.offset_shaper, fo.shifted_shaper, shapers.offset_band,
                                  shapers.offset_peak_frequency, shapers.offset_peak_phase_deg,
                                  shapers.shifted_peak_frequency, shapers.shifted_peak_phase_deg])
@pytest.mark.parametrize("q, a, name", [(0.5, -1.0, "a"), (0.5, float("nan"), "a"),
                                        (1.0, 1.0, "q"), (0.0, 1.0, "q"), (-1.5, 1.0, "q"),
                                        (float("inf"), 1.0, "q")])
def test_bad_input(func, q, a, name):
    with pytest.raises(ValueError, match=name):
        func(q, a)


@pytest.mark.parametrize("K", [0.0, -1.0, float("inf")])
def test_bad_gain(K):
    for func in (fo.offset_shaper, fo.shifted_shaper):
        with pytest.raises(ValueError, match="K"):
            func(0.5, 1.0, K=K)


def test_bilinear_peak_rejects_other_systems():
    import control as ct
    with pytest.raises(ValueError, match="sys"):
        shapers.bilinear_phase_peak(ct.tf([1, 2, 1], [1, 3, 1]))
    with pytest.raises(ValueError, match="sys"):
        shapers.bilinear_phase_peak(ct.tf([1, -1], [1, 1]))
