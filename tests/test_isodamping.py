"""Tests for fotools.isodamping: phase slope, crossover, flat band, step metrics, overshoot."""

import math

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fotools as fo
from fotools.isodamping import (
    flat_band,
    gain_crossover,
    overshoot_spread,
    phase_margin_deg,
    phase_slope,
    phase_slope_deg_per_decade,
    step_metrics,
)

roots = st.floats(0.05, 20.0)


@settings(max_examples=40, deadline=None)
@given(z=roots, p1=roots, p2=roots, tau=st.floats(0, 2), w=st.floats(0.05, 20))
def test_phase_slope_against_finite_difference_of_unwrapped_phase(z, p1, p2, tau, w):
    # independent: central difference of the unwrapped phase of a direct evaluation
    L = fo.fractional.exact_loop(ct.tf([1, z], [1, p1 + p2, p1 * p2]), delay=tau)
    h = 1e-5
    ws = w * np.exp([-h, 0.0, h])
    H = (1j * ws + z) / ((1j * ws + p1) * (1j * ws + p2)) * np.exp(-1j * ws * tau)
    ph = np.unwrap(np.angle(H))
    fd = (ph[2] - ph[0]) / (2 * h)
    assert phase_slope(L, w)[0] == pytest.approx(fd, abs=1e-6)


@pytest.mark.parametrize("q,a,w", [(0.5, 0.0, 3.0), (-0.8, 5.8, 5.8), (0.33, 1.0, 0.2)])
def test_phase_slope_fractional_closed_form(q, a, w):
    # d/dln w [q atan(w/a)] = q w a/(a^2 + w^2)
    L = fo.fractional.exact_loop(fo.FractionalFactor(q, a=a))
    assert phase_slope(L, w)[0] == pytest.approx(q * w * a / (a * a + w * w), abs=1e-14)


def test_deg_per_decade_units():
    L = ct.tf([1], [1, 1])
    # at w = 1: -0.5 rad/neper = -0.5 * 180/pi * ln 10 deg/decade
    ref = -0.5 * 180 / math.pi * math.log(10)
    assert phase_slope_deg_per_decade(L, 1.0)[0] == pytest.approx(ref)


def test_gain_crossover_single_and_multiple():
    # 1/(s(s+1)): w^4 (w^2 + 1) = 1 -> w = 0.786151
    np.testing.assert_allclose(gain_crossover(ct.tf([1], [1, 1, 0])), [0.7861513777574233])
    # 0.5/(s^2 + 0.1 s + 1): x^2 - 1.99 x + 0.75 = 0 with x = w^2 (two crossings)
    x = np.sort(np.roots([1, -1.99, 0.75]))
    np.testing.assert_allclose(gain_crossover(ct.tf([0.5], [1, 0.1, 1])), np.sqrt(x), rtol=1e-10)
    assert gain_crossover(ct.tf([0.5], [1, 1])).size == 0


@pytest.mark.parametrize("num,den,tau", [([1], [1, 1, 0], 0.0), ([2, 1], [1, 3, 2, 0], 0.3)])
def test_phase_margin_against_stability_margins(num, den, tau):
    L = fo.fractional.exact_loop(ct.tf(num, den), delay=tau)
    wgc = gain_crossover(L)[0]
    w = np.logspace(-1, 1, 2001)
    _, pm, _, _, w_ref, _ = ct.stability_margins(L.frd(w))
    assert wgc == pytest.approx(w_ref, rel=1e-3)
    assert phase_margin_deg(L, wgc) == pytest.approx(pm, abs=0.05)


def test_flat_band_closed_forms():
    # first-order lag: phase -atan(w) within 5 deg of -45 -> [tan 40, tan 50]
    fb = flat_band(ct.tf([1], [1, 1]), 1.0, 5.0)
    assert fb.w_low == pytest.approx(math.tan(math.radians(40)), rel=1e-9)
    assert fb.w_high == pytest.approx(math.tan(math.radians(50)), rel=1e-9)
    assert fb.width_decades == pytest.approx(math.log10(fb.w_high / fb.w_low))
    assert not fb.clipped
    # e^{-s}/s: phase -90 deg - w rad; within tol of its value at w0 -> w0 +- tol (rad)
    L = fo.fractional.exact_loop(ct.tf([1], [1, 0]), delay=1.0)
    fb = flat_band(L, 1.0, 10.0)
    assert fb.w_low == pytest.approx(1 - math.radians(10), rel=1e-9)
    assert fb.w_high == pytest.approx(1 + math.radians(10), rel=1e-9)
    # Bode's ideal loop: flat everywhere, the band is clipped at the search range
    fb = flat_band(fo.bode_ideal(1.5, 1.0), 1.0, 0.1, decades=3)
    assert fb.clipped and fb.width_decades == pytest.approx(6.0)


def test_step_metrics_second_order_closed_forms():
    zeta, wn = 0.3, 2.0
    T = ct.tf([wn**2], [1, 2 * zeta * wn, wn**2])
    t = np.linspace(0, 20, 20001)
    _, y = ct.step_response(T, t)
    m = step_metrics(t, y, 1.0)
    wd = wn * math.sqrt(1 - zeta**2)
    ref = 100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))
    assert m.overshoot_pct == pytest.approx(ref, abs=1e-4)  # sampled peak, dt = 1e-3
    assert m.peak_time == pytest.approx(math.pi / wd, abs=1e-3)


def test_overshoot_spread_second_order_family():
    # K wn^2/(s (s + 2 zeta wn)): closed loop wn' = sqrt(K) wn, zeta' = zeta/sqrt(K)
    zeta, wn = 0.6, 1.0
    L = ct.tf([wn**2], [1, 2 * zeta * wn, 0])
    gains = np.array([0.5, 1.0, 2.0, 4.0])
    res = overshoot_spread(L, gains, t_final=30.0, dt=0.001)
    z = zeta / np.sqrt(gains)
    ref = 100 * np.where(z < 1, np.exp(-np.pi * z / np.sqrt(np.abs(1 - z**2))), 0.0)
    np.testing.assert_allclose(res.overshoot_pct, ref, atol=1e-4)
    assert res.spread_pct == pytest.approx(ref.max() - ref.min(), abs=1e-4)
    assert res.realisation is None and res.stable.all()


def test_overshoot_spread_of_realised_bode_ideal_is_near_30_percent_and_flat():
    # the benchmark: a realised (wc/s)^1.5 keeps ~30 % overshoot over a 4x gain range
    L = fo.bode_ideal(1.5, 1.0)
    res = overshoot_spread(L, [0.5, 1.0, 2.0], t_final=40.0, dt=0.01, n=3, band=(0.1, 10.0))
    assert res.realisation.max_phase_error_deg < 0.01  # measured 0.001 deg over (0.1, 10)
    # Mittag-Leffler series, independent of the simulation
    ideal = fo.bodeideal.ideal_overshoot_pct(1.5)
    # measured 30.033, 30.026, 30.023 % against the ideal 30.020 %
    np.testing.assert_allclose(res.overshoot_pct, ideal, atol=0.05)
    assert res.spread_pct < 0.05
    # time scales as K^(-1/gamma): peak times 2.95 * (1/K)^(2/3)
    np.testing.assert_allclose(res.peak_time, fo.bodeideal.ideal_peak(1.5)[0] * np.array([2.0, 1.0,
                                                                                          0.5])
                               ** (2 / 3), atol=0.02)


def test_overshoot_spread_marks_unstable_gains():
    with pytest.warns(fo.simulate.UnstableLoopWarning):
        res = overshoot_spread(ct.tf([1], [1, 0]), [1.0, 2.0], delay=1.0, t_final=10.0, dt=0.01)
    assert list(res.stable) == [True, False]
    assert np.isnan(res.overshoot_pct[1]) and not np.isnan(res.spread_pct)


def test_bad_input():
    L = fo.fractional.exact_loop(fo.FractionalFactor(0.5), delay=1.0)
    with pytest.raises(ValueError, match="n"):
        overshoot_spread(L, [1.0], t_final=5.0)
    with pytest.raises(ValueError, match="delay"):
        overshoot_spread(L, [1.0], t_final=5.0, n=2, band=(0.1, 10), delay=1.0)
    with pytest.raises(ValueError, match="tol_deg"):
        flat_band(ct.tf([1], [1, 1]), 1.0, 0.0)
    with pytest.raises(TypeError, match="L"):
        phase_slope("L", 1.0)
    with pytest.raises(ValueError, match="w"):
        phase_slope(ct.tf([1], [1, 1]), -1.0)


@pytest.mark.parametrize("zeta", [0.2, 0.5, 0.9])
def test_step_metrics_against_step_info(zeta):
    # independent: python-control's step_info (2 % settling band) on the same samples
    T = ct.tf([4.0], [1, 4 * zeta, 4.0])
    t = np.linspace(0, 30, 6001)
    _, y = ct.step_response(T, t)
    info = ct.step_info(y, timepts=t, SettlingTimeThreshold=0.02, final_output=1.0)
    m = step_metrics(t, y, 1.0)
    assert m.overshoot_pct == pytest.approx(info["Overshoot"], abs=1e-9)
    assert m.settling_time == pytest.approx(info["SettlingTime"], abs=0.01)  # one sample
    assert m.peak_time == pytest.approx(info["PeakTime"], abs=1e-9)


def test_a_clipped_flat_band_reads_as_a_lower_bound():
    # 1/(s+1): phase -atan(w), within 5 deg of -45 deg between tan(40) and tan(50) rad/s,
    # log10(tan 50 / tan 40) = 0.1516 decades; a 90-deg tolerance runs into the 4-decade limit
    inner = fo.flat_band(ct.tf([1], [1, 1]), 1.0, 5.0)
    assert not inner.clipped
    assert inner.width_text() == "0.15 decades"
    assert inner.width_text(digits=3) == (
        f"{math.log10(math.tan(math.radians(50)) / math.tan(math.radians(40))):.3f} decades")
    wide = fo.flat_band(ct.tf([1], [1, 1]), 1.0, 90.0)
    assert wide.clipped and wide.width_text().startswith("at least ")
    with pytest.raises(ValueError, match="digits"):
        inner.width_text(digits=0)
