"""Tests for fotools.bodeideal: Bode's ideal loop, its phase margin and overshoot."""

import control as ct
import numpy as np
import pytest

import fotools as fo
from fotools.bodeideal import (
    bode_ideal,
    ideal_overshoot_pct,
    ideal_peak,
    ideal_phase_margin_deg,
    ideal_step,
)


@pytest.mark.parametrize("gamma,wc", [(1.5, 1.0), (1.2, 3.0), (0.7, 0.2)])
def test_phase_margin_against_stability_margins(gamma, wc):
    # independent: python-control's margins on the exact frequency response
    w = np.logspace(-3, 3, 3001) * wc
    _, pm, _, _, w_gc, _ = ct.stability_margins(bode_ideal(gamma, wc).frd(w))
    assert w_gc == pytest.approx(wc, rel=1e-3)
    assert pm == pytest.approx(ideal_phase_margin_deg(gamma), abs=1e-6)
    assert ideal_phase_margin_deg(gamma) == pytest.approx(180 - 90 * gamma)


def test_phase_is_constant_and_gain_slope():
    L = bode_ideal(1.3, 2.0)
    w = np.logspace(-3, 3, 50)
    np.testing.assert_allclose(L.phase_deg(w), -117.0)
    np.testing.assert_allclose(np.real(L.log_derivative(w)), -1.3)  # -26 dB/decade
    np.testing.assert_allclose(fo.isodamping.phase_slope(L, w), 0.0, atol=1e-15)


@pytest.mark.parametrize("gamma", [0.6, 1.2, 1.5, 1.8])
def test_series_against_talbot(gamma):
    # two independent inversions of 1/(s (1 + s^gamma))
    t = np.array([0.3, 1.0, 2.5, 6.0])
    np.testing.assert_allclose(ideal_step(gamma, t), ideal_step(gamma, t, method="talbot"),
                               atol=1e-10)


def test_gamma_one_is_first_order_and_two_limit_is_cosine():
    t = np.linspace(0, 5, 11)
    np.testing.assert_allclose(ideal_step(1.0, t, wc=2.0), 1 - np.exp(-2 * t), atol=1e-14)
    # gamma -> 2: 1 - cos(t); at gamma = 1.999 the difference is O(1e-3) over one period
    np.testing.assert_allclose(ideal_step(1.999, t), 1 - np.cos(t), atol=5e-3)


def test_overshoot_values():
    # issue: gamma = 1.5 gives PM 45 deg and overshoot "near 30 %"; Talbot check at the peak
    tp, yp = ideal_peak(1.5)
    talbot = ideal_step(1.5, [tp], method="talbot")[0]
    assert yp == pytest.approx(talbot, abs=1e-10)
    assert ideal_overshoot_pct(1.5) == pytest.approx(30.02, abs=0.01)
    # the peak is a maximum: a dense Talbot scan does not exceed it
    scan = ideal_step(1.5, np.linspace(2.0, 4.0, 41), method="talbot")
    assert scan.max() <= yp + 1e-12
    assert ideal_overshoot_pct(1.0) == 0.0 and ideal_overshoot_pct(0.5) == 0.0
    assert ideal_overshoot_pct(1.999) == pytest.approx(100.0, abs=0.3)
    assert ideal_peak(1.999)[0] == pytest.approx(np.pi, abs=0.01)  # cos peak at pi


def test_overshoot_monotone_in_gamma_and_independent_of_wc():
    g = [1.1, 1.3, 1.5, 1.7, 1.9]
    over = [ideal_overshoot_pct(x) for x in g]
    assert all(a < b for a, b in zip(over, over[1:], strict=False))
    tp1, yp1 = ideal_peak(1.4, wc=1.0)
    tp3, yp3 = ideal_peak(1.4, wc=3.0)
    assert tp3 == pytest.approx(tp1 / 3) and yp3 == pytest.approx(yp1)


@pytest.mark.parametrize("gamma", [0.0, 2.0, -1.0, float("nan")])
def test_bad_gamma(gamma):
    with pytest.raises(ValueError, match="gamma"):
        bode_ideal(gamma, 1.0)


def test_bad_input():
    with pytest.raises(ValueError, match="wc"):
        bode_ideal(1.5, 0.0)
    with pytest.raises(ValueError, match="method"):
        ideal_step(1.5, [1.0], method="euler")
    with pytest.raises(ValueError, match="t"):
        ideal_step(1.5, [-1.0])


def _series_120_digits(gamma, x):
    """1 - E_gamma(-x^gamma) summed in 120-digit arithmetic (independent of the library)."""
    import mpmath

    with mpmath.workdps(120):
        z, g = -mpmath.mpf(x) ** mpmath.mpf(gamma), mpmath.mpf(gamma)
        total, k = mpmath.mpf(0), 0
        while True:
            term = z**k / mpmath.gamma(g * k + 1)
            total += term
            if k > 10 and abs(term) < mpmath.mpf(10) ** -100:
                return float(1 - total)
            k += 1


@pytest.mark.parametrize(("gamma", "wc", "t"), [(1.99, 1.0, 60.0), (1.99, 2.0, 25.0),
                                                (1.9, 1.0, 40.0), (1.6, 0.5, 100.0),
                                                (1.2, 1.0, 50.0), (0.7, 3.0, 10.0)])
def test_talbot_at_large_times_against_120_digit_series(gamma, wc, t):
    # regression: Talbot's contour missed the poles wc exp(+-j pi/gamma) and returned
    # 1.0000029 for gamma = 1.99, t = 60 (truth 1.5964589, 120-digit series)
    ref = _series_120_digits(gamma, wc * t)
    assert ideal_step(gamma, [t], wc=wc, method="talbot")[0] == pytest.approx(ref, abs=1e-12)
    if wc * t <= 60:
        assert ideal_step(gamma, [t], wc=wc)[0] == pytest.approx(ref, abs=1e-12)
