"""Tests of fotools.timeresponse: exact step responses of fractional loops.

References: the Mittag-Leffler closed form of Bode's ideal loop (bodeideal,
40-digit series), closed_loop_step of the rational loop (q = 1), mpmath's
invertlaplace (Talbot without delay, de Hoog with delay, 30 digits), and the
two methods of fractional_step against each other.
"""

from __future__ import annotations

import control as ct
import mpmath
import numpy as np
import pytest

import fotools as fo
from fotools.paper import cases
from fotools.timeresponse import FractionalStep, fractional_step, loop_at, rhp_zero_count

S = ct.tf("s")


@pytest.mark.parametrize("gamma", [0.5, 1.0, 1.5, 1.8])
def test_bode_ideal_mittag_leffler(gamma):
    # y = 1 - E_gamma(-(wc t)^gamma) (bodeideal's 40-digit series)
    wc = 2.0
    t = np.linspace(0.0, 12.0, 61)
    ref = fo.bodeideal.ideal_step(gamma, t, wc=wc)
    loop = fo.bode_ideal(gamma, wc)
    tal = fractional_step(loop, t=t, method="talbot")
    assert tal.method == "talbot"
    assert np.max(np.abs(tal.y - ref)) < 1e-8
    assert np.all(np.abs(tal.y - ref) <= tal.error + 1e-12)      # the estimate bounds the error
    pi = fractional_step(loop, t=t, method="product-integration")
    assert pi.method == "product-integration"
    assert np.max(np.abs(pi.y - ref)) < 2e-5
    assert np.all(np.abs(pi.y - ref) <= 2 * pi.error + 1e-9)


@pytest.mark.parametrize("delay", [0.0, 1.0])
def test_q_one_reproduces_the_rational_loop(delay):
    # FOMCON's failing case: a fractional integrator of order 1 must be the PI's integrator
    G = 5 / (1.5 * S + 1)
    t = np.arange(0, 301) * 0.05
    rational = fo.simulate.closed_loop_step(G * 0.1 / S, delay=delay, t_final=15.0, dt=0.001)
    ref = rational.y[::50]
    for q in (1.0, 1.0 - 1e-7):
        loop = fo.fractional.exact_loop(G, fo.FractionalFactor(-q, K=0.1), delay=delay)
        for method in ("talbot", "product-integration"):
            res = fractional_step(loop, t=t, method=method)
            # closed_loop_step is exact at the samples without delay, 4e-8 with (NOTES.md)
            tol = 1e-6 if method == "talbot" else 5e-5
            assert np.max(np.abs(res.y - ref)) < tol, (q, method)


def _mp_Y(loop, K):
    parts = fo.as_loop(loop)

    def factor(f, s):  # each factor's closed form, written out in mpmath
        if isinstance(f, fo.FractionalFactor):
            return f.K * (s + f.a) ** f.q
        if isinstance(f, fo.OffsetFactor):
            return (f.K * (s**f.q + f.a)) ** f.power
        raise TypeError(type(f).__name__)

    def F(s):
        H = mpmath.polyval([mpmath.mpf(c) for c in parts.num], s) / mpmath.polyval(
            [mpmath.mpf(c) for c in parts.den], s)
        for f in parts.factors:
            H *= factor(f, s)
        H *= mpmath.exp(-s * parts.delay)
        G = K * H
        return G / (s * (1 + G))

    return F


@pytest.mark.parametrize(
    "name, times",
    [
        ("dc_cascade", [0.5, 2.0, 5.0, 11.0, 23.0]),
        ("foptd_exact", [0.5, 1.5, 2.5, 3.5, 7.3]),
        # not the biproper PID loop: its response jumps at t = 1, 2, ..., and mpmath's de Hoog
        # itself then errs by 3e-5 at t = 7.3 (test_jump_right_limits_with_delay checks it)
    ],
)
def test_against_mpmath_invertlaplace(name, times):
    # away from the jumps at t = n (the delay); 1e-6 is the bar
    if name == "dc_cascade":
        loop, K = cases.dc_motor_loop("cascade_exact"), cases.dc_motor_case("cascade_exact").gain
        mp_method = "talbot"
    else:
        loop, K = cases.foptd_loop(name.split("_")[1]), 1.0
        mp_method = "dehoog"
    F = _mp_Y(loop, K)
    with mpmath.workdps(30):
        ref = np.array([float(mpmath.invertlaplace(F, x, method=mp_method)) for x in times])
    res = fractional_step(loop, K=K, t=times)
    assert res.method == "talbot"
    assert np.max(np.abs(res.y - ref)) < 1e-6


def test_offset_stages_loop_against_mpmath_invertlaplace():
    # the designer's offset form on the FOPTD + PID loop: (s^-0.4 + 0.5)/(s^0.66 + 1); the
    # reference is written out here in mpmath from the loop's formula, not from its parts
    base = cases.foptd_loop("pid")
    loop = base.times(fo.OffsetFactor(0.66, 1.0, power=-1), fo.OffsetFactor(-0.4, 0.5))
    num, den = (np.atleast_1d(np.asarray(c[0][0], dtype=float))
                for c in (base.rational.num, base.rational.den))

    def F(s):
        G = (mpmath.polyval([mpmath.mpf(c) for c in num], s)
             / mpmath.polyval([mpmath.mpf(c) for c in den], s)
             * (s**-0.4 + 0.5) / (s**0.66 + 1) * mpmath.exp(-s * base.delay))
        return G / (s * (1 + G))

    times = [0.5, 1.5, 2.5, 3.5, 7.3]
    with mpmath.workdps(30):
        ref = np.array([float(mpmath.invertlaplace(F, x, method="dehoog")) for x in times])
    res = fractional_step(loop, t=times)
    assert np.max(np.abs(res.y - ref)) < 1e-6
    w = np.array([0.3, 2.0, 40.0])  # off-axis evaluation agrees with the loop's own response
    np.testing.assert_allclose(loop_at(loop, 1j * w), loop.response(w), rtol=1e-13)


def test_offset_stages_that_cancel_give_the_base_loop():
    base = cases.foptd_loop("pid")
    t = np.linspace(0.0, 30.0, 61)
    a = fractional_step(base.times(fo.OffsetFactor(0.66, 1.0), fo.OffsetFactor(0.66, 1.0,
                                                                               power=-1)), t=t)
    b = fractional_step(base, t=t)
    assert np.all(np.abs(a.y - b.y) <= a.error + b.error + 1e-12)
    inverse = base * fo.OffsetFactor(0.66, 1.0, power=-1)  # eq. 24's loop
    assert np.array_equal(fractional_step(inverse, t=t).y,
                          fractional_step(cases.foptd_loop("exact"), t=t).y)
    assert fo.matignon.loop_stable(inverse).stable and not fo.matignon.loop_stable(inverse,
                                                                                   K=5.0).stable


@pytest.mark.parametrize("q", [1.2, -1.5])
def test_offset_stage_that_can_vanish_on_the_principal_sheet_is_refused(q):
    loop = cases.foptd_loop("pid") * fo.OffsetFactor(q, 1.0, power=-1)
    with pytest.raises(ValueError, match=r"^loop\.factors\[0\] \(OffsetFactor\): q must lie "
                                         r"in \(-1, 1\)"):
        fractional_step(loop, t=[1.0])


@pytest.mark.parametrize("name", ["dc_cascade", "foptd_exact", "foptd_pid", "foptd_first_order"])
def test_two_methods_agree(name):
    if name == "dc_cascade":
        loop, K = cases.dc_motor_loop("cascade_exact"), cases.dc_motor_case("cascade_exact").gain
        t = np.linspace(0, 200.0, 401)
    else:
        loop, K = cases.foptd_loop(name.split("_", 1)[1]), 1.0
        t = np.linspace(0, 30.0, 601)
    a = fractional_step(loop, K=K, t=t, method="talbot")
    b = fractional_step(loop, K=K, t=t, method="product-integration")
    diff = np.abs(a.y - b.y)
    assert np.max(diff) < 1e-4                      # the stated agreement (module docstring)
    assert np.all(diff <= a.error + b.error + 1e-9)  # and both error estimates are honest


def test_jump_right_limits_with_delay():
    # biproper PID loop: y jumps at t = 1 by D = 0.149*5/1.5 * e(1-) and more at t = 2
    loop = cases.foptd_loop("pid")
    t = np.arange(0, 301) * 0.01
    ref = fo.simulate.closed_loop_step(loop, t_final=3.0, dt=0.001)
    res = fractional_step(loop, t=t)
    assert abs(res.y[100] - 0.149 * 5 / 1.5) < 1e-9            # y(1+) = D * e(0+) = D
    assert np.max(np.abs(res.y - ref.y[::10])) < 1e-6


def test_product_integration_is_second_order():
    # smooth loop, no delay: halving dt divides the error by about 4
    loop = fo.fractional.exact_loop(1 / (S * (S + 1)))
    t = np.linspace(0, 10, 51)
    exact = fo.simulate.closed_loop_step(loop, t_final=10.0, dt=0.2).y
    e1 = np.max(np.abs(fractional_step(loop, t=t, method="product-integration", dt=0.1).y - exact))
    e2 = np.max(np.abs(fractional_step(loop, t=t, method="product-integration", dt=0.05).y - exact))
    assert 3.0 < e1 / e2 < 5.0


def test_unstable_loop_grows_and_both_methods_agree():
    # 1/(1 + s^2.2) has poles at s = exp(+-j pi/2.2), Re > 0 (Matignon: unstable for alpha > 2).
    # Talbot's contour misses them; they are located, their residues added analytically.
    loop = fo.Loop(factors=(fo.FractionalFactor(-2.2),))
    assert rhp_zero_count(loop) == 2
    t = np.linspace(0, 40, 201)
    a = fractional_step(loop, t=t, method="talbot")
    b = fractional_step(loop, t=t, method="product-integration")
    p = np.exp(1j * np.pi / 2.2)
    assert np.max(np.abs(a.y[-20:])) > 10 * np.max(np.abs(a.y[:40]))
    # growth rate Re p: the envelope ratio over the last 10 s
    assert np.max(np.abs(a.y - b.y) / np.exp(p.real * t)) < 1e-4


def test_lightly_damped_poles_located_and_removed():
    # poles -0.05 +- 3j lie outside the Talbot contour at t = 100; they are located and removed
    G = 9.0025 / (S * (S + 0.1))
    t = np.linspace(0, 100, 201)
    res = fractional_step(fo.fractional.exact_loop(G), t=t, method="talbot")
    ref = fo.simulate.closed_loop_step(G, t_final=100.0, dt=0.5).y
    assert np.max(np.abs(res.y - ref)) < 1e-8


def test_rhp_zero_count_delay_integrator():
    # e^{-s}/s: stable for K < pi/2 (crossing at w = pi/2)
    loop = fo.Loop(1 / S, delay=1.0)
    assert rhp_zero_count(loop, K=0.99 * np.pi / 2) == 0
    assert rhp_zero_count(loop, K=1.01 * np.pi / 2) == 2


def test_loop_at_principal_branch():
    loop = fo.fractional.exact_loop(1 / (S + 2), fo.FractionalFactor(-0.5, a=1.0), delay=0.3)
    s = np.array([1 + 2j, -0.5 + 1j])
    ref = 1 / (s + 2) * (s + 1) ** -0.5 * np.exp(-0.3 * s)
    assert np.allclose(loop_at(loop, s), ref, rtol=1e-14)


def test_result_type_and_bad_input():
    loop = fo.bode_ideal(1.5, 1.0)
    res = fractional_step(loop, t=[0.0, 1.0])
    assert isinstance(res, FractionalStep) and res.y[0] == 0.0
    with pytest.raises(ValueError, match="method"):
        fractional_step(loop, t=[1.0], method="gl")
    with pytest.raises(ValueError, match="t must"):
        fractional_step(loop, t=[-1.0, 1.0])
    with pytest.raises(ValueError, match="K must not be 0"):
        fractional_step(loop, K=0.0, t=[1.0])
    with pytest.raises(ValueError, match="proper"):
        fractional_step(fo.Loop(factors=(fo.FractionalFactor(0.5),)), t=[1.0])
    with pytest.raises(ValueError, match="delay/dt"):
        fractional_step(fo.Loop(1 / S, delay=1.0), t=[1.0], method="product-integration",
                        dt=0.3)
    with pytest.raises(TypeError, match="loop must be"):
        fractional_step("L", t=[1.0])
