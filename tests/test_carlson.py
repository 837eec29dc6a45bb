"""Carlson's iteration (fotools._carlson, eq. 1-3).

References: the exact phase q*90 deg of s^q (Section II-B); the order recurrence
d_i = (p+1) d_{i-1} + 1 (counted here independently); an independent sympy computation
of the same recurrence; the exact Routh-Hurwitz test in integers (written here, not in
fotools) for stability and minimum phase; the symmetry H(1/s) = 1/H(s); the fixed point
H^2 = G of eq. 3 as printed, whose step map has derivative 1 - 2q there.
"""

import math
from fractions import Fraction

import numpy as np
import pytest
import sympy as sp
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import fotools as fo
from fotools import approximations

# every q = m/p in (0, 1) in lowest terms with p <= 10, both signs
ORDERS = sorted(
    {Fraction(m, p) for p in range(2, 11) for m in range(1, p)}
    | {-Fraction(m, p) for p in range(2, 11) for m in range(1, p)}
)
POSITIVE = [q for q in ORDERS if q > 0]


def _phase_error_deg(q, n, w, about=1.0):
    H = fo.carlson_response(q, n, w, about=about)
    return np.degrees(np.angle(H)) - 90 * float(q)


def _one_degree_band(q, n):
    """Contiguous band around 1 rad/s where the phase error is below 1 degree."""
    w = np.logspace(-6, 6, 12001)
    ok = np.abs(_phase_error_deg(q, n, w)) < 1.0
    i0 = 6000  # w = 1
    if not ok[i0]:
        return None
    lo = i0
    while lo > 0 and ok[lo - 1]:
        lo -= 1
    hi = i0
    while hi < w.size - 1 and ok[hi + 1]:
        hi += 1
    return w[lo], w[hi]


def _hurwitz(coeffs):
    """Exact Routh test (integer rows, content divided out): True iff all roots in Re < 0."""
    c = [int(x) for x in coeffs]
    if any(x <= 0 for x in c):
        return False
    r0, r1 = c[0::2], c[1::2]
    while r1:
        if r1[0] <= 0:
            return False
        r1p = r1 + [0] * (len(r0) - len(r1))
        new = [r1[0] * r0[i + 1] - r0[0] * r1p[i + 1] for i in range(len(r0) - 1)]
        while new and new[-1] == 0:
            new.pop()
        g = 0
        for x in new:
            g = math.gcd(g, x)
        new = [x // g for x in new] if g else new
        r0, r1 = r1, new
    return True


# -- order, exact coefficients ---------------------------------------------------


@pytest.mark.parametrize("p", [2, 3, 4, 7, 10])
@pytest.mark.parametrize("n", [1, 2, 3])
def test_order_of_the_root_approximant(p, n):
    d = 0
    for _ in range(n):  # each step: H * (degree p d + 1) / (degree p d + 1)
        d = (p + 1) * d + 1
    poly = fo.carlson_polynomials(Fraction(1, p), n)
    order = approximations.carlson_order(Fraction(1, p), n)
    assert len(poly.num) - 1 == len(poly.den) - 1 == d == order


def test_orders_for_square_root_from_notes():
    # NOTES.md: 1, 4, 13, 40 for p = 2
    assert [len(fo.carlson(0.5, n).den[0][0]) - 1 for n in (1, 2, 3, 4)] == [1, 4, 13, 40]


@pytest.mark.parametrize("q, n", [(Fraction(2, 3), 2), (Fraction(-3, 4), 1), (Fraction(3, 10), 2)])
def test_m_over_p_multiplies_order_by_m(q, n):
    m, p = abs(q.numerator), q.denominator
    assert approximations.carlson_order(q, n) == m * approximations.carlson_order(Fraction(1, p), n)
    assert len(fo.carlson_polynomials(q, n).den) - 1 == approximations.carlson_order(q, n)


@pytest.mark.parametrize("q, n", [(Fraction(1, 2), 3), (Fraction(1, 3), 2), (Fraction(2, 3), 2),
                                  (Fraction(-1, 4), 2)])
def test_exact_polynomials_match_sympy(q, n):
    # independent route: sympy rational functions, cancelled at each step
    s = sp.symbols("s")
    m, p = abs(q.numerator), q.denominator
    H = sp.Integer(1)
    for _ in range(n):
        H = sp.cancel(H * ((p - 1) * H**p + (p + 1) * s) / ((p + 1) * H**p + (p - 1) * s))
    H = H**m if q > 0 else 1 / H**m
    num, den = sp.fraction(sp.cancel(H))
    ref_num = [int(c) for c in sp.Poly(num, s).all_coeffs()]
    ref_den = [int(c) for c in sp.Poly(den, s).all_coeffs()]
    poly = fo.carlson_polynomials(q, n)
    # same rational function: cross-multiplied coefficients agree exactly
    assert len(poly.num) == len(ref_num) and len(poly.den) == len(ref_den)
    assert all(a * ref_den[0] == b * poly.den[0] for a, b in zip(poly.num, ref_num, strict=True))
    assert all(a * ref_den[0] == b * poly.den[0] for a, b in zip(poly.den, ref_den, strict=True))


@pytest.mark.parametrize("q", [Fraction(1, 2), Fraction(-2, 3), Fraction(3, 7)])
@pytest.mark.parametrize("n", [1, 2, 3])
def test_numerator_is_reversed_denominator(q, n):
    # H(1/s) = 1/H(s) at 1 rad/s is equivalent to num(s) = s^d den(1/s)
    poly = fo.carlson_polynomials(q, n)
    assert poly.num == poly.den[::-1]


def test_coefficients_grow_past_1e20_by_order_40():
    # NOTES.md: the coefficients span more than 1e20 by order 40
    poly = fo.carlson_polynomials(0.5, 4)
    assert max(poly.den) / min(poly.den) > 1e20


# -- the transfer function and the pointwise response agree ----------------------


@pytest.mark.parametrize("q, n", [(0.5, 4), (Fraction(1, 3), 3), (Fraction(-2, 3), 3),
                                  (Fraction(9, 10), 1), (Fraction(3, 10), 2), (0.25, 2)])
@pytest.mark.parametrize("about", [1.0, 0.1, 25.0])
def test_transfer_function_matches_iterated_response(q, n, about):
    w = about * np.logspace(-4, 4, 401)
    H = fo.carlson(q, n, about=about)
    # tolerance: rounding of expanded coefficients, order <= 42 here
    np.testing.assert_allclose(H(1j * w), fo.carlson_response(q, n, w, about=about), rtol=1e-8)


@pytest.mark.parametrize("p", [2, 3, 5, 10])
def test_one_step_is_the_first_order_form(p):
    # n = 1 for 1/p: alpha = (p-1)/(p+1) = (1-q)/(1+q), eq. 7-8
    w = np.logspace(-3, 3, 61)
    np.testing.assert_allclose(fo.carlson(Fraction(1, p), 1)(1j * w),
                               fo.carlson_first_order(Fraction(1, p))(1j * w), rtol=1e-13)


def test_m_over_p_is_a_power_of_one_over_p():
    # documented route 1/p -> m/p: H_{2/3} = (H_{1/3})^2, not the first-order form of 2/3
    w = np.logspace(-3, 3, 61)
    H13 = fo.carlson_first_order(Fraction(1, 3))(1j * w)
    np.testing.assert_allclose(fo.carlson(Fraction(2, 3), 1)(1j * w), H13**2, rtol=1e-13)


# -- convergence of the phase to q*90 deg --------------------------------------------


@pytest.mark.parametrize("q", ORDERS, ids=str)
def test_phase_converges_at_the_centre(q):
    err = [abs(_phase_error_deg(q, n, 1.0)[0]) for n in (1, 2, 3, 4)]
    assert all(b < a for a, b in zip(err, err[1:], strict=False)) or err[-1] < 1e-12
    # Newton converges quadratically: n = 4 is exact to rounding (reference: q*90 deg)
    assert err[3] < 1e-9


@pytest.mark.parametrize("q", ORDERS, ids=str)
def test_one_degree_band_widens_with_each_step(q):
    bands = [_one_degree_band(q, n) for n in (2, 3, 4)]
    assert all(b is not None for b in bands)
    for (lo1, hi1), (lo2, hi2) in zip(bands, bands[1:], strict=False):
        assert lo2 < lo1 / 3 and hi2 > 3 * hi1  # at least 3x wider on each side per step
    lo4, hi4 = bands[-1]
    assert lo4 < 1e-2 and hi4 > 1e2  # n = 4: four decades or more
    # log-symmetric about the centre (H(1/s) = 1/H(s)); grid resolution 1e-3 decade
    assert math.log10(lo4) == pytest.approx(-math.log10(hi4), abs=2e-3)


@pytest.mark.parametrize("q", POSITIVE, ids=str)
def test_phase_error_shrinks_across_a_fixed_band(q):
    w = np.logspace(-1, 1, 201)  # one decade either side of the centre
    worst = [np.max(np.abs(_phase_error_deg(q, n, w))) for n in (2, 3, 4, 5)]
    assert all(b < a for a, b in zip(worst, worst[1:], strict=False)) or worst[-1] < 1e-10
    assert worst[-1] < 1e-6


# -- properties ----------------------------------------------------------------------

fractions_p10 = st.builds(
    lambda p, m, sign: Fraction(sign * (m % (p - 1) + 1), p),
    st.integers(2, 10), st.integers(0, 100), st.sampled_from([1, -1]),
)


#: every q = m/p (p <= 10) and n <= 3 whose approximant has order <= 80 (66 of the 93;
#: the exact Routh test takes about 1 s at order 90 and 19 s at order 172, so the
#: larger ones are left out)
SMALL_APPROXIMANTS = [(Fraction(m, p), n) for p in range(2, 11) for m in range(1, p)
                      if math.gcd(m, p) == 1 for n in (1, 2, 3)
                      if approximations.carlson_order(Fraction(m, p), n) <= 80]


@pytest.mark.parametrize("q, n", SMALL_APPROXIMANTS, ids=str)
def test_stable_and_minimum_phase(q, n):
    # exact Routh test on the integer denominator (poles) and numerator (zeros); the
    # approximant of -q is the reciprocal, so its polynomials are the same two, swapped
    poly = fo.carlson_polynomials(q, n)
    assert _hurwitz(poly.den) and _hurwitz(poly.num)
    inverse = fo.carlson_polynomials(-q, n)
    assert (inverse.num, inverse.den) == (poly.den, poly.num)
    if approximations.carlson_order(q, n) <= 20:  # float poles of the returned TF agree
        H = fo.carlson(q, n)
        assert np.all(H.poles().real < 0) and np.all(H.zeros().real < 0)


def test_the_exact_routh_test_rejects_what_it_should():
    assert _hurwitz([1, 3, 3, 1])  # (s + 1)^3
    assert not _hurwitz([1, 0, 1])  # s^2 + 1: roots on the axis
    assert not _hurwitz([1, 1, 4, 30])  # a right-half-plane pair (Routh row 1, -26)
    assert not _hurwitz([1, -1, 2])


@settings(max_examples=40, deadline=None)
@given(q=fractions_p10, n=st.integers(1, 3),
       r=st.floats(0.05, 20.0), theta=st.floats(-3.0, 3.0).filter(lambda x: abs(x) > 1e-6))
def test_inverse_symmetry(q, n, r, theta):
    # H(1/s) = 1/H(s) for approximants centred at 1 rad/s, at any complex s
    assume(approximations.carlson_order(q, n) <= 20)
    H = fo.carlson(q, n)
    s = r * np.exp(1j * theta)
    with np.errstate(under="ignore"):  # tiny terms of high powers are harmless
        assume(abs(np.polyval(H.den[0][0], s)) > 1e-9 and abs(np.polyval(H.num[0][0], s)) > 1e-9)
        assert H(1 / s) * H(s) == pytest.approx(1.0, rel=1e-8)


@pytest.mark.parametrize("about", [0.01, 3.0, 500.0])
@pytest.mark.parametrize("q, n", [(0.5, 3), (Fraction(-1, 3), 2), (Fraction(3, 4), 2)])
def test_about_moves_the_centre(q, n, about):
    x = np.logspace(-2, 2, 41)
    H1, Hw = fo.carlson(q, n), fo.carlson(q, n, about=about)
    np.testing.assert_allclose(Hw(1j * about * x), H1(1j * x), rtol=1e-9)
    # symmetry about the new centre: H(about^2/s) = 1/H(s)
    s = 1j * about * x
    np.testing.assert_allclose(Hw(about**2 / s) * Hw(s), 1.0, rtol=1e-8)
    # best phase at the centre
    assert abs(_phase_error_deg(q, n, about, about=about)[0]) < abs(
        _phase_error_deg(q, n, 3 * about, about=about)[0])


# -- eq. 3 as printed ----------------------------------------------------------------


@pytest.mark.parametrize("m, p", [(1, 2), (1, 3), (2, 3), (3, 10), (9, 10)])
def test_eq3_first_step_is_right(m, p):
    w = np.logspace(-3, 3, 61)
    np.testing.assert_allclose(approximations.carlson_eq3(m, p, 1)(1j * w),
                               fo.carlson_first_order(Fraction(m, p))(1j * w), rtol=1e-13)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_eq3_is_carlson_for_one_half(n):
    # for q = 1/2: p - m = 1 = p - 1, p + m = 3 = p + 1, H^2 = H^p, so eq. 3 is correct
    w = np.logspace(-3, 3, 61)
    np.testing.assert_allclose(approximations.carlson_eq3(1, 2, n)(1j * w),
                               fo.carlson(0.5, n)(1j * w), rtol=1e-9)


@pytest.mark.parametrize("m, p", [(1, 10), (1, 3), (2, 3), (3, 10), (9, 10), (4, 5)])
def test_eq3_tends_to_square_root(m, p):
    q = m / p
    w = np.logspace(-1, 1, 21)
    # TF and pointwise recurrence agree for n <= 4
    np.testing.assert_allclose(approximations.carlson_eq3(m, p, 4)(1j * w),
                               approximations.carlson_eq3_response(m, p, 4, w), rtol=1e-9)
    # at 1 rad/s: error to 45 deg shrinks like |1 - 2q|^n (derivative of the map at H^2 = G)
    err = [abs(np.degrees(np.angle(approximations.carlson_eq3_response(m, p, n, 1.0)[0])) - 45)
           for n in (6, 12, 80)]
    assert err[-1] < 1e-3
    assert err[-1] < 1e-3 * abs(q * 90 - 45)  # nowhere near the intended q*90 deg
    # linear rate, measured before rounding sets in: |1-2q|^12 >= 0.2^12 = 4e-9
    assert math.log(err[1] / err[0]) / 6 == pytest.approx(math.log(abs(1 - 2 * q)), abs=0.1)


def test_square_root_is_the_fixed_point_of_eq3():
    m, p = 1, 5
    H = fo.fractional.fractional_response(0.5, np.logspace(-2, 2, 21))
    G = H**2
    step = H * ((p - m) * H**2 + (p + m) * G) / ((p + m) * H**2 + (p - m) * G)
    np.testing.assert_allclose(step, H, rtol=1e-13)
    Hq = fo.fractional.fractional_response(m / p, np.logspace(-2, 2,
                                                              21))  # the intended root is not
    step_q = Hq * ((p - m) * Hq**2 + (p + m) * G) / ((p + m) * Hq**2 + (p - m) * G)
    assert np.max(np.abs(step_q - Hq)) > 0.1


# -- floats and bad input ------------------------------------------------------------


@pytest.mark.parametrize("q, expected", [(0.5, Fraction(1, 2)), (1 / 3, Fraction(1, 3)),
                                         (-0.3, Fraction(-3, 10)), (0.125, None)])
def test_float_rule(q, expected):
    if expected is None:  # 1/8 is m/p with p <= 10
        expected = Fraction(1, 8)
    assert approximations.order_fraction(q) == expected


def test_a_float_is_read_as_the_nearest_small_fraction_by_every_carlson_route():
    # one rule: 0.66 is 2/3 for carlson, approximation_zpk and realise alike
    w = np.logspace(-1, 1, 7)
    expected = fo.carlson(Fraction(2, 3), 2)(1j * w)
    np.testing.assert_allclose(fo.carlson(0.66, 2)(1j * w), expected, rtol=1e-12)
    h = fo.approximation_zpk(0.66, method="carlson", band=(0.1, 10.0), order=2)
    np.testing.assert_allclose(h.gain * np.prod(1j * w[:, None] - h.zeros, axis=1)
                               / np.prod(1j * w[:, None] - h.poles, axis=1), expected,
                               rtol=1e-9)
    r = fo.realise(fo.Loop(factors=(fo.FractionalFactor(0.66),)), 2, band=(0.1, 10.0))
    np.testing.assert_allclose(r.system(1j * w).ravel(), expected, rtol=1e-9)
    assert approximations.order_fraction(0.66, max_denominator=50) == Fraction(33, 50)
    with pytest.raises(ValueError, match="rounds to 0"):
        approximations.order_fraction(0.04)
    assert approximations.carlson_order(Fraction(33, 50), 1) == 33


def test_order_limit():
    with pytest.raises(ValueError, match="CARLSON_MAX_ORDER"):
        fo.carlson(Fraction(2, 3), 4)  # order 2*85 = 170
    # the pointwise response has no such limit
    H = fo.carlson_response(Fraction(2, 3), 4, 1.0)
    assert np.degrees(np.angle(H[0])) == pytest.approx(60.0, abs=1e-9)


@pytest.mark.parametrize("bad", [1.0, -1.0, 0.0, 1.2, float("nan"), float("inf"), Fraction(3, 2)])
@pytest.mark.parametrize("func", [
    lambda q: fo.carlson(q, 2), lambda q: fo.carlson_polynomials(q, 2),
    lambda q: fo.carlson_response(q, 2, 1.0), lambda q: approximations.carlson_order(q, 2),
])
def test_bad_q(func, bad):
    with pytest.raises(ValueError, match="q"):
        func(bad)


@pytest.mark.parametrize("bad", [0, -1])
def test_bad_n(bad):
    with pytest.raises(ValueError, match="n"):
        fo.carlson(0.5, bad)
    with pytest.raises(ValueError, match="n"):
        fo.carlson_response(0.5, bad, 1.0)


def test_n_not_integer():
    with pytest.raises(TypeError, match="n"):
        fo.carlson(0.5, 1.5)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_about(bad):
    with pytest.raises(ValueError, match="about"):
        fo.carlson(0.5, 2, about=bad)
    with pytest.raises(ValueError, match="about"):
        fo.carlson_response(0.5, 2, 1.0, about=bad)


def test_bad_omega():
    with pytest.raises(ValueError, match="omega"):
        fo.carlson_response(0.5, 2, [1.0, -1.0])


@pytest.mark.parametrize("m, p, n, name", [(0, 3, 1, "m"), (3, 3, 1, "m"), (1, 1, 1, "p"),
                                           (1, 3, 0, "n"), (1, 3, 5, "n")])
def test_bad_eq3_input(m, p, n, name):
    with pytest.raises(ValueError, match=name):
        approximations.carlson_eq3(m, p, n)


def test_the_one_degree_band_of_the_first_step_is_the_first_order_forms_closed_form():
    # n = 1 is (s + alpha)/(alpha s + 1), alpha = 1/3 for q = 1/2: its phase is
    # atan(w / alpha) - atan(alpha w), 8.13 deg above 45 at 1 rad/s, so within 10 deg each band
    # edge solves |phase - 45 deg| = 10 deg
    from scipy.optimize import brentq

    alpha = 1 / 3

    def excess(w):
        return abs(math.degrees(math.atan(w / alpha) - math.atan(alpha * w)) - 45.0) - 10.0

    lo = brentq(excess, 1e-3, 1.0, xtol=1e-15)
    hi = brentq(excess, 1.0, 1e3, xtol=1e-15)
    assert math.isclose(lo * hi, 1.0, rel_tol=1e-9)  # symmetric about 1 rad/s on a log scale
    band = approximations.carlson_band(0.5, 1, tol_deg=10.0, omega=(1e-3, 1e3))
    assert band == pytest.approx((lo, hi), rel=1e-9)
    assert all(map(math.isnan, approximations.carlson_band(0.5, 1, tol_deg=1.0)))  # 8.13 > 1
    # the explorer shades the same band
    assert fo.widgets.CarlsonExplorer(q=0.5, n=1, tol_deg=10.0).band() == pytest.approx(band)
    with pytest.raises(ValueError, match="omega must contain 1 rad/s"):
        approximations.carlson_band(0.5, 1, omega=(2.0, 10.0))
    with pytest.raises(ValueError, match="tol_deg"):
        approximations.carlson_band(0.5, 1, tol_deg=0.0)
