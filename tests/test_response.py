"""fo.step and fo.stable: one step response and one stability verdict for any loop.

References: closed forms (the second-order step, the method of steps for a delayed
integrator and a delayed gain, the Mittag-Leffler step of Bode's ideal loop summed in
mpmath), and the marginal gains 8 of 1/(s + 1)^3 and pi/2 of e^{-s}/s.
"""

import math

import control as ct
import mpmath
import numpy as np
import pytest

import fotools as fo

S = ct.tf("s")


def _second_order(t, zeta=0.5, wn=1.0):
    wd = wn * math.sqrt(1 - zeta**2)
    return 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2)
                                        * np.sin(wd * t))


@pytest.mark.parametrize("method", ["auto", "march", "talbot"])
def test_a_second_order_step_matches_its_closed_form(method):
    t = np.linspace(0.0, 12.0, 241)
    res = fo.step(1 / (S * (S + 1)), t=t, method=method)
    assert isinstance(res, ct.TimeResponseData) and res.method == ("march" if method == "auto"
                                                                    else method)
    np.testing.assert_allclose(res.outputs, _second_order(t), atol=1e-6)
    np.testing.assert_array_equal(res.time, t)
    if method == "talbot":
        assert np.all(res.error < 1e-6)


def _delayed_integrator(t, K):
    # y' = K (1 - y(t - 1)), y = 0 before 1: the method of steps on [1, 4]
    t = np.asarray(t)
    y = np.where(t > 1, K * (t - 1), 0.0)
    y = y - np.where(t > 2, K**2 * (t - 2) ** 2 / 2, 0.0)
    return y + np.where(t > 3, K**3 * (t - 3) ** 3 / 6, 0.0)


@pytest.mark.parametrize("method", ["march", "talbot"])
def test_a_delayed_integrator_matches_the_method_of_steps(method):
    loop = fo.fractional.exact_loop(1 / S, delay=1.0)
    t = np.linspace(0.0, 4.0, 4001)  # the march holds the delayed error over each step
    res = fo.step(loop, K=0.5, t=t, method=method)
    np.testing.assert_allclose(res.outputs, _delayed_integrator(t, 0.5), atol=1e-6)


@pytest.mark.parametrize("method", ["march", "talbot"])
def test_a_delayed_gain_jumps_and_its_left_limits_ride_along(method):
    # y(t) = 0.5 (1 - y(t - 1)): 0 on [0, 1), 0.5 on [1, 2), 0.25 on [2, 3), 0.375 on [3, 4)
    loop = fo.fractional.exact_loop(ct.tf([0.5], [1.0]), delay=1.0)
    t = np.linspace(0.0, 3.5, 8)
    res = fo.step(loop, t=t, method=method)
    right = np.array([0, 0, 0.5, 0.5, 0.25, 0.25, 0.375, 0.375])
    left = np.array([0, 0, 0, 0.5, 0.5, 0.25, 0.25, 0.375])
    np.testing.assert_allclose(res.outputs, right, atol=1e-6)
    np.testing.assert_allclose(res.y_left, left, atol=1e-6)


def test_bodes_ideal_loop_steps_as_its_mittag_leffler_function():
    # 1/s^1.5: y = 1 - E_1.5(-t^1.5), the series summed in 30 digits
    loop = fo.Loop(factors=(fo.FractionalFactor(-1.5),))
    t = np.array([0.5, 1.0, 2.9534, 6.0])

    def ml(z, a=1.5):
        with mpmath.workdps(30):
            return float(mpmath.nsum(lambda k: mpmath.mpf(z) ** k / mpmath.gamma(a * k + 1),
                                     [0, mpmath.inf]))

    ref = np.array([1 - ml(-(x**1.5)) for x in t])
    res = fo.step(loop, t=t)
    assert res.method == "talbot"
    np.testing.assert_allclose(res.outputs, ref, atol=1e-8)


def test_march_is_refused_where_it_does_not_apply_with_the_reason():
    frac = fo.Loop(factors=(fo.FractionalFactor(-1.5),))
    with pytest.raises(ValueError, match=r"method='march' needs a rational loop, got 1 "
                                         r"fractional factor"):
        fo.step(frac, t=[0.0, 1.0], method="march")
    with pytest.raises(ValueError, match="method='march' needs t uniform from 0"):
        fo.step(1 / (S + 1), t=[0.0, 1.0, 3.0], method="march")
    with pytest.raises(ValueError, match=r"the delay 0\.25 s to be a whole number of steps"):
        fo.step(fo.fractional.exact_loop(1 / (S + 1), delay=0.25), t=np.linspace(0, 1, 3),
                method="march")
    with pytest.raises(ValueError, match="method must be one of"):
        fo.step(1 / (S + 1), t=[0.0, 1.0], method="euler")
    # auto falls back to the exact inversion on a grid the march cannot take
    res = fo.step(1 / (S + 1), t=[0.0, 1.0, 3.0])
    np.testing.assert_allclose(res.outputs, 0.5 * (1 - np.exp(-2 * np.array([0, 1, 3.0]))),
                               atol=1e-8)


@pytest.mark.parametrize("K, ok, n", [(7.9, True, 0), (8.1, False, 2)])
def test_a_rational_loop_is_judged_by_routh_and_in_zero_pole_form_by_eigenvalues(K, ok, n):
    # 1 + K/(s + 1)^3: marginal gain 8 (Routh), two poles cross at s = +- j sqrt(3)
    tf = fo.stable(1 / (S + 1) ** 3, K=K)
    zpk = fo.stable(fo.Loop(factors=(fo.ZpkFactor([], [-1.0, -1.0, -1.0], 1.0),)), K=K)
    assert tf == fo.Stability(ok, n, "routh")
    assert zpk == fo.Stability(ok, n, "eigenvalues")


@pytest.mark.parametrize("K, ok", [(1.55, True), (1.6, False)])
def test_a_delay_loop_is_judged_by_the_argument_principle(K, ok):
    v = fo.stable(fo.fractional.exact_loop(1 / S, delay=1.0), K=K)  # stable for K < pi/2
    assert v.stable is ok and v.method == "argument principle"
    assert fo.stable(fo.foptd(), K=K).method == "argument principle"  # a plant with dead time


@pytest.mark.parametrize("gamma, ok", [(1.5, True), (1.95, True), (2.05, False)])
def test_a_fractional_loop_is_stable_as_matignon_says(gamma, ok):
    # 1 + s^-gamma = 0 at s^gamma = -1: |arg s| = pi/gamma, stable iff gamma < 2
    v = fo.stable(fo.Loop(factors=(fo.FractionalFactor(-gamma),)))
    assert v.stable is ok and v.method == "argument principle"
    assert fo.matignon.matignon_stable([1.0, 0.0, 1.0], gamma / 2).stable is ok


def test_a_biproper_fractional_loop_with_delay_jumps_by_the_powers_of_its_limit():
    # L = 0.5 e^{-s} ((s + 1)/(s + 2))^0.5: L(inf) = 0.5, so y jumps by 0.5 at t = 1 and by
    # -0.25 at t = 2; the reference is the response a micro-second either side
    loop = fo.fractional.exact_loop(ct.tf([0.5], [1.0]), fo.FractionalFactor(0.5, a=1.0),
                         fo.FractionalFactor(-0.5, a=2.0), delay=1.0)
    res = fo.step(loop, t=[0.5, 1.0, 1.5, 2.0, 2.5])
    np.testing.assert_allclose(res.outputs - res.y_left, [0, 0.5, 0, -0.25, 0], atol=1e-9)
    h = 1e-7
    near = fo.timeresponse.fractional_step(loop, t=[1 - h, 1 + h, 2 - h, 2 + h]).y
    np.testing.assert_allclose([res.y_left[1], res.outputs[1], res.y_left[3], res.outputs[3]],
                               near, atol=1e-4)
    peak = fo.report.step_peak(loop, t_final=30.0)  # the report reads the same limits
    assert peak.kind in ("jump", "left limit", "interior", "cusp")
    lo = fo.step(loop, t=np.linspace(0.0, 30.0, 3001)).outputs.max()
    assert peak.overshoot_pct >= 100 * (lo / peak.final_value - 1) - 1e-6
