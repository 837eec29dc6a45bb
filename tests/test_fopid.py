"""Tests of fotools.fopid: PI^lambda D^mu loops and Monje's tuning.

References: the five conditions recomputed from the exact response; the
integer-order PI (lambda = 1) simulated by closed_loop_step (FOMCON's failing
case); the exact controller against its Oustaloup realisation.
"""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

import fotools as fo
from fotools.fopid import fopid_controller, monje_tuning, pid_tuning
from fotools.paper import cases

S = ct.tf("s")


@pytest.mark.parametrize("name", ["foptd", "dc"])
def test_monje_conditions_hold(name):
    if name == "foptd":
        plant, case = fo.foptd(), cases.foptd_case("exact")
    else:
        plant, case = fo.dc_motor(), cases.dc_motor_case("cascade_exact")
    d = monje_tuning(plant, wgc=case.wgc, pm_deg=case.pm_deg, A_db=-5.0, B_db=-10.0)
    assert d.met
    w = np.array([case.wgc])
    assert abs(d.loop.magnitude(w)[0] - 1) < 1e-9                                    # 1
    assert abs(180 + d.loop.phase_deg(w)[0] - case.pm_deg) < 1e-7                     # 2
    eps = 1e-5  # 3: flat phase, by a central difference of the exact phase
    slope = (d.loop.phase_rad(w * (1 + eps))[0] - d.loop.phase_rad(w * (1 - eps))[0]) / (
        np.log1p(eps) - np.log1p(-eps))
    assert abs(slope) < 1e-6
    wt = np.geomspace(10 * case.wgc, 1e4 * case.wgc, 400)                             # 4
    H = d.loop.response(wt)
    assert np.max(20 * np.log10(np.abs(H / (1 + H)))) <= -5.0 + 0.02
    ws = np.geomspace(case.wgc * 1e-4, case.wgc / 10, 400)                            # 5
    H = d.loop.response(ws)
    assert np.max(20 * np.log10(np.abs(1 / (1 + H)))) <= -10.0 + 0.02
    assert fo.matignon.loop_stable(d.loop).stable
    assert 0 < d.lam < 1 and 0 < d.mu < 1 and min(d.Kp, d.Ki, d.Kd) >= 0


@pytest.mark.parametrize("delay", [0.0, 1.0])
def test_fo_pi_with_lambda_one_is_pi(delay):
    # FOMCON's open issue: an FO-PI with lambda = 1 must give the PI's response
    G = 5 / (1.5 * S + 1)
    base = fo.fractional.exact_loop(G, delay=delay)
    t = np.arange(0, 301) * 0.05
    ref = fo.simulate.closed_loop_step((0.2 + 0.1 / S) * G, delay=delay, t_final=15.0,
                                       dt=0.001).y[::50]
    for lam in (1.0, 1.0 - 1e-7):
        y = fo.timeresponse.fractional_step(base * fo.FopidFactor(0.2, 0.1, lam, 0.0, 0.5), t=t).y
        assert np.max(np.abs(y - ref)) < 1e-6


def test_pid_tuning():
    case = cases.foptd_case("exact")
    d = pid_tuning(fo.foptd(), wgc=case.wgc, pm_deg=case.pm_deg)
    assert abs(d.loop.log_derivative(case.wgc)[0].imag) < 1e-9
    assert abs(d.loop.magnitude(case.wgc)[0] - 1) < 1e-9
    dc = cases.dc_motor_case("cascade_exact")
    with pytest.raises(ValueError, match="flat phase"):
        pid_tuning(fo.dc_motor(), wgc=dc.wgc, pm_deg=dc.pm_deg)
    p = pid_tuning(fo.dc_motor(), wgc=dc.wgc, pm_deg=dc.pm_deg, flat=False)
    assert p.Kd == 0 and abs(180 + p.loop.phase_deg(dc.wgc)[0] - dc.pm_deg) < 1e-9


def test_realised_controller_close_to_exact():
    d = monje_tuning(fo.foptd(), wgc=0.5, pm_deg=60.0, A_db=-5.0, B_db=-10.0)
    C = fopid_controller(d, method="oustaloup", order=4, band=(5e-4, 500.0))
    w = np.geomspace(0.05, 5.0, 21)
    ratio = np.asarray(C(1j * w)).reshape(-1) / d.controller.at(1j * w)
    assert np.max(np.abs(np.degrees(np.angle(ratio)))) < 1.0  # Oustaloup N = 4 ripple: 0.6 deg
    assert np.max(np.abs(20 * np.log10(np.abs(ratio)))) < 0.1


def test_bad_input():
    with pytest.raises(ValueError, match="lam"):
        fo.FopidFactor(1.0, 1.0, 1.2, 0.0, 0.5)
    with pytest.raises(ValueError, match="pm_deg"):
        monje_tuning(fo.foptd(), wgc=0.5, pm_deg=190.0)
    with pytest.raises(TypeError, match="plant"):
        monje_tuning("G", wgc=0.5, pm_deg=60.0)


def _foptd_raw(s):
    return 5 * np.exp(-s) / (1.5 * s + 1)


def _dc_motor_raw(s):
    return 0.01 / ((0.01 * s + 0.1) * (0.5 * s + 1.0) + 0.01**2)


@pytest.mark.parametrize("name", ["foptd", "dc"])
def test_monje_conditions_from_the_raw_formula(name):
    # conditions 1-5 recomputed outside the library: C(s) = Kp + Ki s^-lam + Kd s^mu and the
    # plant written out, |T| and |S| on 20,001 frequencies (they resolve the dead time's ripple)
    if name == "foptd":
        plant, case, G = fo.foptd(), cases.foptd_case("exact"), _foptd_raw
    else:
        plant, case, G = fo.dc_motor(), cases.dc_motor_case("cascade_exact"), _dc_motor_raw
    wgc, pm = case.wgc, case.pm_deg
    d = monje_tuning(plant, wgc=wgc, pm_deg=pm, A_db=-5.0, B_db=-10.0)

    def L(w):
        s = 1j * w
        return (d.Kp + d.Ki * s ** (-d.lam) + d.Kd * s**d.mu) * G(s)

    Lc = L(wgc)
    assert abs(abs(Lc) - 1) < 1e-9
    assert abs(180 + np.degrees(np.angle(Lc)) - pm) < 1e-7
    h = 1e-5
    assert abs(np.angle(L(wgc * (1 + h)) / L(wgc * (1 - h))) / (2 * h)) < 1e-6
    w = np.geomspace(10 * wgc, 1e5 * wgc, 20001)
    t_max = np.max(20 * np.log10(np.abs(L(w) / (1 + L(w)))))
    assert t_max <= -5.0
    assert abs(t_max - d.t_max_db) < 0.02   # the library's grid resolves the ripple's peak
    w = np.geomspace(1e-5 * wgc, wgc / 10, 20001)
    assert np.max(20 * np.log10(np.abs(1 / (1 + L(w))))) <= -10.0
    # lambda (dead time) or mu (DC motor) wants to reach 1: the design sits at the search
    # bound, and says so
    assert d.at_bound
    assert (d.lam if name == "foptd" else d.mu) == pytest.approx(0.99, abs=1e-4)


def _census(plant_response, wgc, pm_deg, grid, A_db, B_db):
    """The mesh census of monje_tuning, written out from the plant's formula: for each
    (lam, mu) the 3x3 solve of conditions 1-3, then |T| and |S| on Monje's bands."""
    s = 1j * wgc
    G = plant_response(s)
    target = np.exp(1j * (np.radians(pm_deg) - np.pi)) / G
    h = 1e-6  # the plant's phase slope by a central difference in ln w
    sigma = (np.angle(plant_response(s * np.exp(h))) - np.angle(plant_response(s * np.exp(-h)))) \
        / (2 * h)
    w_hi = 1j * np.geomspace(10 * wgc, 1e4 * wgc, 1500)
    w_lo = 1j * np.geomspace(wgc / 1e4, wgc / 10, 300)
    counts = [0, 0, 0, 0]
    for lam in np.linspace(0.02, 0.98, grid):
        for mu in np.linspace(0.02, 0.98, grid):
            a, b = s ** -lam, s ** mu
            M = [[a.imag, b.imag], [(-lam * a / target).imag, (mu * b / target).imag]]
            ki, kd = np.linalg.solve(M, [target.imag, -sigma])
            kp = target.real - ki * a.real - kd * b.real
            if min(kp, ki, kd) < 0:
                continue

            def L(x, kp=kp, ki=ki, kd=kd, lam=lam, mu=mu):
                return (kp + ki * x ** -lam + kd * x ** mu) * plant_response(x)

            t4 = np.max(20 * np.log10(np.abs(L(w_hi) / (1 + L(w_hi))))) <= A_db + 0.01
            t5 = np.max(20 * np.log10(np.abs(1 / (1 + L(w_lo))))) <= B_db + 0.01
            counts = [counts[0] + 1, counts[1] + t4, counts[2] + t5, counts[3] + (t4 and t5)]
    return tuple(int(c) for c in counts)


@pytest.mark.parametrize("name", ["foptd", "dc"])
def test_the_mesh_census_counts_the_orders_that_meet_the_conditions(name):
    if name == "foptd":
        plant, case = fo.foptd(), cases.foptd_case("exact")

        def G(x):
            return 5.0 / (1.5 * x + 1.0) * np.exp(-x)
    else:
        plant, case = fo.dc_motor(), cases.dc_motor_case("cascade_exact")
        num, den = (np.asarray(c[0][0], float) for c in (plant.num, plant.den))

        def G(x):
            return np.polyval(num, x) / np.polyval(den, x)
    d = monje_tuning(plant, wgc=case.wgc, pm_deg=case.pm_deg, A_db=-5.0, B_db=-10.0, grid=15)
    assert d.mesh_size == 225 and d.objective == "noise"
    assert d.mesh_counts == _census(G, case.wgc, case.pm_deg, 15, -5.0, -10.0)
    assert d.feasible == d.mesh_counts[3]


def test_fixed_orders_tune_the_gains_there_and_say_whether_all_five_hold():
    case = cases.dc_motor_case("cascade_exact")
    d = monje_tuning(fo.dc_motor(), wgc=case.wgc, pm_deg=case.pm_deg, A_db=-5.0, B_db=-10.0,
                     orders=(0.7, 0.5))
    assert (d.lam, d.mu) == (0.7, 0.5) and d.met
    w = np.array([case.wgc])
    assert abs(d.loop.magnitude(w)[0] - 1) < 1e-9
    assert abs(180 + d.loop.phase_deg(w)[0] - case.pm_deg) < 1e-7
    assert abs(d.loop.log_derivative(w)[0].imag) < 1e-9
    with pytest.raises(ValueError, match=r"orders: conditions 1-3 at lam=0\.5, mu=0\.5 need "
                                         r"non-negative gains, got Kp=-10\.1"):
        monje_tuning(fo.dc_motor(), wgc=case.wgc, pm_deg=case.pm_deg, orders=(0.5, 0.5))
    with pytest.raises(ValueError, match=r"orders: mu must lie in \[0\.01, 0\.99\], got 1\.2"):
        monje_tuning(fo.dc_motor(), wgc=case.wgc, pm_deg=case.pm_deg, orders=(0.5, 1.2))
    with pytest.raises(ValueError, match="objective must be 'noise' or 'margin', got 'T'"):
        monje_tuning(fo.dc_motor(), wgc=case.wgc, pm_deg=case.pm_deg, objective="T")
