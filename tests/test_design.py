"""Tests of fotools.design: the flat-phase shaper designer and the single-stage algebra.

Every design is checked independently of the optimiser: the phase slope by a central
finite difference of the exact continuous phase, |L(j wgc)| and the phase margin from the
exact complex response (np.angle, not the designer's own phase), and the 2-degree flat
band by a brute-force scan of the exact phase.
"""

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fotools as fo

DC = (fo.dc_motor(), fo.paper.cases.dc_motor_controller())
FOPTD = (fo.foptd(), fo.paper.cases.foptd_controller())


def _independent(d):
    """(slope rad/neper by finite difference, |L|, PM deg from np.angle) at wgc."""
    h = 1e-5
    w = d.wgc * np.exp(np.array([-h, h]))
    ph = d.loop.phase_rad(w)
    slope = (ph[1] - ph[0]) / (2 * h)
    L = d.loop.response(d.wgc)[0]
    pm = 180.0 + math.degrees(np.angle(L))
    return slope, abs(L), pm


def _brute_flat_decades(d, tol_deg=2.0):
    w = d.wgc * np.logspace(-4, 4, 16001)
    dev = np.abs(d.loop.phase_deg(w) - d.loop.phase_deg(d.wgc)[0]) <= tol_deg
    c = 8000
    hi = c + np.argmin(dev[c:]) if not dev[c:].all() else len(w) - 1
    lo = c - np.argmin(dev[c::-1]) if not dev[c::-1].all() else 0
    return math.log10(w[hi - 1] / w[lo + 1]) if hi > lo + 1 else 0.0


# (plant, controller, wgc, pm_deg, stages): feasible targets on both case studies
FEASIBLE = [
    (DC, 0.265, 60.0, 1),
    (DC, 0.265, 60.0, 2),
    (DC, 1.0, 60.0, 2),
    (DC, 3.0, 60.0, 3),
    (DC, 0.265, 117.64, 2),  # the paper's eq. 21 cascade's margin at the PI crossover
    (FOPTD, 0.662, 39.285, 2),  # the paper's eq. 24 loop's crossover and margin
    (FOPTD, 0.662, 39.285, 3),
    (FOPTD, 0.4, 60.0, 3),
]


@pytest.mark.parametrize("case, wgc, pm, n", FEASIBLE)
def test_meets_targets_checked_independently(case, wgc, pm, n):
    with warnings.catch_warnings():
        warnings.simplefilter("error", fo.DesignWarning)
        d = fo.flat_phase(*case, wgc=wgc, pm_deg=pm, stages=n, spread=False)
    assert d.met, d.message
    slope, mag, pm_ind = _independent(d)
    assert abs(slope) < 1e-6  # rad/neper; finite-difference error ~ h^2 = 1e-10
    assert mag == pytest.approx(1.0, abs=1e-9)
    assert pm_ind == pytest.approx(pm, abs=1e-4)
    assert abs(d.residuals.pm_error_deg) < 1e-4 and abs(d.residuals.gain_error_db) < 1e-6
    assert len(d.stages) == n and all(abs(s.q) <= fo.design.Q_MAX for s in d.stages)
    # the reported flat band is fo.flat_band's; a brute-force scan agrees to its grid
    assert d.flat.width_decades == pytest.approx(_brute_flat_decades(d), abs=2e-3)
    # wgc is the only crossover, and the shaper's order stays below the relative degree
    assert np.allclose(d.crossovers, [wgc], rtol=1e-9)


@pytest.mark.parametrize("case, wgc, pm", [(DC, 1.0, 60.0), (FOPTD, 0.662, 39.285)])
def test_more_stages_never_narrower(case, wgc, pm):
    # the designer's 3-stage optimum contains the 2-stage one (a third stage can be idle),
    # so its flat band must not be much narrower (DE is stochastic-free with a fixed seed)
    w2 = fo.flat_phase(*case, wgc=wgc, pm_deg=pm, stages=2, spread=False).flat.width_decades
    w3 = fo.flat_phase(*case, wgc=wgc, pm_deg=pm, stages=3, spread=False).flat.width_decades
    assert w3 >= w2 - 0.05


def test_infeasible_single_stage_states_the_miss():
    # FOPTD + PID at 0.662 rad/s: slope -0.32 rad/neper needs a lead stage, PM 39.3 deg needs
    # a lag of 25 deg: sign mismatch, so no single stage exists (module docstring)
    t = fo.design.shaper_targets(*FOPTD, wgc=0.662, pm_deg=39.285)
    assert t.base_slope < 0 and t.phase_change_rad < 0
    assert not fo.design.shaper_reachable(t.base_slope, t.phase_change_rad, stages=1)[()]
    with pytest.warns(fo.DesignWarning, match="cannot reach"):
        d = fo.flat_phase(*FOPTD, wgc=0.662, pm_deg=39.285, stages=1, spread=False)
    assert not d.met
    slope, _, pm_ind = _independent(d)
    # the message gives the misses, and they are the true ones
    assert f"{d.slope_deg_per_decade:+.3g}" in d.message
    assert abs(slope) > 0.1
    assert d.slope_deg_per_decade == pytest.approx(slope * 180 / math.pi * math.log(10), rel=1e-6)
    assert d.pm_deg == pytest.approx(pm_ind, abs=1e-9)
    assert d.residuals.pm_error_deg == pytest.approx(pm_ind - 39.285, abs=1e-9)


def test_warn_false_keeps_the_verdict_and_issues_no_warning():
    with pytest.warns(fo.DesignWarning, match="cannot reach"):
        loud = fo.flat_phase(*FOPTD, wgc=0.662, pm_deg=39.285, stages=1, spread=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any warning fails
        quiet = fo.flat_phase(*FOPTD, wgc=0.662, pm_deg=39.285, stages=1, spread=False,
                              warn=False)
    assert (quiet.met, quiet.message, quiet.pm_deg) == (loud.met, loud.message, loud.pm_deg)
    assert not quiet.met and "cannot reach" in quiet.message
    with pytest.raises(TypeError, match="warn"):
        fo.flat_phase(*FOPTD, wgc=0.662, spread=False, warn="no")


def test_biproper_loop_without_roll_off_is_not_met():
    # FOPTD with the ideal-derivative PID is biproper: a net lead makes |L| grow without bound;
    # the single stage that flattens the phase there must lead, so the designer says so
    with pytest.warns(fo.DesignWarning):
        d = fo.flat_phase(*FOPTD, wgc=0.3, stages=1, spread=False)
    # the compromise keeps the roll-off (a lag stage) and reports the slope it cannot cancel
    assert not d.met and "phase slope" in d.message and d.stages[0].q < 0


@pytest.mark.parametrize("sigma, delta", [(-0.2, 0.5), (-0.3, 0.4), (0.1, -0.6), (-0.01, 1.2)])
def test_single_stage_closed_form(sigma, delta):
    # q atan(1/u) = delta and q u/(1+u^2) = -sigma, checked directly
    s = fo.design.single_stage_shaper(sigma, delta)
    assert s is not None
    assert s.q * math.atan(1 / s.a) == pytest.approx(delta, abs=1e-12)
    assert s.q * s.a / (1 + s.a**2) == pytest.approx(-sigma, abs=1e-12)


@pytest.mark.parametrize("sigma, delta", [(-0.2, 0.5), (0.1, -0.6), (-0.45, 0.9),
                                          (-1e-3, 1.2), (-1.192092896e-7, 1.199412265268296),
                                          (-1e-12, 1.0), (2e-9, -0.3)])
def test_single_stage_matches_mpmath_to_the_last_digits(sigma, delta):
    # independent reference: 2t/sin 2t = -delta/sigma bisected in 60-digit arithmetic, then
    # q = delta/t and u = cot t. The small-slope cases put t within 1e-7..1e-12 of pi/2,
    # where a corner taken as cot of a double t is off by ~1e-9 relative (the old bisection)
    import mpmath as mp

    with mp.workdps(60):
        ratio = -mp.mpf(delta) / mp.mpf(sigma)
        lo, hi = mp.mpf(0), mp.pi / 2
        for _ in range(400):
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if 2 * mid / mp.sin(2 * mid) < ratio else (lo, mid)
        t = (lo + hi) / 2
        q_ref, u_ref = float(mp.mpf(delta) / t), float(1 / mp.tan(t))
    s = fo.design.single_stage_shaper(sigma, delta)
    assert s.q == pytest.approx(q_ref, rel=1e-14, abs=0)
    assert s.a == pytest.approx(u_ref, rel=1e-13, abs=0)


@settings(max_examples=60, deadline=None)
@given(sigma=st.floats(-0.6, 0.6), delta=st.floats(-1.6, 1.6))
def test_reachable_one_stage_matches_closed_form(sigma, delta):
    # the support-function test and the closed form agree away from the boundary
    s = fo.design.single_stage_shaper(sigma, delta)
    bound = 0.5 * fo.design.Q_MAX * math.sin(2 * min(abs(delta) / fo.design.Q_MAX, math.pi / 2))
    near = abs(abs(sigma) - bound) < 1e-3 or abs(abs(delta) - fo.design.Q_MAX * math.pi / 2) < 1e-3
    if not near and abs(sigma) > 1e-3:
        assert fo.design.shaper_reachable(sigma, delta, stages=1)[()] == (s is not None)


@settings(max_examples=30, deadline=None)
@given(q=st.lists(st.floats(-0.98, 0.98), min_size=2, max_size=3),
       u=st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3))
def test_reachable_contains_every_actual_cascade(q, u):
    # any cascade's own (phase, slope) at wgc must be reported reachable
    n = len(q)
    a = 10.0 ** np.array(u[:n])
    phase = sum(qi * math.atan(1 / ai) for qi, ai in zip(q, a, strict=True))
    slope = sum(qi * ai / (1 + ai**2) for qi, ai in zip(q, a, strict=True))
    assert fo.design.shaper_reachable(-slope, phase, stages=n)[()]


def test_offset_form_meets_targets():
    d = fo.flat_phase(*DC, wgc=1.0, pm_deg=60.0, stages=1, form="offset", spread=False)
    assert d.met, d.message
    slope, mag, pm_ind = _independent(d)
    assert abs(slope) < 1e-6 and mag == pytest.approx(1.0, abs=1e-9)
    assert pm_ind == pytest.approx(60.0, abs=1e-4)


def test_realisation_and_spread():
    d = fo.flat_phase(*DC, wgc=0.265, pm_deg=60.0, stages=1, spread=True)
    # Oustaloup order 4 (9 states per stage) over 6 decades: error well under 1 degree
    assert d.shaper_order == 9 and d.realisation_error_deg < 1.0
    w = np.geomspace(d.wgc / 10, d.wgc * 10, 50)
    err = np.max(np.abs(np.degrees(np.angle(d.realised.response(w) / d.loop.response(w)))))
    assert err <= d.realisation_error_deg + 1e-9
    assert d.spread.stable.all() and d.spread.spread_pct < 2.0
    assert d.gain_band[0] < d.wgc < d.gain_band[1]


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(wgc=0.0), "wgc"),
        (dict(wgc=-1.0), "wgc"),
        (dict(wgc=1.0, stages=0), "stages"),
        (dict(wgc=1.0, stages=4), "stages"),
        (dict(wgc=1.0, pm_deg=0.0), "pm_deg"),
        (dict(wgc=1.0, pm_deg=180.0), "pm_deg"),
        (dict(wgc=1.0, form="cubic"), "form"),
        (dict(wgc=1.0, form=["shifted"]), "form must be one of"),  # unhashable: no TypeError
    ],
)
def test_bad_input(kwargs, name):
    with pytest.raises(ValueError, match=name):
        fo.flat_phase(*DC, spread=False, **kwargs)
