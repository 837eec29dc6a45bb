"""fotools.report (measure): a loop's numbers from one place, the overshoot as the true supremum.

References, each independent of the library's step engines:

* closed forms: the second-order loop 1/(s(s + 1)) (overshoot exp(-pi zeta/sqrt(1 - zeta^2)),
  crossover and margin), and the integrator with delay y' = 1 - y(t - 1), whose peak
  y(3) = 3/2 sits at a multiple of the delay;
* the paper's dead-time loop under its PID (eq. 22-23, rational with an exact delay):
  a method-of-steps integration with scipy's DOP853, segment by segment of the delay,
  which carries both limits at every multiple of the delay;
* the loops with fractional factors (the paper's eq. 24 shaper on that loop, and Monje's
  FO-PID at a gain where the peak is a cusp at t = 2L): the method of steps in the
  Laplace domain, y(t) = sum over n < t/L of (-1)^(n+1) f_n(t - nL), each f_n the step
  response of (K L_0)^n inverted by mpmath's Talbot in 20 digits.
"""

from __future__ import annotations

import math

import control as ct
import mpmath as mp
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

import fotools as fo
from fotools.paper import cases
from fotools.report import LoopReport, StepPeak, measure, step_peak

KP, KI, KD = 0.364, 0.22, 0.149  # eq. 23
TAU = 1.0  # eq. 22's dead time, s


# -- closed forms -----------------------------------------------------------------------

@pytest.mark.parametrize("K", [1.0, 4.0])
def test_second_order_loop_matches_its_closed_form(K):
    """K/(s(s + 1)): wn = sqrt(K), zeta = 1/(2 sqrt(K)); crossover where K = w sqrt(1 + w^2)."""
    r = measure(ct.tf([1], [1, 1, 0]), K=K)
    zeta = 1 / (2 * math.sqrt(K))
    over = 100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))
    assert r.step.overshoot_pct == pytest.approx(over, abs=1e-6)
    assert r.step.kind == "interior" and r.step.method == "delay line"
    assert r.step.peak_time == pytest.approx(math.pi / math.sqrt(K - 0.25), rel=1e-6)
    wgc = math.sqrt((math.sqrt(1 + 4 * K**2) - 1) / 2)
    assert r.wgc == pytest.approx(wgc, rel=1e-12)
    assert r.pm_deg == pytest.approx(90 - math.degrees(math.atan(wgc)), abs=1e-9)
    assert r.marginal.K_m == math.inf and r.stable


def test_integrator_with_delay_peaks_at_a_multiple_of_the_delay():
    """y' = 1 - y(t - 1): y = t - 1 on [1, 2], t - 1 - (t - 2)^2/2 on [2, 3]: y(3) = 1.5."""
    p = step_peak(fo.fractional.exact_loop(ct.tf([1], [1, 0]), delay=1.0), t_final=6.0)
    assert (p.overshoot_pct, p.peak_time, p.kind) == (pytest.approx(50.0, abs=1e-9), 3.0,
                                                      "cusp")


# -- the paper's dead-time loop under PID: DOP853, segment by segment -------------------

def _method_of_steps(K, *, t_end, tau=TAU):
    """Both limits of the step response of K C G e^{-s tau} under unity feedback (eq. 22,
    23), integrated by DOP853 on [n tau, (n+1) tau] with the delayed error of the segment
    before: returns the supremum and where it is (time, 'left' or 'right' or 'interior')."""
    ss = ct.ss(ct.tf([5 * KD * K, 5 * KP * K, 5 * KI * K], [1.5, 1.0, 0.0]))
    A, B, C, D = (np.asarray(m, dtype=float) for m in (ss.A, ss.B, ss.C, ss.D))
    segments = []  # dense solutions of x on segment n

    def u(n, t):  # the delayed error on segment n: e(t - tau) = 1 - y(t - tau)
        return 0.0 if n == 0 else 1.0 - y(n - 1, t - tau)

    def y(n, t):
        return float((C @ segments[n].sol(t))[0] + D[0, 0] * u(n, t))

    x = np.zeros(A.shape[0])
    for n in range(int(math.ceil(t_end / tau))):
        a, b = n * tau, (n + 1) * tau
        sol = solve_ivp(lambda t, x, n=n: A @ x + B[:, 0] * u(n, t), (a, b), x,
                        method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True)
        segments.append(sol)
        x = sol.y[:, -1]
    best = (-math.inf, None, None)
    for n in range(len(segments)):
        a, b = n * tau, (n + 1) * tau
        ts = np.linspace(a, b, 801)
        vals = np.array([y(n, t) for t in ts])
        k = int(np.argmax(vals))
        if 0 < k < ts.size - 1:
            res = minimize_scalar(lambda t, n=n: -y(n, t), bounds=(ts[k - 1], ts[k + 1]),
                                  method="bounded", options={"xatol": 1e-12})
            cand = (-res.fun, float(res.x), "interior")
        else:  # an end of the segment: at b the value is the left limit y(b-)
            cand = (vals[k], float(ts[k]), "right" if k == 0 else "left")
        best = max(best, cand, key=lambda c: c[0])
    return best


def _pid_loop():
    plant = fo.foptd()
    return fo.fractional.exact_loop(fo.pid(KP, KI, KD) * plant.rational, delay=plant.delay)


@pytest.mark.parametrize("K", [0.8, 1.0])
def test_paper_dead_time_loop_peaks_at_a_left_limit_as_the_method_of_steps_says(K):
    sup, t_sup, where = _method_of_steps(K, t_end=12.0)
    p = step_peak(_pid_loop(), K=K, t_final=60.0)
    assert where == "left" and t_sup == pytest.approx(2 * TAU)  # y(2L-): a jump follows
    assert p.kind == "left limit" and p.peak_time == pytest.approx(2 * TAU)
    # the delay line is second order in its step (0.003 s here): 1e-4 points
    assert p.overshoot_pct == pytest.approx(100 * (sup - 1), abs=1e-4)


def test_the_largest_sample_of_a_grid_misses_the_left_limit():
    """What a 600-point grid reads, without left limits, is several points lower."""
    K = 1.0
    sup, _, _ = _method_of_steps(K, t_end=12.0)
    res = fo.simulate.closed_loop_step(fo.pid(KP, KI, KD) * fo.foptd().rational, K=K, delay=TAU,
                              t_final=30.0, dt=0.05)
    grid = 100 * (res.y.max() - 1)
    assert 100 * (sup - 1) - grid > 1.0  # more than a point missed
    assert measure(_pid_loop(), K=K).step.overshoot_pct == pytest.approx(100 * (sup - 1),
                                                                         abs=1e-4)


# -- loops with fractional factors: the delay series, term by term, in mpmath ----------

def _series_step(L0, K, t, tau=TAU):
    """y(t) of K L0 e^{-s tau} under unity feedback, for t not a multiple of tau: the sum
    over n < t/tau of (-1)^(n+1) f_n(t - n tau), f_n = inverse Laplace of (K L0)^n / s
    (mpmath's Talbot, 20 digits). At t = m tau it gives the left limit y(m tau-)."""
    mp.mp.dps = 20
    t = mp.mpf(t)
    total, n = mp.mpf(0), 1
    while n * tau < t:
        total += (-1) ** (n + 1) * mp.invertlaplace(lambda s, n=n: (K * L0(s)) ** n / s,
                                                    t - n * tau, method="talbot")
        n += 1
    return float(total)


def _shaped_L0(s):
    """Eq. 22-24 without the delay: PID x plant x 1/(s^0.66 + 1)."""
    return (KP + KI / s + KD * s) * 5 / (1.5 * s + 1) / (s**0.66 + 1)


def _check_against_series(loop, L0, K, p, *, scan_end):
    at = _series_step(L0, K, p.peak_time * (1 + 1e-12) if p.kind != "left limit"
                      else p.peak_time)
    assert 100 * (at - 1) == pytest.approx(p.overshoot_pct, abs=1e-5)
    if p.kind == "interior":
        for dt in (-1e-3, 1e-3):  # a maximum: lower on both sides
            assert _series_step(L0, K, p.peak_time + dt) < at
    scan = [_series_step(L0, K, t) for t in np.arange(0.25, scan_end, 0.5)]
    assert max(scan) <= at + 1e-9  # nothing of the response is higher


@pytest.mark.parametrize("K", [0.8, 1.0])
def test_eq24_shaped_loop_matches_the_delay_series(K):
    case = cases.foptd_case("exact")
    loop = case.loop.scaled(case.gain)
    assert case.gain == 1.0
    p = step_peak(loop, K=K, t_final=case.t_final)
    _check_against_series(loop, _shaped_L0, K, p, scan_end=8.0)


def test_fopid_peak_is_a_cusp_at_twice_the_delay():
    """Monje's FO-PID on the dead-time plant, at 1.741 times its gain: the response rises
    to t = 2L and falls steeply after it (a fractional-power kink), so the peak is the
    value at 2L, above every neighbour."""
    case = cases.foptd_case("exact")
    m = fo.monje_tuning(fo.foptd(), wgc=case.wgc, pm_deg=case.pm_deg, A_db=-5.0, B_db=-10.0)
    Kp, Ki, lam, Kd, mu = m.controller.fractional_pid

    def L0(s):
        return (Kp + Ki * s ** (-lam) + Kd * s**mu) * 5 / (1.5 * s + 1)

    K = 1.741
    p = step_peak(m.loop, K=K, t_final=25 / case.wgc)
    assert p.kind == "cusp" and p.peak_time == 2 * TAU
    at = _series_step(L0, K, 2 * TAU * (1 + 1e-12))
    assert 100 * (at - 1) == pytest.approx(p.overshoot_pct, abs=1e-5)
    for dt in (-1e-3, -1e-6, 1e-6, 1e-3):
        assert _series_step(L0, K, 2 * TAU + dt) < at
    scan = [_series_step(L0, K, t) for t in np.arange(0.25, 8.0, 0.5)]
    assert max(scan) < at


# -- the report -------------------------------------------------------------------------

def test_a_sweep_reports_the_spread_over_the_stable_gains_and_the_unstable_ones():
    """1/(s(s + 1)(s + 2)): K_m = 6 (Routh: 3 * 2 = K), so 7 is unstable."""
    r = measure(ct.tf([1], [1, 3, 2, 0]), K=1.0, gains=[1.0, 2.0, 7.0])
    assert r.marginal.K_m == pytest.approx(6.0, rel=1e-9)
    assert r.unstable_gains == (7.0,) and math.isnan(r.overshoots_pct[2])
    assert r.peaks[2] is None
    assert r.spread_pct == pytest.approx(r.overshoots_pct[1] - r.overshoots_pct[0])
    assert r.overshoots_pct[0] == pytest.approx(r.step.overshoot_pct)
    for g, over in zip(r.gains[:2], r.overshoots_pct[:2], strict=True):
        assert over == pytest.approx(step_peak(ct.tf([1], [1, 3, 2, 0]), K=g,
                                               t_final=r.t_final).overshoot_pct)


def test_report_values_and_a_plant_with_dead_time():
    plant = fo.foptd()
    r = measure(plant, K=0.5)  # |5 e^{-s}/(1.5 s + 1)| = 1 at 1.3 rad/s; K_m = 0.64
    assert isinstance(r, LoopReport) and isinstance(r.step, StepPeak) and r.stable
    assert r.marginal.limit == "crossing"  # 5 e^{-s}/(1.5 s + 1): a phase crossover
    v = r.values()
    assert v["wgc"] == r.wgc and v["overshoot_pct"] == r.step.overshoot_pct
    assert v["flat_text"] == r.flat.width_text() and "spread_pct" not in v
    with pytest.raises(ValueError, match=r"unstable at K = 10"):
        step_peak(plant, K=10.0, t_final=20.0)


@pytest.mark.parametrize(("kwargs", "words"), [
    (dict(K=-1.0), "K"), (dict(K=float("nan")), "K"), (dict(gains=[[1.0, 2.0]]), "gains"),
    (dict(gains=[0.0, 1.0]), "gains must be finite and > 0"), (dict(gains="12"), "gains"),
    (dict(gains=np.ones(201)), "at most 200"), (dict(tol_deg=0.0), "tol_deg"),
    (dict(t_final=-1.0), "t_final"),
])
def test_bad_input_is_refused_by_name(kwargs, words):
    # a wrong value is a ValueError, a wrong type (gains="12") a TypeError: both by name
    with pytest.raises((ValueError, TypeError), match=words):
        measure(ct.tf([1], [1, 1, 0]), **kwargs)


def test_not_a_loop_is_refused_by_name():
    with pytest.raises(TypeError, match="loop must be"):
        measure("1/s")


def test_a_report_shows_itself_as_a_table_of_its_own_numbers():
    # zeta = 0.5: crossover 0.786 rad/s, margin 51.8 deg, overshoot 16.3 % (closed forms)
    r = fo.measure(ct.tf([1], [1, 1, 0]), gains=[0.5, 1.0, 2.0])
    md = r._repr_markdown_()
    lines = md.splitlines()
    assert lines[:2] == ["| quantity | value |", "| --- | --- |"]
    table = dict(line.strip("| ").split(" | ") for line in lines[2:])
    wgc = math.sqrt((math.sqrt(5) - 1) / 2)
    assert float(table["gain crossover (rad/s)"]) == pytest.approx(wgc, rel=1e-3)
    assert float(table["phase margin (deg)"]) == pytest.approx(
        180 - 90 - math.degrees(math.atan(wgc)), abs=0.01)
    assert table["step overshoot (%)"].startswith(f"{100 * math.exp(-math.pi / math.sqrt(3)):.2f}")
    assert float(table["overshoot spread over 0.5x-2x (points)"]) == pytest.approx(
        r.spread_pct, abs=0.005)
    assert table["closed loop"] == "stable" and "marginal gain" in table
