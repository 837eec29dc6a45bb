"""Exact fractional responses and loops (fotools.fractional).

References are closed forms: arg (jw)^q = q*pi/2, |(jw + a)^q| = (w^2 + a^2)^(q/2),
arg e^{-jwL} = -wL, and numerical derivatives of the continuous phase.
"""

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fotools as fo

W = np.logspace(-3, 3, 301)


@pytest.mark.parametrize("q", [-0.9, -0.5, -1 / 3, 0.25, 0.66, 0.99, 1.5])
def test_pure_operator_has_constant_phase(q):
    # closed form: arg (jw)^q = q*pi/2 and |(jw)^q| = w^q (Section II-B)
    H = fo.fractional.fractional_response(q, W)
    np.testing.assert_allclose(np.angle(H), q * np.pi / 2, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.abs(H), W**q, rtol=1e-12)


@pytest.mark.parametrize("q, a, K", [(0.5, 2.0, 3.0), (-0.8, 5.8, 1.0), (-0.99, 58.0, -2.0)])
def test_shifted_factor_closed_form(q, a, K):
    H = fo.fractional.fractional_response(q, W, a=a, K=K)
    np.testing.assert_allclose(np.abs(H), abs(K) * (W**2 + a**2) ** (q / 2), rtol=1e-12)
    f = fo.FractionalFactor(q, a=a, K=K)
    expected_phase = q * np.arctan2(W, a) + (np.pi if K < 0 else 0.0)
    np.testing.assert_allclose(f.phase_rad(W), expected_phase, atol=1e-12)


def test_loop_phase_is_continuous_and_matches_response():
    s = ct.tf("s")
    # a loop whose wrapped phase crosses -180 many times: integrator, lag, delay
    L = fo.fractional.exact_loop(5 / (s * (1.5 * s + 1)), fo.FractionalFactor(-0.66, a=1.0),
                                 delay=1.0)
    ph = L.phase_rad(W)
    # same value modulo 2 pi as the complex response
    d = np.angle(np.exp(1j * (ph - np.angle(L.response(W)))))
    np.testing.assert_allclose(d, 0, atol=1e-9)
    # continuous: no jumps on a fine grid
    fine = np.linspace(0.01, 50, 100_001)
    assert np.max(np.abs(np.diff(L.phase_rad(fine)))) < 1e-2
    # closed form of this loop's phase
    closed = -np.pi / 2 - np.arctan(1.5 * W) - 0.66 * np.arctan(W) - W
    np.testing.assert_allclose(ph, closed, atol=1e-9)


def test_rhp_and_imaginary_roots_keep_phase_continuous():
    s = ct.tf("s")
    L = fo.fractional.exact_loop((s - 2) / ((s - 1) * (s**2 + 0.2 * s + 4)))
    ph = L.phase_rad(W)
    d = np.angle(np.exp(1j * (ph - np.angle(L.response(W)))))
    np.testing.assert_allclose(d, 0, atol=1e-9)
    fine = np.linspace(0.01, 20, 100_001)
    assert np.max(np.abs(np.diff(L.phase_rad(fine)))) < 1e-2
    # closed form: zero at 2 (RHP) adds pi - atan(w/2), pole at 1 (RHP) removes pi - atan(w),
    # lightly damped pair removes atan2(0.2 w, 4 - w^2)
    closed = (np.pi - np.arctan(W / 2)) - (np.pi - np.arctan(W)) - np.arctan2(0.2 * W, 4 - W**2)
    np.testing.assert_allclose(ph, closed, atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(
    q=st.floats(-0.95, 0.95).filter(lambda x: abs(x) > 1e-3),
    a=st.floats(0.0, 50.0),
    tau=st.floats(0.01, 10.0),
    delay=st.floats(0.0, 3.0),
)
def test_log_derivative_matches_numerical_derivative(q, a, tau, delay):
    # independent reference: central difference of the continuous phase and log-magnitude
    s = ct.tf("s")
    L = fo.fractional.exact_loop(1 / (tau * s + 1), fo.FractionalFactor(q, a=a), delay=delay)
    w = np.logspace(-1, 1, 7)
    h = 1e-6
    dph = (L.phase_rad(w * np.exp(h)) - L.phase_rad(w * np.exp(-h))) / (2 * h)
    dmag = (np.log(L.magnitude(w * np.exp(h))) - np.log(L.magnitude(w * np.exp(-h)))) / (2 * h)
    D = L.log_derivative(w)
    np.testing.assert_allclose(D.imag, dph, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(D.real, dmag, rtol=1e-5, atol=1e-6)


def test_frd_works_with_python_control_margins():
    # e^{-s}/s: w_gc = 1, PM = 90 - 180/pi deg; w_pc = pi/2, GM = pi/2 (closed forms)
    w = np.logspace(-2, 2, 4001)
    data = fo.fractional.exact_frd(ct.tf([1], [1, 0]), omega=w, delay=1.0)
    assert isinstance(data, ct.FrequencyResponseData)
    gm, pm, _, w_pc, w_gc, _ = ct.stability_margins(data)
    assert w_gc == pytest.approx(1.0, rel=1e-3)
    assert pm == pytest.approx(90 - np.degrees(1.0), abs=0.05)
    assert w_pc == pytest.approx(np.pi / 2, rel=1e-3)
    assert gm == pytest.approx(np.pi / 2, rel=1e-3)


def test_loop_algebra():
    s = ct.tf("s")
    L1 = fo.fractional.exact_loop(1 / (s + 1), delay=0.5)
    L2 = fo.FractionalFactor(0.3, a=1.0) * L1 * 2.0 * fo.fractional.exact_loop(delay=0.25)
    assert isinstance(L2, fo.Loop)
    assert L2.delay == pytest.approx(0.75)
    w = np.array([0.7, 3.0])
    expected = 2 * (1j * w + 1) ** 0.3 / (1j * w + 1) * np.exp(-0.75j * w)
    np.testing.assert_allclose(L2.response(w), expected, rtol=1e-12)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: fo.fractional.fractional_response(0.5, [1.0, -1.0]), "omega must be > 0"),
        (lambda: fo.fractional.fractional_response(0.5, [0.0]), "omega must be > 0"),
        (lambda: fo.fractional.fractional_response(0.5, [np.nan]), "omega must be finite"),
        (lambda: fo.fractional.fractional_response(np.inf, 1.0), "q must be finite"),
        (lambda: fo.fractional.fractional_response(0.5, 1.0, a=-1.0), "a must be >= 0"),
        (lambda: fo.fractional.fractional_response(0.5, 1.0, K=0.0), "K must not be 0"),
        (lambda: fo.fractional.exact_loop(delay=-1.0), "delay must be >= 0"),
    ],
)
def test_bad_input_is_named(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_bad_types_are_named():
    with pytest.raises(TypeError, match="q must be a real number"):
        fo.fractional.fractional_response("half", 1.0)
    with pytest.raises(TypeError, match=r"parts\[0\]"):
        fo.fractional.exact_loop("plant")


def test_rhp_zero_is_anchored_at_its_low_frequency_phase():
    # closed form: the first-order Pade of e^{-s/2}, (1 - s/4)/(1 + s/4), has phase -2 atan(w/4),
    # starting at 0, not at 360 deg
    s = ct.tf("s")
    L = fo.fractional.exact_loop((1 - 0.25 * s) / (1 + 0.25 * s))
    np.testing.assert_allclose(L.phase_rad(W), -2 * np.arctan(W / 4), atol=1e-9)
    # a negative gain with a right-half-plane zero: -(s - 2)/(s + 1) = 2(1 - s/2)/(1 + s)
    L2 = fo.fractional.exact_loop(-(s - 2) / (s + 1))
    np.testing.assert_allclose(L2.phase_rad(W), -np.arctan(W / 2) - np.arctan(W), atol=1e-9)


def test_a_response_that_overflows_a_float_is_refused_by_name():
    # |(j 1000)^1025| = 10^3075: no float holds it; at 1 rad/s it is exactly j^1025 = j
    with pytest.raises(ValueError, match=r"overflows a float at q=1025\.0, omega=1000\.0"):
        fo.fractional.fractional_response(1025.0, [1.0, 1e3])
    np.testing.assert_allclose(fo.fractional.fractional_response(1025.0, [1.0]), [1j], atol=1e-9)
