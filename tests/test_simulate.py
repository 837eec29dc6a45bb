"""Tests for fotools.simulate: exact-delay closed-loop step responses."""

import math
import warnings

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fotools as fo
from fotools._delayline import delay_radius, delay_radius_dense, delay_stable, foh, rational_ss
from fotools.simulate import (
    UnstableLoopWarning,
    closed_loop_step,
    closed_loop_step_pade,
    closed_loop_steps,
)

INTEGRATOR = ct.tf([1.0], [1.0, 0.0])


def method_of_steps(t, K, tau):
    """y' = K (1 - y(t - tau)), y = 0 for t <= tau: 1 - y = sum_n (-K)^n (t - n tau)_+^n / n!."""
    total = np.zeros_like(t)
    for n in range(1, int(t.max() / tau) + 1):
        total += (-K) ** n * np.clip(t - n * tau, 0, None) ** n / math.factorial(n)
    return -total


@pytest.mark.parametrize("K,tau", [(1.0, 1.0), (0.5, 2.0), (1.4, 1.0)])
def test_integrator_with_delay_matches_method_of_steps(K, tau):
    res = closed_loop_step(INTEGRATOR, K=K, delay=tau, t_final=8 * tau, dt=tau / 100)
    # closed form by the method of steps; the FOH error is O(dt^2): 1e-4 is ~10x its size
    np.testing.assert_allclose(res.y, method_of_steps(res.t, K, tau), atol=1e-4)
    assert res.stable  # K tau < pi/2


def test_second_order_convergence():
    # halving dt divides the error by ~4 (first-order hold of the error signal)
    errs = []
    for dt in (0.1, 0.05, 0.025):
        res = closed_loop_step(INTEGRATOR, delay=1.0, t_final=6.0, dt=dt)
        errs.append(abs(res.y - method_of_steps(res.t, 1.0, 1.0)).max())
    ratios = np.array(errs[:-1]) / np.array(errs[1:])
    np.testing.assert_allclose(ratios, 4.0, rtol=0.1)


@settings(max_examples=25, deadline=None)
@given(a=st.floats(0.1, 10.0), K=st.floats(0.1, 5.0))
def test_first_order_lag_no_delay_exact(a, K):
    # L = 1/(s + a): y = K/(K + a) (1 - exp(-(K + a) t)), exact at the samples
    res = closed_loop_step(ct.tf([1.0], [1.0, a]), K=K, t_final=5.0, dt=0.01)
    ref = K / (K + a) * (1 - np.exp(-(K + a) * res.t))
    np.testing.assert_allclose(res.y, ref, atol=1e-12)


def test_biproper_loop_jump_with_delay():
    # L = 2 (constant), delay 1: y(t) = 2 (1 - y(t-1)) -> y = 0, 2, -2, 6, ... on [0,1),[1,2),...
    # an unstable difference equation (|K D| = 2 > 1); the sampled values are exact
    with pytest.warns(UnstableLoopWarning):
        res = closed_loop_step(ct.tf([2.0], [1.0]), delay=1.0, t_final=3.5, dt=0.5)
    np.testing.assert_allclose(res.y, [0, 0, 2, 2, -2, -2, 6, 6])
    assert not res.stable


def test_biproper_loop_half_gain_converges():
    # y = 0.5 (1 - y(t - 1)) -> y_k = 0.5 - 0.5 y_{k-1}: 0, .5, .25, .375, ... -> 1/3; stable
    res = closed_loop_step(ct.tf([0.5], [1.0]), delay=1.0, t_final=40.0, dt=1.0)
    assert res.stable
    np.testing.assert_allclose(res.y[:4], [0.0, 0.5, 0.25, 0.375])
    np.testing.assert_allclose(res.y_left[:4], [0.0, 0.0, 0.5, 0.25])  # limits before the jumps
    np.testing.assert_allclose(res.y[-1], 1 / 3, atol=1e-9)


def test_pade_approaches_exact_as_order_grows():
    exact = closed_loop_step(INTEGRATOR, delay=1.0, t_final=10.0, dt=0.01)
    ref = method_of_steps(exact.t, 1.0, 1.0)
    errs = [abs(closed_loop_step_pade(INTEGRATOR, delay=1.0, order=n, t_final=10.0,
                                      dt=0.01).y - ref).max() for n in (1, 2, 4, 8, 16)]
    assert all(a > b for a, b in zip(errs, errs[1:], strict=False))  # monotone decrease
    # Pade converges slowly in max norm (the corner of the ramp at t = 1): 0.0104 at order 16
    assert errs[-1] < 0.012
    assert abs(exact.y - ref).max() < 1e-4 < errs[-1]  # exact delay beats Pade 16


def test_foptd_loop_against_high_order_pade():
    # eq. 22-23 with a derivative filter (strictly proper loop): Pade 16 vs exact delay
    P = fo.foptd()
    L = fo.pid(0.364, 0.22, 0.149, N=10) * P.rational
    exact = closed_loop_step(L, delay=P.delay, t_final=30.0, dt=0.01)
    diffs = [closed_loop_step_pade(L, delay=1.0, order=n, t_final=30.0, dt=0.01).y - exact.y
             for n in (2, 6, 16)]
    rms = [np.sqrt(np.mean(d**2)) for d in diffs]
    assert rms[0] > rms[1] > rms[2]
    assert rms[2] < 0.01  # measured 0.0062; the max error near t = 1 stays large (0.13)
    assert abs(diffs[2][exact.t > 5]).max() < 0.002  # measured 6.3e-4


def test_exact_loop_with_delay_accepted():
    P = fo.foptd()
    C = fo.pid(0.364, 0.22, 0.149)
    a = closed_loop_step(P.loop * C, t_final=20.0, dt=0.01)
    b = closed_loop_step(C * P.rational, delay=1.0, t_final=20.0, dt=0.01)
    np.testing.assert_array_equal(a.y, b.y)
    assert a.delay_steps == 100


def test_sweep_equals_single_runs():
    L = fo.pid(0.364, 0.22, 0.149) * fo.foptd().rational
    sw = closed_loop_steps(L, [0.8, 1.2], delay=1.0, t_final=10.0, dt=0.05)
    for i, K in enumerate((0.8, 1.2)):
        np.testing.assert_allclose(sw.y[i], closed_loop_step(L, K=K, delay=1.0, t_final=10.0,
                                                             dt=0.05).y, atol=1e-14)


def test_default_dt_makes_delay_whole_steps():
    res = closed_loop_step(INTEGRATOR, K=0.5, delay=0.77, t_final=10.0)
    assert res.delay_steps * res.dt == pytest.approx(0.77, rel=1e-12)
    assert res.t[-1] >= 10.0 - 1e-9


def test_unstable_delay_loop_warns():
    # integrator with delay is unstable for K tau > pi/2
    with pytest.warns(UnstableLoopWarning, match="unstable"):
        res = closed_loop_step(INTEGRATOR, K=1.7, delay=1.0, t_final=5.0, dt=0.01)
    assert not res.stable
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert closed_loop_step(INTEGRATOR, K=1.5, delay=1.0, t_final=5.0, dt=0.01).stable


def test_unstable_loop_without_delay_warns():
    with pytest.warns(UnstableLoopWarning):
        closed_loop_step(ct.tf([1.0], [1.0, -1.0]), K=0.5, t_final=1.0)


def test_bad_input():
    with pytest.raises(ValueError, match="t_final"):
        closed_loop_step(INTEGRATOR, t_final=0.0)
    with pytest.raises(ValueError, match="dt"):
        closed_loop_step(INTEGRATOR, delay=0.1, t_final=1.0, dt=0.2)
    with pytest.raises(ValueError, match="delay/dt"):
        closed_loop_step(INTEGRATOR, delay=1.0, t_final=1.0, dt=0.3)
    with pytest.raises(ValueError, match="delay"):
        closed_loop_step(INTEGRATOR, delay=-1.0, t_final=1.0)
    with pytest.raises(ValueError, match="proper"):
        closed_loop_step(ct.tf([1.0, 0.0], [1.0]), t_final=1.0)
    with pytest.raises(TypeError, match="fractional"):
        closed_loop_step(fo.fractional.exact_loop(fo.FractionalFactor(-0.5)), t_final=1.0)
    with pytest.raises(TypeError, match="L"):
        closed_loop_step("1/s", t_final=1.0)
    with pytest.raises(ValueError, match="ill-posed"):
        closed_loop_step(ct.tf([1.0], [1.0]), K=-1.0, t_final=1.0)


@settings(max_examples=20, deadline=None)
@given(p1=st.floats(0.2, 5.0), p2=st.floats(0.2, 5.0), z=st.floats(0.1, 5.0),
       K=st.floats(0.1, 10.0))
def test_no_delay_matches_python_control_step_response(p1, p2, z, K):
    # independent: ct.step_response of ct.feedback(K L, 1) on the same samples
    L = ct.tf([1.0, z], [1.0, p1 + p2, p1 * p2])
    res = closed_loop_step(L, K=K, t_final=10.0, dt=0.01)
    _, ref = ct.step_response(ct.feedback(K * L, 1), res.t)
    np.testing.assert_allclose(res.y, ref, atol=1e-9)


# -- the delay-line stability test against the dense eigensolve it replaced ---------------

_S = ct.tf("s")


@pytest.mark.parametrize("L", [1 / (_S + 1), 1 / (_S * (_S + 1)), (_S + 2) / (_S**2 + 0.5 * _S + 1),
                               (2 * _S + 1) / (_S + 3), 1 / (_S * (_S + 1) * (_S + 2)),
                               fo.carlson(0.5, 2) / (_S + 1)],
                         ids=["lag", "type1", "lead", "biproper", "type1-3", "carlson"])
@pytest.mark.parametrize("K", [0.3, 1.0, 2.5, 6.0])
@pytest.mark.parametrize(("m", "dt"), [(1, 0.5), (5, 0.1), (40, 0.02)])
def test_delay_radius_matches_dense_eigensolve(L, K, m, dt):
    # reference: numpy.linalg.eigvals of the (n + m)-state companion matrix of the sampled loop
    A, B, C, D, _ = rational_ss(L, 0.0)
    Phi, G0, G1 = foh(A, B, dt)
    c = C.ravel()
    dense = delay_radius_dense(Phi, G0, G1, c, D, K, m)
    assert delay_radius(Phi, G0, G1, c, D, K, m) == pytest.approx(dense, rel=1e-9, abs=1e-12)
    if abs(dense - 1.0) > 1e-6:  # the verdict is well posed away from the circle
        assert delay_stable(Phi, G0, G1, c, D, K, m) == (dense <= 1.0 + 1e-9)


def test_delay_stability_cost_does_not_grow_with_delay_steps():
    # regression: closed_loop_step(1/(s+1), delay=1, t_final=1) built a dense 3000 x 3000
    # eigenproblem (34 s); the count is independent of m, so 10**5 delay steps are fine.
    # Reference radius: the continuous loop's rightmost root of s + 1 + exp(-s) = 0 is
    # s = W_0(-e) - 1 = -0.605021 + 1.788188j (mpmath.lambertw), so the sampled radius is
    # exp(-0.605021 dt) up to O(dt^2).
    res = fo.simulate.closed_loop_step(1 / (_S + 1), delay=1.0, t_final=1.0)
    assert res.delay_steps == 3000 and res.stable
    m = 100_000
    A, B, C, D, _ = rational_ss(1 / (_S + 1), 0.0)
    Phi, G0, G1 = foh(A, B, 1.0 / m)
    assert delay_stable(Phi, G0, G1, C.ravel(), D, 1.0, m)
    r = delay_radius(Phi, G0, G1, C.ravel(), D, 1.0, m)
    assert math.log(r) * m == pytest.approx(-0.605020917292707, rel=1e-4)
    assert not delay_stable(Phi, G0, G1, C.ravel(), D, 3.0, m)  # K_m = 2.2618 (exact delay)


def test_warn_false_records_instability_without_a_warning():
    """warn=False (issue 16: a keyword, not warning filters): the same response, the same
    stable flags, no UnstableLoopWarning; K/(s+1) with K = -3 has its pole at s = 2."""
    s = ct.tf("s")
    with pytest.warns(fo.simulate.UnstableLoopWarning):
        loud = fo.simulate.closed_loop_steps(1 / (s + 1), [-3.0, 1.0], t_final=1.0, dt=0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any warning fails
        quiet = fo.simulate.closed_loop_steps(1 / (s + 1), [-3.0, 1.0], t_final=1.0, dt=0.01,
                                     warn=False)
        spread = fo.isodamping.overshoot_spread(1 / (s + 1), [-3.0, 1.0], t_final=1.0, dt=0.01,
                                     warn=False)
    assert list(quiet.stable) == list(loud.stable) == [False, True]
    np.testing.assert_array_equal(quiet.y, loud.y)
    # closed loop -3/(s - 2): y(t) = -3/2 (e^{2t} - 1)
    assert np.isclose(quiet.y[0, -1], -1.5 * (np.exp(2.0) - 1.0), rtol=1e-3)
    assert np.isnan(spread.overshoot_pct[0]) and list(spread.stable) == [False, True]


# ---- the block marches (simulate._constant_input_states, _delay_blocks) -------------------

def _foh_recursion_mp(loop, K, n_steps, dps=30):
    """The delay recursion of _delay_steps, one step at a time in dps-digit arithmetic on
    the same (float) Phi, G0, G1, c, D: the exact result of the scheme."""
    import mpmath as mp

    with mp.workdps(dps):
        Phi, G0, G1 = (mp.matrix(v.tolist()) for v in (loop.Phi, loop.G0, loop.G1))
        c, D, K, m = mp.matrix([loop.c.tolist()]), mp.mpf(float(loop.D)), mp.mpf(K), loop.m
        ep, em, y = [mp.mpf(1)] + [mp.mpf(0)] * n_steps, [mp.mpf(0)] * (n_steps + 1), [0.0]
        x = mp.matrix(loop.n, 1)
        for k in range(n_steps):
            j = k - m
            u0 = K * ep[j] if j >= 0 else 0
            u1 = K * em[j + 1] if j + 1 >= 0 else 0
            x = Phi * x + G0 * u0 + G1 * u1
            cx = (c * x)[0]
            em[k + 1] = 1 - (cx + D * u1)
            yk = cx + D * (K * ep[j + 1] if j + 1 >= 0 else 0)
            y.append(float(yk))
            ep[k + 1] = 1 - yk
        return np.array(y)


@pytest.mark.parametrize("K, stable", [(0.2, True), (0.5, False)])
def test_delay_march_equals_the_recursion_in_exact_arithmetic(K, stable):
    """10/(s+1)^3 with a 1 s delay (100 samples), 10,000 steps: a stable gain is marched
    100 steps at a time, an unstable one step by step. Blocks repeat the same rounded
    maps, which moves a growing mode: at K = 0.5 (growing to 1e9) the blocks are 2e-10
    off the 30-digit recursion, relative, and the steps 8e-12; at K = 0.2 both are
    within 1e-14."""
    from fotools._delayline import SampledLoop
    from fotools.simulate import _delay_blocks, _delay_steps

    L = ct.tf([10.0], [1.0, 3.0, 3.0, 1.0])
    A, B, C, D, _ = rational_ss(L, 1.0)
    loop = SampledLoop(A, B, C, D, 0.01, 100)
    assert loop.stable(K) is stable
    ref = _foh_recursion_mp(loop, K, 10_000)
    scale = np.maximum(1.0, np.abs(ref))
    y = closed_loop_steps(L, [K], delay=1.0, t_final=100.0, dt=0.01, warn=False).y[0]
    err = np.max(np.abs(y - ref) / scale)
    assert err < (1e-13 if stable else 4e-11)
    # the other march: as close on the stable loop, far worse on the unstable one (25x here)
    other = (_delay_steps if stable else _delay_blocks)(loop, np.array([K]), 10_000)[0][0]
    err_other = np.max(np.abs(other - ref) / scale)
    assert (err_other < 1e-13) if stable else (err_other > 5 * err)


@pytest.mark.parametrize("K", [0.5, 2.0])
def test_no_delay_march_of_a_light_damped_loop_against_the_closed_form(K):
    """3/(s^2 + 0.01 s + 1) at gain K: y = f (1 - e^{-at} (cos wt + (a/w) sin wt)),
    a = 0.005, w^2 = 1 + 3K - a^2, f = 3K/(1 + 3K); 50,000 steps, marched 223 at a time."""
    L = ct.tf([3.0], [1.0, 0.01, 1.0])
    res = closed_loop_steps(L, [K], t_final=100.0, dt=0.002)
    a, w, f = 0.005, math.sqrt(1 + 3 * K - 0.005**2), 3 * K / (1 + 3 * K)
    t = res.t
    exact = f * (1 - np.exp(-a * t) * (np.cos(w * t) + a / w * np.sin(w * t)))
    # both marches are within 1.2e-12 of it here (the rounding of expm and of 50,000 steps)
    np.testing.assert_allclose(res.y[0], exact, rtol=0, atol=1e-11)
