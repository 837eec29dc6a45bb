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
from fotools import cases
from fotools.fopid import FopidLoop, fopid_controller, monje_tuning, pid_tuning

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
    assert fo.loop_stable(d.loop).stable
    assert 0 < d.lam < 1 and 0 < d.mu < 1 and min(d.Kp, d.Ki, d.Kd) >= 0


@pytest.mark.parametrize("delay", [0.0, 1.0])
def test_fo_pi_with_lambda_one_is_pi(delay):
    # FOMCON's open issue: an FO-PI with lambda = 1 must give the PI's response
    G = 5 / (1.5 * S + 1)
    base = fo.exact_loop(G, delay=delay)
    t = np.arange(0, 301) * 0.05
    ref = fo.closed_loop_step((0.2 + 0.1 / S) * G, delay=delay, t_final=15.0, dt=0.001).y[::50]
    for lam in (1.0, 1.0 - 1e-7):
        y = fo.fractional_step(FopidLoop(base, 0.2, 0.1, lam, 0.0, 0.5), t=t).y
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
    ratio = np.asarray(C(1j * w)).reshape(-1) / d.loop.controller(1j * w)
    assert np.max(np.abs(np.degrees(np.angle(ratio)))) < 1.0  # Oustaloup N = 4 ripple: 0.6 deg
    assert np.max(np.abs(20 * np.log10(np.abs(ratio)))) < 0.1


def test_bad_input():
    with pytest.raises(ValueError, match="lam"):
        FopidLoop(fo.exact_loop(1 / S), 1.0, 1.0, 1.2, 0.0, 0.5)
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
