"""Tests of fotools._oustaloup (fo.approximations.oustaloup, fo.approximations.oustaloup_zpk):
Oustaloup's filter for s^q."""

import math

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fotools as fo


def _phase_error_deg(q, w_low, w_high, order, lo, hi):
    H = fo.approximations.oustaloup_zpk(q, w_low=w_low, w_high=w_high, order=order)
    w = np.geomspace(lo, hi, 2001)
    return float(np.max(np.abs(np.degrees(np.angle(H.response(w))) - 90.0 * q)))


@pytest.mark.parametrize("q", [0.5, -0.5, 0.33, -0.99, 0.1])
def test_phase_within_tolerance_two_decades_inside(q):
    # band 1e-4..1e4, order 6 (13 pairs, > 1 per decade): two decades inside the band
    # the edge error is |q| atan(0.01) = |q| 0.57 deg (module docstring) plus a ripple
    # below |q| 0.1 deg at this order; the stated tolerance is |q| (0.57 + 0.1) deg
    err = _phase_error_deg(q, 1e-4, 1e4, 6, 1e-2, 1e2)
    assert err < abs(q) * (math.degrees(math.atan(0.01)) + 0.1)


@pytest.mark.parametrize("q", [0.5, -0.7])
def test_error_shrinks_with_order(q):
    # 10-decade band, error measured over the central 6 decades: the ripple dominates for
    # small orders, so the error falls strictly with N towards the edge floor (|q| 0.57 deg)
    errs = [_phase_error_deg(q, 1e-5, 1e5, n, 1e-3, 1e3) for n in (1, 2, 3, 4, 5)]
    assert all(b < a for a, b in zip(errs, errs[1:], strict=False))
    assert errs[-1] < abs(q) * 3.0


@pytest.mark.parametrize("centre", [1.0, 0.3, 50.0])
def test_gain_exact_at_centre(centre):
    # zeros and poles are symmetric about the geometric centre: |H(j wc)| = wc^q exactly
    q = 0.4
    H = fo.approximations.oustaloup_zpk(q, w_low=centre / 100, w_high=centre * 100, order=3)
    assert abs(H.response(centre)[0]) == pytest.approx(centre**q, rel=1e-12)


def test_number_of_pairs_and_tf_agrees_with_zpk():
    # convention: order N gives 2N+1 zero-pole pairs; the expanded TF equals the factored form
    for n in range(1, fo.approximations.OUSTALOUP_MAX_TF_ORDER + 1):
        H = fo.approximations.oustaloup(-0.6, w_low=1e-2, w_high=1e2, order=n)
        Z = fo.approximations.oustaloup_zpk(-0.6, w_low=1e-2, w_high=1e2, order=n)
        assert len(ct.poles(H)) == len(Z.poles) == 2 * n + 1
        w = np.geomspace(1e-3, 1e3, 301)
        assert np.allclose(H(1j * w), Z.response(w), rtol=1e-9)


def test_ss_cascade_matches_factored_response_at_high_order():
    # order 12 (25 states): the cascade must agree with the factored response to 1e-9
    Z = fo.approximations.oustaloup_zpk(0.5, w_low=1e-6, w_high=1e6, order=12)
    sys = Z.ss()
    assert sys.nstates == 25
    w = np.geomspace(1e-5, 1e5, 101)
    resp = np.array([complex(sys(1j * x)) for x in w])
    assert np.allclose(resp, Z.response(w), rtol=1e-9)


@settings(max_examples=40, deadline=None)
@given(q=st.floats(-0.99, 0.99).filter(lambda x: abs(x) > 1e-3),
       lo=st.floats(-4, 1), span=st.floats(1, 8), n=st.integers(1, 8))
def test_stable_and_minimum_phase(q, lo, span, n):
    Z = fo.approximations.oustaloup_zpk(q, w_low=10**lo, w_high=10 ** (lo + span), order=n)
    assert np.all(Z.poles < 0) and np.all(Z.zeros < 0)
    # poles and zeros interlace (phase of constant sign, |phase| < 90 deg)
    merged = np.sort(np.concatenate([Z.zeros, Z.poles]))
    kinds = [x in Z.zeros for x in merged]
    assert all(a != b for a, b in zip(kinds, kinds[1:], strict=False))


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(q=0.5, w_low=10.0, w_high=1.0, order=2), "w_low"),
        (dict(q=0.5, w_low=1.0, w_high=1.0, order=2), "w_low"),
        (dict(q=0.5, w_low=-1.0, w_high=1.0, order=2), "w_low"),
        (dict(q=0.5, w_low=1.0, w_high=0.0, order=2), "w_high"),
        (dict(q=0.5, w_low=0.1, w_high=10.0, order=0), "order"),
        (dict(q=0.5, w_low=0.1, w_high=10.0, order=5), "order"),  # TF limited to 4
        (dict(q=1.2, w_low=0.1, w_high=10.0, order=2), "q"),
        (dict(q=0.0, w_low=0.1, w_high=10.0, order=2), "q"),
    ],
)
def test_bad_input(kwargs, name):
    q = kwargs.pop("q")
    with pytest.raises(ValueError, match=name):
        fo.approximations.oustaloup(q, **kwargs)
