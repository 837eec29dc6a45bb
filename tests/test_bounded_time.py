"""Bounded, near-linear time (issue 29, item 3): the time-domain entries give right
numbers on inputs that used to run for minutes, and refuse by name what stays unbounded.

References: the product-integration scheme solved by dense forward substitution with
weights in closed form (a rational loop), the Mittag-Leffler series in 120-digit
arithmetic, its asymptotic expansion at large argument, the finite delay series of
K e^{-s tau}/s summed with math.fsum, mpmath's de Hoog inversion in 30 digits, and the
closed form sqrt(s) of eq. 3's fixed point. No test measures time (bench/bench_bounded.py
does).
"""

from __future__ import annotations

import math

import control as ct
import mpmath
import numpy as np
import pytest

import fotools as fo

S = ct.tf("s")


# ---- 1. product integration: the fast solver computes the same scheme ----------------


def _scheme_by_forward_substitution(K, D, delay, h, t_max):
    """The product-integration scheme of fotools.timeresponse for G = D + K/(s + 1) with
    delay, written out step by step (O(N^2)): the error e = 1 - y piecewise linear, its
    convolution with the impulse response of K/(s + 1) integrated exactly, with weights
    from that system's step K(1 - e^-t) and ramp K(t - 1 + e^-t) responses in closed form."""
    m = int(round(delay / h)) if delay else 0
    N = int(math.ceil(t_max / h - 1e-9)) + 1
    tk = np.arange(N + 1) * h
    S1 = K * (1 - np.exp(-tk))
    S2 = K * (tk - 1 + np.exp(-tk))
    B = np.zeros(N + 1)
    A = np.zeros(N + 1)
    B[1:] = (S2[1:] - S2[:-1]) / h - S1[:-1]
    A[1:] = S1[1:] - S1[:-1] - B[1:]
    e_p, e_m, y = np.zeros(N + 1), np.zeros(N + 1), np.zeros(N + 1)
    u_p, u_m = np.zeros(N + 1), np.zeros(N + 1)  # the delayed error's right and left limits
    for n in range(N + 1):
        u_p[n] = e_p[n - m] if n >= m else 0.0
        u_m[n] = e_m[n - m] if n >= m else 0.0
        if m == 0 and n == 0:
            u_p[0] = 1.0 / (1.0 + D)  # e jumps at t = 0 to 1/(1 + D)
        # interval i = [t_i, t_{i+1}] carries u from u_p[i] to u_m[i + 1]
        conv = sum(A[n - i] * u_p[i] + B[n - i] * u_m[i + 1] for i in range(n))
        if m == 0 and n > 0:  # implicit: u_m[n] = u_p[n] = e[n] = 1 - D e[n] - conv(e[n])
            rest = conv - B[1] * u_m[n]
            u_p[n] = u_m[n] = (1.0 - rest) / (1.0 + D + B[1])
            conv = rest + B[1] * u_p[n]
        y[n] = D * u_p[n] + conv
        e_p[n] = 1.0 - y[n]
        e_m[n] = (1.0 - (D * u_m[n] + conv)) if n > 0 else 0.0
    return tk, y


@pytest.mark.parametrize("K, D, delay", [(1.5, 0.0, 0.0), (1.5, 0.0, 0.5), (0.3, 0.3, 0.5)])
def test_product_integration_is_the_scheme_by_forward_substitution(K, D, delay):
    # G = D + K/(s + 1): strictly proper and biproper (jumps of (-D)^j at t = j delay)
    loop = fo.fractional.exact_loop((D * S + D + K) / (S + 1), delay=delay)
    h, t_max = 0.01, 3.0
    tg, ref = _scheme_by_forward_substitution(K, D, delay, h / 2, t_max)  # the finer run
    keep = tg <= t_max
    res = fo.timeresponse.fractional_step(loop, t=tg[keep], method="product-integration", dt=h)
    # the weights differ only by Talbot's error on the step and ramp responses (~1e-13)
    assert np.max(np.abs(res.y - ref[keep])) < 1e-11


def _ideal_reference(gamma, x):
    """1 - E_gamma(-x^gamma) by its power series in enough digits (independent of fotools)."""
    dps = 40 + int(x / 2.3)
    with mpmath.workdps(dps):
        z, g = -mpmath.mpf(x) ** mpmath.mpf(gamma), mpmath.mpf(gamma)
        total, k = mpmath.mpf(0), 0
        while True:
            term = z**k / mpmath.gamma(g * k + 1)
            total += term
            if k > 10 and abs(term) < mpmath.mpf(10) ** -(dps - 5):
                return float(1 - total)
            k += 1


def test_product_integration_at_the_issue_steps_converges_to_mittag_leffler():
    # the issue's steps dt = 0.0025 and 0.00125 up to t = 10 (4,000 and 8,000 steps, run at
    # dt and dt/2); before, the finer one took 10 s. Reference: the 1 - E_1.5 series.
    loop, wc = fo.bode_ideal(1.5, 2.0), 2.0
    t = np.array([0.5, 1.0, 2.0, 3.0, 5.0, 7.5, 10.0])
    ref = np.array([_ideal_reference(1.5, wc * x) for x in t])
    errors = []
    for dt in (0.0025, 0.00125):
        res = fo.timeresponse.fractional_step(loop, t=t, method="product-integration", dt=dt)
        err = np.abs(res.y - ref)
        assert np.all(err <= 2 * res.error + 1e-12)  # the estimate is honest
        errors.append(float(np.max(err)))
    assert errors[1] < 1e-7
    assert 2.5 < errors[0] / errors[1] < 5.0  # second order in dt


# ---- 2. a delay far below the step: the small-delay expansion --------------------------


def _delay_series_exact(K, tau, t):
    """y(t) for K e^{-s tau}/s in unity feedback: sum_n (-1)^(n+1) (K (t - n tau))^n / n!."""
    n = np.arange(1, int(math.floor(t / tau)) + 1)
    n = n[t - n * tau > 0]  # a term that starts at t itself is 0 there
    x = K * (t - n * tau)
    terms = np.exp(n * np.log(x) - np.array([math.lgamma(k + 1.0) for k in n]))
    return math.fsum(np.where(n % 2 == 1, terms, -terms))


def test_delay_of_a_picosecond_is_the_delay_free_limit_plus_first_order():
    # K e^{-s tau}/s: y = 1 - e^{-Kt} - tau K e^{-Kt}(1 - Kt) + O(tau^2) (c_1 = L^-1 G/(1+G)^2)
    K, tau = 2.0, 1e-12
    loop = fo.fractional.exact_loop(K / S, delay=tau)
    t = np.array([0.0, 0.5, 1.0, 2.0, 4.0])
    ref = 1 - np.exp(-K * t) - tau * K * np.exp(-K * t) * (1 - K * t)
    ref[0] = 0.0  # y = 0 before the delay has passed
    for method in ("auto", "talbot"):
        res = fo.timeresponse.fractional_step(loop, t=t, method=method)
        assert res.method == "talbot"
        assert np.max(np.abs(res.y - ref)) < 1e-10
        assert res.error_max < 1e-9
    with pytest.raises(ValueError, match=r"delay = 1e-12 s is too short for product integ"):
        fo.timeresponse.fractional_step(loop, t=t, method="product-integration")


def test_short_delay_expansion_against_the_exact_delay_series():
    # tau = 1e-5: the first point takes the series (30,000 terms), the others (1.5e5 and
    # 2.5e5 terms) the expansion; its first-order term (~1e-6) is needed to agree to 1e-9
    K, tau = 1.0, 1e-5
    t = np.array([0.3, 1.5, 2.5])
    res = fo.timeresponse.fractional_step(fo.fractional.exact_loop(K / S, delay=tau), t=t,
                                          method="talbot")
    ref = np.array([_delay_series_exact(K, tau, x) for x in t])
    assert np.max(np.abs(res.y - ref)) < 1e-9
    assert np.all(np.abs(res.y - ref) <= res.error + 1e-12)
    assert np.min(np.abs(res.y - (1 - np.exp(-K * t)))) > 1e-6  # the delay is visible


def test_delay_of_3_ms_on_a_fractional_loop_against_de_hoog():
    # the issue's second case: 5/(1.5 s + 1) 0.1 s^-0.5 e^{-0.003 s}, t up to 30 s
    # (10,000 delays); reference: mpmath's de Hoog inversion in 30 digits
    loop = fo.fractional.exact_loop(5 / (1.5 * S + 1), fo.FractionalFactor(-0.5, K=0.1),
                                    delay=0.003)
    t = np.linspace(0.0, 30.0, 61)
    res = fo.timeresponse.fractional_step(loop, t=t)

    def F(s):
        G = 5 / (1.5 * s + 1) * 0.1 * s**-0.5 * mpmath.exp(-0.003 * s)
        return G / (s * (1 + G))

    for i in (5, 22, 55):
        with mpmath.workdps(30):
            ref = float(mpmath.invertlaplace(F, t[i], method="dehoog"))
        assert abs(res.y[i] - ref) <= res.error[i] + 1e-12
        assert abs(res.y[i] - ref) < 1e-8


# ---- 3. ideal_step: vectorised, any gamma and wc * t ------------------------------------


def test_ideal_step_ten_thousand_points_against_the_series():
    t = np.linspace(0.0, 30.0, 10_000)
    y = fo.bodeideal.ideal_step(1.5, t, wc=2.0)
    for i in range(0, 10_000, 1111):
        assert y[i] == pytest.approx(_ideal_reference(1.5, 2.0 * t[i]), abs=1e-13)
    peak = fo.bodeideal.ideal_peak(1.5, wc=2.0)
    assert y.max() <= peak[1] + 1e-12 and y.max() > peak[1] - 1e-6


@pytest.mark.parametrize("gamma", [0.01, 0.3, 0.999999, 1.000001, 1.7, 1.99])
def test_ideal_step_edge_orders_against_the_series(gamma):
    x = np.array([1e-6, 0.1, 1.0, 4.0, 20.0])
    y = fo.bodeideal.ideal_step(gamma, x)
    ref = np.array([_ideal_reference(gamma, v) for v in x])
    assert np.max(np.abs(y - ref)) < 1e-13


def _asymptotic(gamma, x, terms=12):
    """1 - E_gamma(-x^gamma) ~ 1 - sum_k (-1)^(k+1) x^(-gamma k)/Gamma(1 - gamma k) - poles."""
    with mpmath.workdps(50):
        g, x = mpmath.mpf(gamma), mpmath.mpf(x)
        E = sum((-1) ** (k + 1) * x ** (-g * k) * mpmath.rgamma(1 - g * k)
                for k in range(1, terms + 1))
        if gamma > 1:
            E += 2 / g * mpmath.exp(x * mpmath.cos(mpmath.pi / g)) * mpmath.cos(
                x * mpmath.sin(mpmath.pi / g))
        return float(1 - E)


@pytest.mark.parametrize("gamma", [0.5, 0.9, 1.5, 1.99])
def test_ideal_step_beyond_the_old_series_limit(gamma):
    # wc t up to 1e6 (the 40-digit series stopped at 60): the asymptotic expansion there
    t = np.array([1e3, 1e4, 1e6])
    y = fo.bodeideal.ideal_step(gamma, t)
    assert np.max(np.abs(y - [_asymptotic(gamma, x) for x in t])) < 1e-14


def test_ideal_step_extreme_gamma_and_refusals():
    # gamma -> 0: E_gamma(-x^gamma) -> E_0(-1) = 1/(1 + 1) for x > 0; it never returned
    np.testing.assert_allclose(fo.bodeideal.ideal_step(1e-300, [0.0, 1.0, 1e5]), [0.0, 0.5, 0.5],
                               rtol=0, atol=1e-15)
    with pytest.raises(ValueError, match=r"gamma must be at least 1e-300"):
        fo.bodeideal.ideal_step(1e-320, [1.0])
    with pytest.raises(ValueError, match=r"wc\*t must stay within floating point"):
        fo.bodeideal.ideal_step(1.5, [1e300], wc=1e10)
    with pytest.raises(ValueError, match=r"at most 100 times for method='talbot', got 101"):
        fo.bodeideal.ideal_step(1.5, np.linspace(0.0, 1.0, 101), method="talbot")
    with pytest.raises(ValueError, match=r"at most 100000 times"):
        fo.bodeideal.ideal_step(1.5, np.zeros(100_001))
    with pytest.raises(ValueError, match=r"^t must be finite and >= 0, got nan$"):
        fo.bodeideal.ideal_step(1.5, [0.0, np.nan])


def test_ideal_peak_near_gamma_one_against_the_series_root():
    # gamma = 1.0001 peaks late (t ~ 14), where the 40-digit scan took seconds; reference:
    # the first zero of E_{g,g}(-t^g) (dy/dt) found by mpmath in 60 digits
    g = 1.0001
    tp, yp = fo.bodeideal.ideal_peak(g)
    with mpmath.workdps(60):
        gm = mpmath.mpf(g)

        def rate(t):  # E_{g,g}(-t^g), summed until the terms fall below 1e-55
            z, total, k = -t**gm, mpmath.mpf(0), 0
            while True:
                term = z**k * mpmath.rgamma(gm * k + gm)
                total += term
                if k > 10 and abs(term) < mpmath.mpf(10) ** -55:
                    return total
                k += 1

        ref = float(mpmath.findroot(rate, tp))
    assert tp == pytest.approx(ref, rel=1e-10)
    assert yp == pytest.approx(_ideal_reference(g, ref), abs=1e-14)


# ---- 4. carlson_eq3_response with any n -------------------------------------------------


@pytest.mark.parametrize("m, p", [(1, 3), (1, 10), (9, 10), (1, 2)])
def test_carlson_eq3_response_huge_n_is_the_fixed_point(m, p):
    # eq. 3's fixed point is H^2 = s (principal root); n = 10**400 never returned before
    w = np.array([1e-3, 1.0, 7.0, 1e3])
    H = fo.approximations.carlson_eq3_response(m, p, 10**400, w)
    np.testing.assert_allclose(H, np.sqrt(1j * w), rtol=1e-13)
    np.testing.assert_allclose(H, fo.approximations.carlson_eq3_response(m, p, 400, w), rtol=1e-13)


@pytest.mark.parametrize("m, p", [(1, 10**6), (1, 10**400), (10**400 - 1, 10**400)])
def test_carlson_eq3_response_refuses_what_cannot_converge(m, p):
    # |1 - 2m/p| within 2e-6 of 1: 100,000 steps cannot bring it within 1e-8 of sqrt(s)
    with pytest.raises(ValueError, match=r"^n must be at most 100000 here unless eq\. 3 "
                                         r"converges first, got an integer of 401 digits"):
        fo.approximations.carlson_eq3_response(m, p, 10**400, [1.0])


# ---- 5. the other time-domain entries: bounded or refused -------------------------------


def test_time_domain_sizes_are_bounded():
    loop = fo.bode_ideal(1.5, 1.0)
    with pytest.raises(ValueError, match=r"^t must hold at most 50000 times"):
        fo.timeresponse.fractional_step(loop, t=np.arange(50_001) * 1e-3)
    with pytest.raises(ValueError, match=r"^dt = 1e-05 s gives 1e\+06 steps up to t = 10 s"):
        fo.timeresponse.fractional_step(loop, t=[10.0], method="product-integration", dt=1e-5)
    with pytest.raises(ValueError, match=r"t_final/dt"):
        fo.simulate.closed_loop_step(1 / (S + 1), t_final=10.0, dt=1e-5)
    # the largest grid product integration accepts still agrees with the closed form
    res = fo.timeresponse.fractional_step(loop, t=[1.0, 6.0], method="product-integration",
                             dt=6.0 / 65_000)
    ref = [_ideal_reference(1.5, 1.0), _ideal_reference(1.5, 6.0)]
    assert np.max(np.abs(res.y - ref)) < 1e-8
