"""Tests for fotools.realisation: Carlson's approximant in zero-pole form, realise, model_error."""

import math
from fractions import Fraction

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fotools as fo
from fotools._carlson import _carlson_zpk  # zeros/poles of Carlson's approximant of s^q
from fotools.realisation import realise


def test_realise_first_order_matches_eq7():
    # n = 1 for q = 1/2 is eq. 7 with alpha = 1/3: (s + 1/3)/(s/3 + 1), here from firstorder
    r = realise(fo.fractional.exact_loop(fo.FractionalFactor(0.5)), 1, band=(0.1, 10.0), about=1.0)
    w = np.logspace(-2, 2, 30)
    ref = fo.carlson_first_order(0.5)
    np.testing.assert_allclose(r.system(1j * w), ref(1j * w), rtol=1e-12)
    assert r.factor_orders == (1,) and r.order == 1


@pytest.mark.parametrize("q,a,nmax", [(0.5, 0.0, 3), (-0.8, 5.8, 2), (0.33, 0.0, 3),
                                      (-0.66, 1.0, 3)])
def test_realise_error_shrinks_with_n(q, a, nmax):
    L = fo.fractional.exact_loop(fo.FractionalFactor(q, a=a))
    reals = [realise(L, n, band=(0.3, 30.0)) for n in range(1, nmax + 1)]
    errs = [r.max_phase_error_deg for r in reals]
    assert all(x > y for x, y in zip(errs, errs[1:], strict=False))
    # independent check of the reported error at a few frequencies (python-control evaluation)
    r = reals[-1]
    w = np.array([0.3, 3.0, 30.0])
    err = np.degrees(np.abs(np.angle(r.system(1j * w) / L.response(w))))
    assert np.all(err <= r.max_phase_error_deg * (1 + 1e-6))


@settings(max_examples=15, deadline=None)
@given(q=st.sampled_from([Fraction(m, p) * sign for p in range(2, 7) for m in range(1, p)
                          for sign in (1, -1) if math.gcd(m, p) == 1]),
       a=st.floats(0, 10), n=st.integers(1, 2))
def test_realisation_is_stable_and_minimum_phase(q, a, n):
    q = float(q)
    r = realise(fo.fractional.exact_loop(fo.FractionalFactor(q, a=a)), n, band=(0.1, 10.0))
    assert np.all(np.linalg.eigvals(r.system.A).real < 0)
    f = fo.FractionalFactor(q, a=a).approximated(lambda x, c: _carlson_zpk(x, n, c), centre=1.0)
    assert np.all(f.zeros.real < 0) and np.all(f.poles_.real < 0)


@pytest.mark.parametrize("q,n,about", [(0.5, 3, 1.0), (-1 / 3, 2, 4.0), (0.6, 2, 0.2),
                                       (-0.75, 1, 10.0)])
def test_realised_cascade_matches_the_expanded_carlson_tf(q, n, about):
    # independent evaluation: fo.carlson's expanded transfer function (integer polynomials,
    # no root finding) against realise's cascade of sections from 50-digit roots;
    # fo.carlson has unit gain at `about`, the exact factor has about^q: rescale
    r = realise(fo.fractional.exact_loop(fo.FractionalFactor(q)), n, band=(0.1, 10.0), about=about)
    w = np.logspace(-1, 1, 15) * about
    ref = fo.carlson(Fraction(q).limit_denominator(10), n, about=about)(1j * w) * about**q
    np.testing.assert_allclose(r.system(1j * w), ref, rtol=1e-9)


@pytest.mark.parametrize("n", [1, 2, 3])
def test_carlson_offset_inverse_against_expanded_polynomials(n):
    # independent evaluation: D/(N + D) from fo.carlson's expanded transfer function
    H = fo.carlson(Fraction(2, 3), n)
    w = np.logspace(-2, 2, 25)
    Hw = H(1j * w)
    S = fo.realisation.carlson_offset_inverse(Fraction(2, 3), 1.0, n)
    np.testing.assert_allclose(S(1j * w), 1 / (Hw + 1), rtol=1e-9)
    assert S.nstates == {1: 2, 2: 10, 3: 42}[n]
    assert np.all(np.linalg.eigvals(S.A).real < 0)


def test_carlson_zpk_is_what_approximation_zpk_returns_for_carlson():
    # the public builder behind approximation_zpk(method="carlson") (centred on the band)
    H = fo.approximation_zpk(Fraction(1, 3), method="carlson", band=(0.01, 100.0), order=3)
    z, p, k = fo.realisation.carlson_zpk(1 / 3, 3, about=1.0)
    w = np.logspace(-2, 2, 9)
    np.testing.assert_allclose(H.response(w), k * np.prod(1j * w[:, None] - z, axis=1)
                               / np.prod(1j * w[:, None] - p, axis=1), rtol=1e-12)


def test_model_error_of_a_realisation_is_realise_own_error():
    # model_error (any two loops) against the error realise reports for its own model
    L = fo.fractional.exact_loop(ct.tf([1], [1, 1]), fo.FractionalFactor(-0.5))
    r = realise(L, 2, band=(0.1, 10.0))
    gain_db, phase_deg = fo.realisation.model_error(fo.fractional.exact_loop(r.system), L,
                                                    band=r.band)
    assert gain_db == pytest.approx(r.max_gain_error_db, rel=1e-9)
    assert phase_deg == pytest.approx(r.max_phase_error_deg, rel=1e-9)


def test_bad_input():
    L = fo.fractional.exact_loop(fo.FractionalFactor(0.5), delay=1.0)
    with pytest.raises(ValueError, match="band"):
        realise(L, 2, band=(10.0, 1.0))
    with pytest.raises(ValueError, match="n"):
        realise(L, 0, band=(0.1, 10.0))
    with pytest.raises(ValueError, match="order 85, above the 40"):  # (4^4 - 1)/3 = 85
        realise(fo.fractional.exact_loop(fo.FractionalFactor(1 / 3)), 4, band=(0.1, 10.0))
    with pytest.raises(ValueError, match="q must lie in"):
        fo.realisation.carlson_zpk(11.0, 2)
    with pytest.raises(ValueError, match="about"):
        fo.realisation.carlson_zpk(0.5, 2, about=1e200)
    with pytest.raises(ValueError, match="a = .* overflow"):
        fo.realisation.carlson_offset_zpk(Fraction(2, 3), 1e300, 3)
    with pytest.raises(TypeError, match="model"):
        fo.realisation.model_error("L", L, band=(0.1, 10.0))
    with pytest.raises(ValueError, match="points"):
        fo.realisation.model_error(L, L, band=(0.1, 10.0), points=1)


def test_one_error_record_with_named_fields_for_every_route():
    # approximation_error, model_error and a Realisation report the same record, gain first
    from fotools.approximations import ApproximationError

    L = fo.Loop(factors=(fo.FractionalFactor(0.5),))
    band = (0.1, 10.0)
    r = realise(L, 2, band=band)
    h = fo.approximation_zpk(0.5, method="carlson", band=band, order=2)
    errors = [fo.approximation_error(0.5, h, band=band, points=400),
              fo.realisation.model_error(r.loop, L, band=band), r.error]
    assert all(type(e) is ApproximationError for e in errors)
    assert ApproximationError._fields == ("gain_db", "phase_deg")
    # the same approximant measured three ways: the same numbers (Carlson n = 2, q = 1/2)
    for e in errors:
        assert e.phase_deg == pytest.approx(errors[2].phase_deg, rel=1e-6)
        assert e.gain_db == pytest.approx(errors[2].gain_db, rel=1e-6)
    gain_db, phase_deg = errors[1]
    assert (gain_db, phase_deg) == (errors[1].gain_db, errors[1].phase_deg)
