"""Tests for fotools.alphasearch: the loop of eq. 16, the paper's Routh table, K_m(alpha)."""

import math

import control as ct
import numpy as np
import pytest
import sympy as sp

import fotools as fo

s = ct.tf("s")
PLANT = ct.tf([0.01], [0.005, 0.06, 0.1001])  # eq. 17
PI = ct.tf([1.64, 2.64], [1, 0])  # eq. 18
K, ALPHA = sp.symbols("K alpha")

# Root-locus asymptote centroid of (s + alpha)/(alpha s + 1) * PI * plant (relative degree 2):
# sigma = (sum poles - sum zeros)/2 = (-12 - 1/alpha + 2.64/1.64 + alpha)/2. The two
# asymptotes (+-90 deg) enter the right half plane, so K_m is finite, iff sigma > 0, i.e.
# alpha - 1/alpha > 12 - 2.64/1.64.
_C = 12 - 2.64 / 1.64
ALPHA_STAR = (_C + math.sqrt(_C**2 + 4)) / 2  # about 10.485


def _paper_array():
    poly = fo.alphasearch.characteristic_polynomial(PLANT, PI, include_inverse_alpha=False)
    return fo.routh_array(poly)


@pytest.mark.parametrize("power", [4, 3])
@pytest.mark.parametrize("j", [0, 1, 2])
def test_paper_table_rows_match(power, j):
    # Section III-A table, s^4 and s^3 rows, transcribed in paper_routh_rows
    computed = _paper_array().row(power)[j]
    printed = fo.alphasearch.paper_routh_rows()[power][j]
    assert sp.simplify(computed - printed) == 0


def test_paper_table_s0_is_B():
    # the paper writes B (the s^2 row's second entry) in the s^0 row: it is 0.0264 alpha K
    arr = _paper_array()
    assert sp.simplify(arr.row(0)[0] - arr.row(2)[1]) == 0
    assert sp.simplify(arr.row(2)[1] - sp.Rational("0.0264") * ALPHA * K) == 0


def test_inverse_alpha_polynomial_is_rescaled_gain():
    with_f = fo.alphasearch.characteristic_polynomial(PLANT, PI,
                                                      include_inverse_alpha=True).as_expr()
    without = fo.alphasearch.characteristic_polynomial(PLANT, PI,
                                                       include_inverse_alpha=False).as_expr()
    # alpha * (without, with K -> K/alpha) == with
    assert sp.expand(ALPHA * without.subs(K, K / ALPHA) - with_f) == 0


@pytest.mark.parametrize("alpha", [0.01, 0.1, 0.5, 1.0, 2.0, 5.0, 10.0])
def test_dc_motor_stable_for_every_gain_below_threshold(alpha):
    # the paper's alpha = 0.5 is one of many alphas with K_m = inf (eq. 19-20 claim)
    for inc in (True, False):
        r = fo.alpha_search(PLANT, PI, [alpha], include_inverse_alpha=inc)
        assert math.isinf(r.K_m[0]) and math.isnan(r.w_pc[0])
    # independent: Routh conditions at that alpha allow every K > 0
    poly = fo.alphasearch.characteristic_polynomial(PLANT, PI, include_inverse_alpha=False)
    c = fo.routh_conditions(poly.as_expr().subs(ALPHA, sp.nsimplify(alpha)), K,
                            s=sp.Symbol("s"))
    assert c.interval == sp.Interval.open(0, sp.oo)


def test_threshold_from_asymptote_centroid():
    r = fo.alpha_search(PLANT, PI, [0.97 * ALPHA_STAR, 1.03 * ALPHA_STAR])
    assert math.isinf(r.K_m[0]) and math.isfinite(r.K_m[1])


@pytest.mark.parametrize("alpha", [15.0, 20.0, 50.0, 200.0])
def test_finite_K_m_against_routh_conditions_and_margins(alpha):
    r = fo.alpha_search(PLANT, PI, [alpha], include_inverse_alpha=False)
    poly = fo.alphasearch.characteristic_polynomial(PLANT, PI, include_inverse_alpha=False)
    c = fo.routh_conditions(poly.as_expr().subs(ALPHA, sp.nsimplify(alpha)), K,
                            s=sp.Symbol("s"))
    assert float(c.interval.sup) == pytest.approx(r.K_m[0], rel=1e-9)  # s^1 row test function
    L = fo.alphasearch.shaped_loop(PLANT, PI, alpha, include_inverse_alpha=False)
    gm, _, _, wpc, _, _ = ct.stability_margins(L)
    assert gm == pytest.approx(r.K_m[0], rel=1e-8)
    assert wpc == pytest.approx(r.w_pc[0], rel=1e-6)


def test_inverse_alpha_scales_K_m():
    alphas = np.geomspace(11, 1000, 9)
    a = fo.alpha_search(PLANT, PI, alphas, include_inverse_alpha=True)
    b = fo.alpha_search(PLANT, PI, alphas, include_inverse_alpha=False)
    np.testing.assert_allclose(a.K_m, alphas * b.K_m, rtol=1e-9)
    np.testing.assert_allclose(a.w_pc, b.w_pc, rtol=1e-9)
    assert np.all(np.diff(b.K_m) < 0)       # without 1/alpha: K_m falls with alpha
    assert not np.all(np.diff(a.K_m) < 0)   # with it: a minimum, then it rises again


def test_alpha_max_not_unique_when_unbounded():
    r = fo.alpha_search(PLANT, PI, [0.25, 0.5, 20.0])
    assert list(r.unbounded) == [True, True, False]
    assert math.isnan(r.alpha_max)
    r2 = fo.alpha_search(PLANT, PI, [15.0, 20.0, 50.0], include_inverse_alpha=False)
    assert r2.alpha_max == 15.0


def test_small_loop_closed_form():
    # 1/((s+1)(s+2)) * 1/s with alpha = 1 (shaper = 1): s^3 + 3s^2 + 2s + K, K_m = 6
    r = fo.alpha_search(1 / ((s + 1) * (s + 2)), 1 / s, [1.0])
    assert r.K_m[0] == pytest.approx(6.0, rel=1e-12)
    assert r.w_pc[0] == pytest.approx(math.sqrt(2), rel=1e-12)


def test_uses_book_plant_and_pid_when_available():
    # the DC motor helpers must give the same K_m as the hand-written tf's above
    if not hasattr(fo, "dc_motor") or not hasattr(fo, "pid"):
        pytest.skip("fotools.plants / fotools.pid not available")
    a = fo.alpha_search(fo.dc_motor(), fo.pid(1.64, 2.64, 0.0), [20.0])
    b = fo.alpha_search(PLANT, PI, [20.0])
    assert a.K_m[0] == pytest.approx(b.K_m[0], rel=1e-6)


@pytest.mark.parametrize(("alphas", "match"), [([0.5, 0.0], "alphas"), ([-1.0], "alphas"),
                                               ([np.inf], "alphas"), ([], "alphas")])
def test_bad_alphas(alphas, match):
    with pytest.raises(ValueError, match=match):
        fo.alpha_search(PLANT, PI, alphas)


def test_bad_shaped_loop_input():
    with pytest.raises(ValueError, match="alpha must be > 0"):
        fo.alphasearch.shaped_loop(PLANT, PI, 0.0)
    with pytest.raises(TypeError, match="plant"):
        fo.alphasearch.shaped_loop("P", PI, 0.5)
    with pytest.raises(TypeError, match="controller"):
        fo.alphasearch.characteristic_polynomial(PLANT, 3)
