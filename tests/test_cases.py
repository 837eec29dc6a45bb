"""Tests for fotools.paper.cases: the two case studies, with their measured figures pinned.

The pinned numbers are MEASURED results (whatever they came out as), each with a tolerance
that covers the simulation step and root-finding noise, not the paper's hopes. Independent
checks (python-control margins, closed forms, a second realisation) come first.
"""


import control as ct
import numpy as np
import pytest

import fotools as fo
from fotools.paper import cases


def test_shapers_are_the_paper_objects():
    # eq. 20 is the first-order form of s^(1/3): alpha = 0.5 <-> q = 1/3 (eq. 7-8)
    w = np.logspace(-2, 2, 20)
    np.testing.assert_allclose(cases.g_ph1()(1j * w), fo.carlson_first_order(1 / 3)(1j * w))
    assert fo.q_from_alpha(0.5) == pytest.approx(1 / 3)
    # eq. 21 first-order: G_ph1 times the eq. 11 forms (s + 14.8)/(9 s + 53.2) and
    # (s + 257)/(199 s + 11543)
    L = cases.dc_motor_loop("cascade_first_order")
    ref = (cases.dc_motor_controller() * fo.dc_motor() * cases.g_ph1()
           * ct.tf([1, 14.8], [9, 53.2]) * ct.tf([1, 257], [199, 1 + 199 * 58]))
    np.testing.assert_allclose(L.response(w), ref(1j * w), rtol=1e-10)
    # eq. 24 read as 1/(s^0.66 + 1): exact response
    Lx = cases.foptd_loop("exact")
    Lp = cases.foptd_loop("pid")
    np.testing.assert_allclose(Lx.response(w), Lp.response(w) / ((1j * w) ** 0.66 + 1), rtol=1e-12)


def test_offset_shaped_loop_slope_against_finite_difference():
    L = cases.foptd_loop("exact")
    w, h = 0.7, 1e-6
    ph = L.phase_rad(w * np.exp([-h, h]))
    assert fo.phase_slope(L, w)[0] == pytest.approx((ph[1] - ph[0]) / (2 * h), abs=1e-6)


@pytest.mark.parametrize("variant", cases.FOPTD_VARIANTS)
def test_foptd_margins_against_python_control(variant):
    c = cases.foptd_case(variant)
    w = np.logspace(-1, 0.5, 3001)
    _, pm, _, _, wgc, _ = ct.stability_margins(c.loop.frd(w))
    assert c.wgc == pytest.approx(wgc, rel=1e-3)
    assert c.pm_deg == pytest.approx(pm, abs=0.05)


def test_dc_motor_pi_crossover_against_python_control():
    c = cases.dc_motor_case("pi")
    _, pm, _, _, wgc, _ = ct.stability_margins(cases.dc_motor_controller() * fo.dc_motor())
    assert c.wgc == pytest.approx(wgc, rel=1e-6) and c.pm_deg == pytest.approx(pm, abs=1e-3)


def test_foptd_nominal_overshoot_against_pade():
    # independent time response: Pade(10) of the delay, python-control's step_response, for the
    # first-order-shaped loop (no derivative kick, so Pade converges); measured 33.875 %
    c = cases.foptd_case("first_order")
    num, den = ct.pade(1.0, 10)
    T = ct.feedback(c.loop.rational * ct.tf(num, den), 1)
    t = np.linspace(0, 60, 6001)
    _, y = ct.step_response(T, t)
    assert c.spread_paper.overshoot_pct[10] == pytest.approx(100 * (y.max() - 1), abs=0.3)


# ---- measured results, DC motor (eq. 17-21, Fig. 1-2), K normalised to the PI crossover ----
DC = {  # variant: (K, PM deg, slope deg/decade, flat-band width decades at 5 deg, clipped)
    "pi": (1.0, 90.29, 0.49, 4.86, True),
    "gph1": (1.783, 110.66, 37.90, 0.270, False),
    "cascade_exact": (352.6, 117.64, -4.91, 4.48, True),
    "cascade_first_order": (288.1, 108.92, 33.89, 0.304, False),
}


@pytest.mark.parametrize("variant", cases.DC_MOTOR_VARIANTS)
def test_dc_motor_measured(variant):
    K, pm, slope, width, clipped = DC[variant]
    c = cases.dc_motor_case(variant)
    assert c.wgc == pytest.approx(0.2649, abs=1e-4)
    assert c.gain == pytest.approx(K, rel=1e-3)
    assert c.pm_deg == pytest.approx(pm, abs=0.02)
    assert c.slope_deg_per_decade == pytest.approx(slope, abs=0.02)
    assert c.flat.width_decades == pytest.approx(width, abs=0.005)
    assert c.flat.clipped == clipped
    # measured: every DC-motor loop is overdamped at every gain in 0.5x-2x: 0 % overshoot
    for sp in (c.spread_paper, c.spread_wide):
        assert sp.stable.all()
        np.testing.assert_allclose(sp.overshoot_pct, 0.0, atol=1e-6)
        assert sp.spread_pct < 1e-6


def test_dc_motor_as_printed_cascade_moves_crossover():
    # with K = 1 (as printed) the cascade attenuates the loop: crossover 4.16e-5 rad/s (exact)
    # and 8.17e-4 rad/s (first-order realisations), instead of 0.265 rad/s
    assert cases.dc_motor_case("cascade_exact", crossover=None).wgc == pytest.approx(4.158e-5,
                                                                                      rel=1e-3)
    assert cases.dc_motor_case("cascade_first_order", crossover=None).wgc == pytest.approx(
        8.168e-4, rel=1e-3)
    # the exact cascade's realisation (Carlson n = 2; 0.33 -> 1/3, -0.99 -> -1): 2.07 deg error
    c = cases.dc_motor_case("cascade_exact")
    assert c.model_order == 37 and c.model_error_deg == pytest.approx(2.07, abs=0.01)


# ---- measured results, dead-time plant (eq. 22-24, Fig. 3-4), nominal gain 1 ----
FOPTD = {  # variant: (wgc, PM, slope deg/dec, overshoot 0.8x, 1x, 1.2x (%), spread 0.8-1.2x)
    # PID alone: the peak is the left limit y(2-) just before the derivative jump at t = 2
    "pid": (1.0328, 54.44, -66.80, 15.02, 43.77, 72.53, 57.51),
    "first_order": (0.6976, 36.82, -87.72, 25.06, 33.88, 42.86, 17.80),
    "exact": (0.6620, 39.29, -66.92, 24.53, 31.34, 39.14, 14.61),
    "carlson1": (0.7304, 34.57, -110.18, 26.69, 36.84, 46.47, 19.78),
    "carlson2": (0.6641, 38.91, -67.62, 24.51, 31.34, 39.18, 14.68),
    "carlson3": (0.6640, 38.99, -67.55, 24.53, 31.34, 39.14, 14.61),
}


@pytest.mark.parametrize("variant", cases.FOPTD_VARIANTS)
def test_foptd_measured(variant):
    wgc, pm, slope, o_lo, o_nom, o_hi, spread = FOPTD[variant]
    c = cases.foptd_case(variant)
    assert c.wgc == pytest.approx(wgc, abs=2e-4)
    assert c.pm_deg == pytest.approx(pm, abs=0.02)
    assert c.slope_deg_per_decade == pytest.approx(slope, abs=0.02)
    # overshoot with the exact delay; tolerance 0.05 points covers the step size (dt = 1/30 s)
    o = c.spread_paper.overshoot_pct
    np.testing.assert_allclose(o[[0, 10, 20]], [o_lo, o_nom, o_hi], atol=0.05)
    assert c.spread_paper.spread_pct == pytest.approx(spread, abs=0.05)
    assert c.spread_paper.stable.all()


def test_foptd_shaper_does_not_flatten_phase_but_narrows_overshoot():
    pid, shaped = cases.foptd_case("pid"), cases.foptd_case("carlson3")
    # the phase slope at crossover is NOT reduced (about -67 deg/decade with and without)
    assert abs(shaped.slope_deg_per_decade) > 0.95 * abs(pid.slope_deg_per_decade)
    # but the overshoot spread over +-20 % falls from 57.5 to 14.6 points: reduced, not constant
    assert shaped.spread_paper.spread_pct < 0.3 * pid.spread_paper.spread_pct
    assert shaped.spread_paper.spread_pct > 10.0
    # wide range: PID alone loses stability above 1.74x; the shaped loop stays stable to 2x
    assert list(np.round(pid.spread_wide.gains[~pid.spread_wide.stable], 3)) == [1.741, 1.866, 2.0]
    assert shaped.spread_wide.stable.all()


def test_foptd_carlson_realisations_converge():
    errs = [cases.foptd_case(f"carlson{n}").model_error_deg for n in (1, 2, 3)]
    orders = [cases.foptd_case(f"carlson{n}").model_order for n in (1, 2, 3)]
    assert orders == [4, 12, 44]  # shaper orders 2, 10, 42 plus the PID*plant's 2
    # measured 29.8, 2.48, 0.63 deg over one decade either side of crossover; the floor is
    # the reading of 0.66 as 2/3
    np.testing.assert_allclose(errs, [29.84, 2.481, 0.631], atol=0.01)


def test_bad_variants():
    with pytest.raises(ValueError, match="variant"):
        cases.dc_motor_loop("pid")
    with pytest.raises(ValueError, match="variant"):
        cases.foptd_loop("carlson4")
    with pytest.raises(ValueError, match="crossover"):
        cases.dc_motor_case("pi", crossover=-1.0)


@pytest.mark.parametrize("variant", ["carlson2", "pid"])
def test_case_steps_reproduce_the_measurement(variant):
    c = cases.foptd_case(variant)
    sweep = c.steps()
    over = [fo.isodamping.step_metrics(sweep.t, y, 1.0,
                                       y_left=yl).overshoot_pct  # integrator: y -> 1
            for y, yl in zip(sweep.y, sweep.y_left, strict=True)]
    np.testing.assert_allclose(over, c.spread_paper.overshoot_pct, atol=1e-12)
    assert ct.ss(c.model).nstates == c.model_order


def test_pid_peak_is_the_left_limit_and_step_independent():
    # the PID loop's peak is y(2-), exact at any step: same overshoot at dt and dt/4
    c = cases.foptd_case("pid")
    a = fo.isodamping.overshoot_spread(c.model, [1.0], delay=1.0, t_final=10.0, dt=0.02)
    b = fo.isodamping.overshoot_spread(c.model, [1.0], delay=1.0, t_final=10.0, dt=0.005)
    assert a.overshoot_pct[0] == pytest.approx(b.overshoot_pct[0], abs=1e-9)
    assert a.peak_time[0] == pytest.approx(2.0)
