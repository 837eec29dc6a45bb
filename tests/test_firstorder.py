"""First-order Carlson form (fotools.firstorder, eq. 4-8).

References: the paper's eq. 4 (alpha = (p+m)/(p-m) for s^(-m/p)), eq. 6 and 8, eq. 20
(alpha = 0.5 is s^0.33), the closed form 2*atan(q) of the bilinear phase at 1 rad/s
(tan of the difference of atan(1/alpha) and atan(alpha)), and the corner frequencies
of the zero and pole.
"""

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import fotools as fo

Q = [Fraction(1, 2), Fraction(1, 3), Fraction(-1, 2), Fraction(2, 3), Fraction(-9, 10), 0.25, -0.1]


@pytest.mark.parametrize("m, p", [(1, 2), (1, 3), (2, 3), (3, 10), (9, 10)])
def test_eq4_alpha_for_integrator(m, p):
    # eq. 4: s^(-m/p) has alpha = (p+m)/(p-m) > 1, eq. 6: m/p = (alpha-1)/(alpha+1)
    alpha = fo.alpha_from_q(Fraction(-m, p))
    assert alpha == pytest.approx((p + m) / (p - m), rel=1e-14)
    assert (alpha - 1) / (alpha + 1) == pytest.approx(m / p, rel=1e-14)


@pytest.mark.parametrize("m, p", [(1, 2), (1, 3), (3, 10)])
def test_eq8_alpha_for_differentiator(m, p):
    # eq. 8: q = (1-alpha)/(1+alpha) with alpha = (p-m)/(p+m) < 1
    alpha = fo.alpha_from_q(Fraction(m, p))
    assert alpha == pytest.approx((p - m) / (p + m), rel=1e-14)
    assert alpha < 1


def test_eq20_alpha_half_is_one_third():
    # paper, eq. 20: (s+0.5)/(0.5 s+1) "is a FO differentiator of order 0.33"
    assert fo.q_from_alpha(0.5) == pytest.approx(1 / 3, rel=1e-14)


@given(st.floats(min_value=-0.999, max_value=0.999).filter(lambda q: abs(q) > 1e-6))
def test_alpha_q_round_trip(q):
    assert fo.q_from_alpha(fo.alpha_from_q(q)) == pytest.approx(q, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("q", Q)
def test_phase_at_one_rad_per_s_has_sign_of_q(q):
    # closed form: arg((j+alpha)/(alpha j+1)) = atan(1/alpha) - atan(alpha) = 2 atan(q);
    # so alpha < 1 (q > 0) boosts phase and alpha > 1 (q < 0) lags: eq. 4-5 are right
    H = fo.carlson_first_order(q)
    phase = np.angle(H(1j))
    assert phase == pytest.approx(2 * np.arctan(float(q)), abs=1e-13)
    assert np.sign(phase) == np.sign(float(q))
    assert abs(H(1j)) == pytest.approx(1.0, rel=1e-13)


@pytest.mark.parametrize("q", Q)
def test_first_order_is_one_step_of_eq3(q):
    # eq. 3 with H0 = 1, G = s, q = m/p gives ((p+m) s + (p-m)) / ((p-m) s + (p+m))
    f = Fraction(q).limit_denominator(10)
    m, p = f.numerator, f.denominator
    w = np.logspace(-2, 2, 41)
    s = 1j * w
    ref = ((p + m) * s + (p - m)) / ((p - m) * s + (p + m))
    H = fo.carlson_first_order(f)
    np.testing.assert_allclose(H(s), ref, rtol=1e-13)


@pytest.mark.parametrize("q", Q)
def test_valid_band_is_zero_and_pole_corners(q):
    H = fo.carlson_first_order(q)
    corners = sorted(np.abs(np.concatenate([H.zeros(), H.poles()])))
    band = fo.firstorder.valid_band(q)
    assert band.w_low == pytest.approx(corners[0], rel=1e-12)
    assert band.w_high == pytest.approx(corners[1], rel=1e-12)
    assert band.w_low * band.w_high == pytest.approx(1.0, rel=1e-12)  # centred at 1 rad/s


@pytest.mark.parametrize("q", Q)
def test_phase_largest_at_one_rad_per_s(q):
    # bilinear (b1 s + b0)/(a1 s + a0) has its phase extremum at sqrt(b0 a0 / (b1 a1)) = 1
    w = np.logspace(-3, 3, 60001)
    H = fo.carlson_first_order(q)
    ph = np.abs(np.angle(H(1j * w)))
    assert w[np.argmax(ph)] == pytest.approx(1.0, rel=1e-3)


@pytest.mark.parametrize("bad", [1.0, -1.0, 0.0, 1.5, float("nan"), float("inf")])
@pytest.mark.parametrize("func", [fo.alpha_from_q, fo.carlson_first_order,
                                  fo.firstorder.valid_band])
def test_bad_q(func, bad):
    with pytest.raises(ValueError, match="q"):
        func(bad)


@pytest.mark.parametrize("bad", [0.0, -1.0, 1.0, float("nan"), float("inf")])
def test_bad_alpha(bad):
    with pytest.raises(ValueError, match="alpha"):
        fo.q_from_alpha(bad)


def test_q_wrong_type():
    with pytest.raises(TypeError, match="q"):
        fo.alpha_from_q("0.5")
