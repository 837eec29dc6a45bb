"""Regression tests for the reproducers of issue 15 (bad input, unbounded cost, silent errors).

Each case was a call that hung, leaked a library exception or returned a wrong value.
It must now give the right answer (checked against an independent value) or a
ValueError/TypeError whose message names the parameter. Timing is not asserted here
(speed targets live in bench/); a hang would show as a stuck test.
"""

from __future__ import annotations

import math
from fractions import Fraction

import control as ct
import numpy as np
import pytest

import fotools as fo

s = ct.tf("s")
P3 = 1 / (s * (s + 1) * (s + 2))


@pytest.mark.parametrize(("call", "exc", "match"), [
    # integer parameters refuse floats and huge values, before any work
    (lambda: fo.approximations.carlson_order(0.5, 1e300), TypeError, "n must be an integer"),
    (lambda: fo.approximations.carlson_order(0.5, 10**400), ValueError,
     r"n must be an integer in \[1, 100\]"),
    (lambda: fo.approximations.carlson_order(0.5, 2.0), TypeError, "n must be an integer"),
    (lambda: fo.approximations.carlson_order(0.5, True), TypeError, "n must be an integer"),
    # carlson refuses an order above 50 before it builds the polynomials
    (lambda: fo.carlson(Fraction(2, 3), 6), ValueError, "order 2730 .* CARLSON_MAX_ORDER"),
    (lambda: fo.carlson(0.5, 3, about=1e-30), ValueError, "about must keep"),
    (lambda: fo.carlson(0.5, 4, about=1e8), ValueError, "about must keep"),
    (lambda: fo.carlson(Fraction(1, 10**7), 1), ValueError, "denominator of q"),
    # bounded grids and delays
    (lambda: fo.gain_crossover(P3, points_per_decade=10**8), ValueError, "points_per_decade"),
    (lambda: fo.gain_crossover(P3, w_range=(1e-200, 1e200)), ValueError, "w_range"),
    (lambda: fo.marginal_gain(P3, delay=1e4), ValueError, "delay times the fastest pole"),
    (lambda: fo.marginal_gain(P3, delay=1e6), ValueError, "delay times the fastest pole"),
    (lambda: fo.marginal_gain(P3, delay=1e300), ValueError, "delay times the fastest pole"),
    (lambda: fo.marginal_gain(P3, delay=1e-300), ValueError, "delay times the fastest pole"),
    (lambda: fo.marginal_gain(P3, delay=1.0, pade_order=50), ValueError, "pade_order"),
    (lambda: fo.realise(fo.fractional.exact_loop(fo.FractionalFactor(1 / 3)), 4, band=(0.1, 10)),
     ValueError, "order 85"),
    # silently wrong results
    (lambda: fo.isodamping.step_metrics(_T, _Y, 1.0, y_left=np.nan), ValueError, "y_left"),
    (lambda: fo.isodamping.step_metrics(_T, np.where(_T > 0.5, np.nan, _Y), 1.0), ValueError,
     "y must be finite"),
    (lambda: fo.isodamping.step_metrics(_T, _Y[:-5], 1.0), ValueError,
     "y must have the length of t"),
    (lambda: fo.isodamping.step_metrics(_T[::-1], _Y, 1.0), ValueError,
     "t must be strictly increasing"),
    (lambda: fo.design.shaper_reachable(math.nan, 0.5, stages=1), ValueError, "base_slope"),
    (lambda: fo.design.shaper_reachable(-0.2, "0.5", stages=1), TypeError, "phase_change_rad"),
    (lambda: fo.q_from_alpha(1e17), ValueError, "alpha must lie in"),
    (lambda: fo.q_from_alpha(1e-17), ValueError, "alpha must lie in"),
    (lambda: fo.approximations.oustaloup(0.5, w_low=0.01, w_high=1e80, order=4), ValueError,
     "w_high"),
    (lambda: fo.phase_slope(ct.tf([1], [1, math.nan]), 1.0), ValueError, "finite coefficients"),
    (lambda: fo.gain_crossover(ct.tf([1], [1, math.nan, 1])), ValueError, "finite coeff"),
    (lambda: fo.marginal_gain(ct.tf([math.inf], [1, 1])), ValueError, "finite coeff"),
    # library exceptions that leaked
    (lambda: fo.alphasearch.characteristic_polynomial(1 / (s + 1), fo.pid(1, 1, 0), s=0), TypeError,
     "s must be a sympy.Symbol"),
    (lambda: fo.alphasearch.characteristic_polynomial(1 / (s + 1), fo.pid(1, 1, 0), K=1j),
     TypeError,
     "K must be a real number"),
    (lambda: fo.flat_phase(fo.dc_motor(), fo.paper.cases.dc_motor_controller(), wgc=1e-300),
     ValueError, "wgc"),
    (lambda: fo.alpha_from_q(10**400), ValueError, "q must be finite"),
    (lambda: fo.q_from_alpha(10**400), ValueError, "alpha must be finite"),
    (lambda: fo.pid(10**400, 1, 0), ValueError, "must be finite"),
])
def test_refused_with_a_message_naming_the_parameter(call, exc, match):
    with pytest.raises(exc, match=match):
        call()


_T = np.linspace(0.0, 10.0, 1001)
_Y = 1 - np.exp(-_T) * np.cos(2 * _T)


def test_step_metrics_still_right_on_good_input():
    # 1 - exp(-t) cos 2t: peak where tan 2t = -1/2, i.e. t = (pi - atan(1/2))/2 = 1.3390
    m = fo.isodamping.step_metrics(_T, _Y, 1.0)
    tp = (math.pi - math.atan(0.5)) / 2
    assert m.peak_time == pytest.approx(tp, abs=0.01)
    assert m.overshoot_pct == pytest.approx(100 * math.exp(-tp) * -math.cos(2 * tp), abs=0.05)
    # with explicit left limits equal to y the result is the same
    assert fo.isodamping.step_metrics(_T, _Y, 1.0, y_left=_Y) == m


def test_shifted_peak_frequency_large_shift_is_finite():
    # eq. 13 sqrt((alpha + a)(1 + alpha a)/alpha) ~ a for a >> 1; it overflowed to inf
    alpha = fo.alpha_from_q(0.5)
    for a in (1e3, 1e160, 1e300):
        w = fo.shapers.shifted_peak_frequency(0.5, a)
        assert math.isfinite(w)
        assert w == pytest.approx(math.sqrt(alpha + a) * math.sqrt(1 / alpha + a), rel=1e-15)
        assert w / a == pytest.approx(1.0, rel=1e-2 if a == 1e3 else 1e-12)


def test_fraction_and_numpy_inputs_accepted():
    # Fractions and numpy scalars are real numbers; numpy integers are integers
    assert fo.approximations.carlson_order(Fraction(1, 2), np.int64(3)) == 13
    assert fo.q_from_alpha(Fraction(1, 2)) == pytest.approx(1 / 3)
    assert fo.q_from_alpha(np.float32(0.5)) == pytest.approx(1 / 3)
    assert fo.alpha_from_q(np.array(0.5)) == pytest.approx(1 / 3)


def test_realise_within_its_limit_matches_carlson():
    # order 21 for s^(1/3) at n = 3 (the largest for p = 3): the realised cascade equals
    # carlson(1/3, 3), built independently in exact integer arithmetic, and its phase at the
    # centre is 30 deg by symmetry; the cached roots give the same system twice
    loop = fo.fractional.exact_loop(fo.FractionalFactor(Fraction(1, 3)))
    r = fo.realise(loop, 3, band=(0.1, 10.0))
    assert r.factor_orders == (21,)
    w = np.logspace(-1, 1, 21)
    H = ct.frequency_response(r.system, w).complex.ravel()
    ref = fo.carlson(Fraction(1, 3), 3)(1j * w)
    np.testing.assert_allclose(H, ref, rtol=1e-6)
    assert math.degrees(np.angle(H[10])) == pytest.approx(30.0, abs=1e-6)
    assert fo.realise(loop, 3, band=(0.1, 10.0)).max_phase_error_deg == r.max_phase_error_deg


# -- widgets -------------------------------------------------------------------------------


def _loop_explorer():
    from fotools.widgets import LoopExplorer

    return LoopExplorer(fo.dc_motor(), fo.pid(1.64, 2.64, 0.0), [(0.33, 0.0)], K=300.0)


def _shaper_explorer():
    from fotools.widgets import ShaperExplorer

    return ShaperExplorer()


# regression: clamp compared with < and >, which NaN never satisfies: K = nan was kept
@pytest.mark.parametrize(("make", "name", "value"), [
    *[(_shaper_explorer, name, value) for name in ("K", "a", "q")
      for value in (math.nan, math.inf, -math.inf)],
    *[(_loop_explorer, name, value) for name, value in (
        ("K", math.nan), ("K", math.inf), ("delay", -math.inf), ("delay", math.nan),
        ("delay", math.inf), ("delay", -1.0))],
], ids=lambda x: getattr(x, "__name__", repr(x)).lstrip("_"))
def test_explorers_refuse_bad_values_and_keep_theirs(make, name, value):
    w = make()
    before = getattr(w, name)
    with pytest.raises(ValueError, match=name):
        setattr(w, name, value)
    assert getattr(w, name) == before


def test_loop_explorer_refuses_nan_stage():
    w = _loop_explorer()
    with pytest.raises(ValueError, match="q1"):
        w.stages = [{**w.stages[0], "q": math.nan}]


def test_clamping_message_is_rounded_and_clears_when_valid_again():
    from fotools.widgets import ShaperExplorer

    w = ShaperExplorer()
    w.q = 0.00007438158792232628
    assert w.message == "|q| = 7.43816e-05 is below 0.01; clamped to 0.01"
    w.q = 0.4
    assert w.message == ""
    w.K = 1e6
    assert w.message.startswith("K = 1e+06 is above")
    w.a = 1.0  # a valid value of another parameter leaves K's message alone
    assert w.message.startswith("K = ")
    w.K = 2.0
    assert w.message == ""


def test_js_messages_round_and_clear_under_node(node):
    from conftest import run_node_tests

    run_node_tests(node, "messages.test.mjs")


# -- exercise checkers ---------------------------------------------------------------------


def _round_sig(x, digits=4):
    """x rounded to ``digits`` significant figures, elementwise (0 stays 0)."""
    x = np.asarray(x, dtype=float)
    safe = np.where(x == 0, 1.0, np.abs(x))
    scale = 10.0 ** (digits - 1 - np.floor(np.log10(safe)))
    return np.where(x == 0, 0.0, np.round(x * scale) / scale)


def _numeric_labels():
    from fotools.paper import exercises

    return [lb for lb in exercises.labels()
            if exercises.exercise(lb).kind in ("number", "array", "tf")]


@pytest.mark.parametrize("label", _numeric_labels())
def test_worked_answer_rounded_to_4_significant_figures_passes(label):
    # regression: ex-single-stage-2 refused 0.7854 for pi/4 (tolerance 1e-6) and ex-dc-4
    # 10.49 for 10.4856 (1e-4): honest rounding to 4 significant figures must pass
    from fotools.paper import exercises

    ex = exercises.exercise(label)
    ref = ex.solution()
    if ex.kind == "tf":
        answer = ct.tf(_round_sig(ref.num[0][0]), _round_sig(ref.den[0][0]))
    elif ex.kind == "number":
        answer = float(_round_sig(float(ref))) if math.isfinite(float(ref)) else float(ref)
    else:
        ref = np.asarray(ref)
        answer = _round_sig(ref.real) + (1j * _round_sig(ref.imag) if np.iscomplexobj(ref) else 0)
    result = exercises.check(label, answer)
    assert result.passed, result.message


@pytest.mark.parametrize("expr", ["((p + 1)**n - 1)*p**-1.0", "((1.0*p + 1)**n - 1)/p",
                                  "0.5*(2*(p + 1)**n - 2)/p"])
def test_sympy_answer_written_with_exact_decimals_passes(expr):
    # regression: ((1.0*p + 1)**n - 1)/p for ex-carlson-3 was rejected with a generic message
    import sympy as sp

    from fotools.paper import exercises

    n, p = sp.symbols("n p")
    answer = sp.sympify(expr, locals={"n": n, "p": p})
    assert answer.atoms(sp.Float)
    assert exercises.check("ex-carlson-3", answer).passed


def test_sympy_answer_with_rounded_decimals_is_told_so():
    import sympy as sp

    from fotools.paper import exercises

    n, p = sp.symbols("n p")
    result = exercises.check("ex-carlson-3", ((p + 1) ** n - 1) * sp.Float(0.3333) * 3 / p)
    assert not result.passed and "rounding of its decimal numbers" in result.message
    wrong = exercises.check("ex-carlson-3", ((p + 1) ** n - 1) * sp.Float(0.5) / p)
    assert not wrong.passed and "rounding" not in wrong.message


@pytest.mark.parametrize("label", ["ex-dc-4", "ex-single-stage-1", "ex-carlson-1"])
def test_huge_integer_answer_gets_a_message_not_overflow(label):
    from fotools.paper import exercises

    result = exercises.check(label, 10**400)
    assert not result.passed and "too large for floating point" in result.message


# == second round (issue 29): results that were finite and wrong, flags, shapes ==============


def _matsuda_by_linear_solve(q, lo, hi, N, dps=80):
    """Matsuda's interpolant, independently: the (N, N) rational function through s^q at the
    2N + 1 geometric points, from the linear conditions P(x_i) = x_i^q Q(x_i) (Q monic),
    solved in ``dps``-digit arithmetic. Returns the numerator and denominator roots."""
    import mpmath

    with mpmath.workdps(dps):
        wc = mpmath.sqrt(mpmath.mpf(lo) * hi)
        x = [mpmath.mpf(v) for v in np.geomspace(lo, hi, 2 * N + 1)]
        rows, rhs = [], []
        for xi in x:  # unknowns p_0..p_N, q_0..q_{N-1} (ascending, in s/wc); q_N = 1
            u, f = xi / wc, (xi / wc) ** mpmath.mpf(q)
            rows.append([u**k for k in range(N + 1)] + [-f * u**k for k in range(N)])
            rhs.append(f * u**N)
        c = mpmath.lu_solve(mpmath.matrix(rows), mpmath.matrix(rhs))
        num = [c[k] for k in range(N, -1, -1)]
        den = [mpmath.mpf(1)] + [c[N + 1 + k] for k in range(N - 1, -1, -1)]
        z = [complex(r) * float(wc) for r in mpmath.polyroots(num, maxsteps=400, extraprec=400)]
        p = [complex(r) * float(wc) for r in mpmath.polyroots(den, maxsteps=400, extraprec=400)]
    return np.sort_complex(np.array(z)), np.sort_complex(np.array(p))


@pytest.mark.parametrize(("q", "band", "order"), [
    (0.5, (0.1, 1.0), 12),       # the reproducer: three right-half-plane pairs, Re = +0.40
    (0.9, (1.0, 10**0.5), 12),   # half a decade
    (-0.66, (1e-2, 1e0), 9),
])
def test_matsuda_high_order_on_a_narrow_band_is_stable_and_is_the_interpolant(q, band, order):
    h = fo.approximation_zpk(q, method="matsuda", band=band, order=order)
    assert np.all(h.poles.real < 0) and np.all(h.zeros.real < 0)
    # the same roots as an independent 80-digit linear solve of the interpolation conditions
    z, p = _matsuda_by_linear_solve(q, *band, order)
    np.testing.assert_allclose(np.sort_complex(h.zeros), z, rtol=1e-9)
    np.testing.assert_allclose(np.sort_complex(h.poles), p, rtol=1e-9)


def test_matsuda_on_a_vanishing_band_is_the_pade_approximant():
    # 2N + 1 points coalescing at 1 rad/s: the interpolant tends to the Pade [N/N] of s^q at
    # s = 1, which is the CFE approximant (an independent construction, mpmath.pade)
    w = np.geomspace(0.1, 10.0, 9)
    m = fo.approximation_zpk(0.5, method="matsuda", band=(1.0, 1.0 + 1e-9), order=6)
    c = fo.approximation_zpk(0.5, method="cfe", band=(1.0, 1.0 + 1e-9), order=6)
    assert np.all(m.poles.real < 0) and np.all(m.zeros.real < 0)
    np.testing.assert_allclose(m.response(w), c.response(w), rtol=1e-6)


@pytest.mark.parametrize("sys", [
    ct.tf([1.0, 1.0], [1.0, 2.0], 0.1),
    ct.ss(ct.tf([1.0, 1.0], [1.0, 2.0], 0.1)),
], ids=["tf", "ss"])
def test_approximation_error_refuses_a_discrete_time_system(sys):
    # it evaluated H(z = j omega)
    with pytest.raises(ValueError, match="approximation must be a continuous-time system.*dt=0.1"):
        fo.approximation_error(0.5, sys, band=(0.1, 1.0))


def test_approximation_error_refuses_a_mimo_system():
    sys = ct.ss(-np.eye(2), np.eye(2), np.eye(2), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="approximation must be SISO, got 2 output"):
        fo.approximation_error(0.5, sys, band=(0.1, 1.0))


def test_approximation_error_of_61_roots_near_1e6_rad_s_is_finite():
    # the response was a product of the 61 zeros over a product of the 61 poles: inf/inf = NaN.
    # Reference: the phase as a sum of the factors' angles; one decade inside the band edge
    # Oustaloup's edge error is |q| arctan(1/10) rad (the _oustaloup module docstring)
    h = fo.approximation_zpk(0.5, method="oustaloup", band=(1e3, 1e9), order=30)
    e = fo.approximation_error(0.5, h, band=(1e4, 1e8), points=401)
    w = np.geomspace(1e4, 1e8, 401)
    phase = (np.sum(np.angle(1j * w[:, None] - h.zeros), axis=1)
             - np.sum(np.angle(1j * w[:, None] - h.poles), axis=1))
    assert e.phase_deg == pytest.approx(np.degrees(np.max(np.abs(phase - np.pi / 4))), abs=1e-9)
    assert e.phase_deg == pytest.approx(0.5 * math.degrees(math.atan(0.1)), abs=0.05)


def test_band_far_below_1_rad_s_keeps_its_centre():
    # sqrt(w_low w_high) underflowed to 0 below 1e-154: CFE returned zeros, poles and gain 0
    wc = 1e-295
    h = fo.approximation_zpk(0.5, method="cfe", band=(wc / 1e5, wc * 1e5), order=4)
    at_wc = h.gain * np.prod((wc - h.zeros) / (wc - h.poles))
    assert at_wc == pytest.approx(wc**0.5, rel=1e-12)  # Pade at the real point s = wc: exact
    # and the same filter as on (1e-5, 1e5), rescaled: H(wc s) = wc^q H_1(s)
    h1 = fo.approximation_zpk(0.5, method="cfe", band=(1e-5, 1e5), order=4)
    w = np.geomspace(1e-3, 1e3, 7)
    np.testing.assert_allclose(h.response(wc * w), wc**0.5 * h1.response(w), rtol=1e-12)


def test_carlson_refusals_name_order_and_band():
    # they named carlson_zpk's own parameters (n, about), which the caller never wrote
    with pytest.raises(ValueError, match=r"order = 3 .* degree 133, .* largest order for "
                                         r"q = 3/10 is 2"):
        fo.approximation_zpk(0.3, method="carlson", band=(0.1, 10.0), order=3)
    with pytest.raises(ValueError, match=r"band must have its centre .* got 1e-125 rad/s"):
        fo.approximation_zpk(0.5, method="carlson", band=(1e-130, 1e-120), order=1)


def test_approximate_refuses_a_system_python_control_cannot_evaluate():
    # the refined filter at q = 0.9 on 16 decades, as a state-space cascade, was 130 % off
    # its own factored form on the band; 8 decades are fine (1e-3 is the documented bound)
    with pytest.raises(ValueError, match=r"band = .*departs from its factored form"):
        fo.approximate(0.9, method="refined-oustaloup", band=(1e-8, 1e8), order=13)
    sys = fo.approximate(0.9, method="refined-oustaloup", band=(1e-4, 1e4), order=13)
    h = fo.approximation_zpk(0.9, method="refined-oustaloup", band=(1e-4, 1e4), order=13)
    w = np.geomspace(1e-4, 1e4, 17)
    np.testing.assert_allclose(np.asarray(sys(1j * w)).ravel(), h.response(w), rtol=1e-6)


@pytest.mark.parametrize(("coeffs", "roots"), [
    ([2.0, 3.0, 1.0], [-2.0, -1.0]),               # the reproducer: (s + 1)(s + 2)
    ([6.0, 11.0, 6.0, 1.0], [-3.0, -2.0, -1.0]),
    ([5.0, 2.0, 1.0], [-1 - 2j, -1 + 2j]),         # a complex pair, for comparison
    ([-2.0, 1.0, 1.0], [-2.0, 1.0]),               # one unstable real pole
])
def test_matignon_at_q_1_keeps_real_poles(coeffs, roots):
    # at q = 1 every real pole was dropped (|arg lambda| = pi is not < q pi); s = lambda there
    r = fo.matignon.matignon_stable(coeffs, 1.0)
    np.testing.assert_allclose(np.sort_complex(r.poles), np.sort_complex(roots), atol=1e-12)
    # the verdict is Hurwitz's, from Routh's count of the same polynomial
    assert r.stable == (fo.routh_array(coeffs[::-1]).sign_changes() == 0)


# loops for the argument principle against Routh: (numerator, denominator, K), biproper and
# strictly proper, stable and unstable open loops
_ROUTH_LOOPS = [
    ([1, 2], [1, 1], 1.0),             # the reproducer: "could not close the contour"
    ([1, -2], [1, 1], 1.0),            # 1 + L = (2s - 1)/(s + 1): one zero at 0.5
    ([2, 1], [1, 3, 2], 5.0),
    ([1, 0, 4], [1, 2, 3], 0.5),       # biproper, zeros on the axis
    ([-1, 3], [1, 1], 0.8),            # biproper, K L(inf) = -0.8
    ([-1, 3], [1, 1], 1.5),            # K L(inf) = -1.5: 1 + K L(inf) < 0
    ([1, -1, 2], [1, -1, 3], 2.0),     # biproper, unstable open loop
    ([1], [1, 3, 3, 1], 7.0),          # strictly proper: stable below K = 8
    ([1], [1, 3, 3, 1], 9.0),
    ([1], [1, -0.8], 0.5),             # its |KL| on the axis peaks at 0.62: the RHP pole
    ([1], [1, -0.8], 2.0),             # stabilised by feedback
    ([1, 1], [1, -1, -2, 0.5], 3.0),
    ([1, 2, 1], [1, -1, 2, 3, 1], 1.0),
]


@pytest.mark.parametrize(("num", "den", "K"), _ROUTH_LOOPS)
def test_loop_stable_agrees_with_routh_on_rational_loops(num, den, K):
    L = ct.tf(num, den)
    closed = np.polyadd(den, K * np.asarray(num, dtype=float))  # den + K num
    want = fo.routh_array(closed.tolist()).sign_changes()
    assert want == int(np.sum(np.roots(closed).real > 0))  # Routh, checked by the roots
    r = fo.matignon.loop_stable(L, K=K)
    assert r.rhp_poles == want and r.stable == (want == 0)
    assert r.open_loop_rhp_poles == int(np.sum(np.roots(den).real > 0))


def test_loop_stable_refuses_an_improper_closed_loop():
    # 1 + K L(inf) = 0: den + K num drops a degree, a closed-loop pole at infinity
    with pytest.raises(ValueError, match=r"1 \+ K L\(inf\) = 0"):
        fo.matignon.loop_stable(ct.tf([-1, -2], [1, 1]))


@pytest.mark.parametrize(("call", "name"), [
    (lambda: fo.pid_tuning(fo.foptd(), wgc=0.5, pm_deg=60.0, flat="False"), "flat"),
    (lambda: fo.alphasearch.shaped_loop(P3, ct.tf(1, 1), 0.5, include_inverse_alpha=None),
     "include_inverse_alpha"),
    (lambda: fo.alpha_search(P3, ct.tf(1, 1), [0.5], include_inverse_alpha=None),
     "include_inverse_alpha"),
    (lambda: fo.alphasearch.characteristic_polynomial(P3, ct.tf(1, 1), include_inverse_alpha=1),
     "include_inverse_alpha"),
    (lambda: fo.flat_phase(fo.dc_motor(), fo.paper.cases.dc_motor_controller(), wgc=0.265,
                           pm_deg=60.0, spread="no"), "spread"),
    (lambda: fo.paper.ledger.ledger(approximations=0), "approximations"),
    (lambda: fo.simulate.closed_loop_step(P3, t_final=1.0, warn="yes"), "warn"),
])
def test_flags_refuse_anything_but_a_bool(call, name):
    # "False" and None were read by truthiness: flat="False" gave the flat design
    with pytest.raises(TypeError, match=rf"^{name} must be True or False, got "):
        call()


def test_include_inverse_alpha_numpy_bool_is_a_bool():
    # None silently meant False (K_m 12.6 instead of 6.3); a numpy bool is a bool. The 1/alpha
    # factor only rescales the gain: K_m with it is alpha times K_m without (eq. 16)
    G, C, a = 1 / ((s + 1) * (s + 2)), 1 / s, 0.5
    with_it = fo.alpha_search(G, C, [a], include_inverse_alpha=np.True_).K_m[0]
    without = fo.alpha_search(G, C, [a], include_inverse_alpha=np.False_).K_m[0]
    assert with_it == fo.alpha_search(G, C, [a]).K_m[0]
    assert with_it == pytest.approx(a * without, rel=1e-9)
    assert with_it == pytest.approx(6.3029, abs=1e-4)


@pytest.mark.parametrize(("call", "exc", "match"), [
    # a 2-D array was flattened into one polynomial
    (lambda: fo.routh_array(np.array([[1.0, 2.0], [3.0, 4.0]])), ValueError,
     r"coeffs must be a 1-D .* shape \(2, 2\)"),
    (lambda: fo.routh_array([[1.0, 2.0], [3.0, 4.0]]), ValueError, "coeffs must be a 1-D"),
    (lambda: fo.routh_array(np.array(3.0)), ValueError, r"coeffs must be a 1-D .* shape \(\)"),
    # s = nan was accepted as the variable
    (lambda: fo.routh_array([1, 2, 3], s=math.nan), TypeError, "s must be a sympy.Symbol"),
    (lambda: fo.routh_conditions([1, 2, 3], __import__("sympy").Symbol("K"), s=math.nan),
     TypeError, "s must be a sympy.Symbol"),
])
def test_routh_refuses_a_2d_array_and_a_nan_variable(call, exc, match):
    with pytest.raises(exc, match=match):
        call()


@pytest.mark.parametrize("C", [ct.tf([2.0, 1.0], [1.0, 0.0]),
                               ct.ss(ct.tf([2.0, 1.0], [1.0, 0.0])), 2.5, np.float64(2.5)],
                         ids=["tf", "ss", "float", "numpy"])
def test_dead_time_plant_times_a_controller_is_a_dead_time_plant(C):
    # C * foptd() said "can't multiply sequence by non-int"; the product is C K e^{-Ls}/(Ts + 1)
    P = fo.foptd()
    w = np.geomspace(0.01, 10.0, 13)
    Cjw = np.asarray(C(1j * w)).ravel() if not np.isscalar(C) else C
    exact = Cjw * 5.0 * np.exp(-1j * w) / (1.5j * w + 1.0)   # eq. 22 times C, by hand
    for L in (C * P, P * C):
        assert isinstance(L, fo.DeadTimePlant) and L.delay == 1.0
        got = np.asarray(L.rational(1j * w)).ravel() * np.exp(-1j * w * L.delay)
        np.testing.assert_allclose(got, exact, rtol=1e-12)


@pytest.mark.parametrize(("other", "exc", "match"), [
    ("2", TypeError, "'str' and 'DeadTimePlant'"),
    (1j, TypeError, "'complex' and 'DeadTimePlant'"),
    (True, TypeError, "'bool' and 'DeadTimePlant'"),
    (fo.foptd(), TypeError, "'DeadTimePlant' and 'DeadTimePlant'.*P1.delay \\+ P2.delay"),
    (ct.tf([1.0], [1.0, 1.0], 0.1), ValueError, "continuous-time"),
    (ct.ss(-np.eye(2), np.eye(2), np.eye(2), np.zeros((2, 2))), ValueError, "SISO"),
])
def test_dead_time_plant_times_anything_else_names_both_types(other, exc, match):
    with pytest.raises(exc, match=match):
        other * fo.foptd()


def test_a_plant_with_dead_time_is_accepted_by_every_function_that_takes_a_loop():
    # each against the same call given the rational part and the delay separately
    P = fo.foptd()
    G, T = P.rational, P.delay
    C = fo.pid(0.364, 0.22, 0.149)
    a = fo.simulate.closed_loop_step(C * P, t_final=10.0, dt=0.01).y
    b = fo.simulate.closed_loop_step(C * G, delay=T, t_final=10.0, dt=0.01).y
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)
    assert fo.fractional.exact_loop(P).delay == T and fo.as_loop(P).delay == T
    t = [0.5, 2.0, 4.0]
    exact = fo.fractional.exact_loop(G, delay=T)
    np.testing.assert_allclose(fo.timeresponse.fractional_step(P, t=t, K=0.2).y,
                               fo.timeresponse.fractional_step(exact, t=t, K=0.2).y)
    assert fo.matignon.loop_stable(P, K=0.2) == fo.matignon.loop_stable(exact, K=0.2)
    assert fo.marginal_gain(P) == fo.marginal_gain(G, delay=T)
    assert fo.stable(P, K=0.2).stable and not fo.stable(P, K=2.0).stable
    np.testing.assert_allclose(fo.step(P, K=0.2, t=t).outputs,
                               fo.timeresponse.fractional_step(P, t=t, K=0.2).y, atol=1e-6)
    assert fo.measure(C * P).pm_deg == pytest.approx(fo.measure(
        fo.fractional.exact_loop(C * G, delay=T)).pm_deg, abs=1e-12)
    with pytest.raises(ValueError, match=r"L already carries its delay \(1 s\); got delay=1"):
        fo.marginal_gain(P, delay=1.0)


def test_a_delay_far_below_the_horizon_is_refused_by_name_not_run_out_of_memory():
    loop = fo.fractional.exact_loop(ct.tf([1.0], [1.0, 1.0, 0.0]), delay=1e-12)
    with pytest.raises(ValueError, match=r"loop\.delay must be at least t_final/10000 = 0\.003 "
                                         r"s .* got 1e-12 s"):
        fo.report.step_peak(loop, t_final=30.0)
    with pytest.raises(ValueError, match=r"loop\.delay must be at least"):
        fo.measure(loop * fo.FractionalFactor(0.1), t_final=30.0)


def test_no_docstring_holds_a_control_character():
    # a backslash in a non-raw docstring ("\approx" is BEL + "pprox") breaks the page's math
    import ast
    from pathlib import Path

    bad = []
    for path in sorted(Path(fo.__file__).parent.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef):
                doc = ast.get_docstring(node, clean=False) or ""
                if any(c in doc for c in "\a\b\f\v"):
                    bad.append(f"{path.name}:{getattr(node, 'name', 'module')}")
    assert not bad, bad


@pytest.mark.parametrize("bad", [object(), 10**400, [1.0, 10**400], True])
def test_zero_pole_factor_and_measure_name_their_parameter_for_unconvertible_input(bad):
    # an object, an int too large for a float, a bool: refused by name, not by numpy
    with pytest.raises((TypeError, ValueError), match="^zeros must be"):
        fo.ZpkFactor(bad, [-1.0], 1.0)
    with pytest.raises((TypeError, ValueError), match="^poles must be"):
        fo.ZpkFactor([], bad, 1.0)
    with pytest.raises((TypeError, ValueError), match="^gains must be"):
        fo.measure(ct.tf([1.0], [1.0, 1.0, 0.0]), gains=bad)


# -- issue 29, the leftovers: the two messages, and the independent fuzz's findings --------


def test_closed_loop_step_with_a_delay_far_below_the_time_step_and_no_dt_says_what_to_do():
    lag = 1 / (s + 1)
    with pytest.raises(ValueError, match=r"^delay = 1e-09 s is far below the time step "
                                         r"t_final = 10 s needs .* above the limit of 200000 "
                                         r"time steps\. Use fotools\.step\(loop, K=K, t=t\).*"
                                         r"delay=0.*at most 0\.0002 s$"):
        fo.simulate.closed_loop_step(lag, delay=1e-9, t_final=10.0)
    # the advice works: fo.step takes the delay in closed form (it used to pass the delay
    # line a dt 10^9 times the delay); 1/(s + 1) closes to 1/2 (1 - e^{-2t}), and a delay of
    # 1e-9 s moves it by at most 1e-9 * max|y'| = 1e-9
    t = np.linspace(0.0, 10.0, 101)
    res = fo.step(fo.Loop(lag, delay=1e-9), t=t)
    assert res.method != "march"
    np.testing.assert_allclose(res.outputs, 0.5 * (1.0 - np.exp(-2.0 * t)), atol=1e-8)


def test_fractional_step_names_t_the_limit_and_the_work_past_50000_series_pairs():
    loop = fo.Loop(1 / (s + 1), delay=0.1)
    t = np.arange(0.0, 19.0 + 1e-9, 0.01)            # 1,901 times, up to 190 terms each
    pairs = int(np.floor(t / 0.1 + 1e-12).sum())     # one inversion per (time, term)
    assert pairs > 50_000
    with pytest.raises(ValueError, match=rf"t needs {pairs:,} \(point, term\) pairs of the "
                                         r"delay series .* above the limit of 50,000"):
        fo.timeresponse.fractional_step(loop, t=t, method="talbot")
    # auto answers on the same grid, as the delay line does (second order in dt: 1e-5
    # at dt = 0.01 on this loop)
    auto = fo.timeresponse.fractional_step(loop, t=t)
    line = fo.simulate.closed_loop_step(1 / (s + 1), delay=0.1, t_final=19.0, dt=0.01)
    np.testing.assert_allclose(auto.y, line.y[:t.size], atol=1e-4)
    with pytest.raises(ValueError, match=r"^t must hold at most 50000 times .* got 50001"):
        fo.timeresponse.fractional_step(loop, t=np.linspace(0.0, 1.0, 50_001))


def test_the_factors_methods_name_their_own_parameter_and_keep_their_values():
    with pytest.raises(ValueError, match=r"^w must be > 0 rad/s, got -1"):
        fo.FractionalFactor(0.5).phase_rad(-1.0)
    with pytest.raises(TypeError, match=r"^s must be complex numbers"):
        fo.OffsetFactor(0.5, 1.0).at("1+1j")
    with pytest.raises(TypeError, match=r"^s must be complex numbers"):
        fo.FopidFactor(1.0, 0.5, 0.5, 0.2, 0.5).at(None)      # was NaN, silently
    with pytest.raises(TypeError, match=r"^approximant must be a function approximant\(q, c\)"):
        fo.Loop(factors=(fo.FractionalFactor(0.5),)).approximated([], centre=1.0)
    # the values are unchanged: Kp + Ki s^-lam + Kd s^mu at s = 2j, term by term
    f = fo.FopidFactor(1.0, 0.5, 0.5, 0.2, 0.5)
    assert complex(f.at(2j)) == pytest.approx(1.0 + 0.5 * (2j) ** -0.5 + 0.2 * (2j) ** 0.5)


def test_a_zero_loop_and_a_bad_name_are_refused_by_the_callers_name():
    zero = ct.tf([0.0], [1.0])
    with pytest.raises(ValueError, match=r"^loop must not be identically zero"):
        fo.measure(zero)
    with pytest.raises(ValueError, match=r"^parts\[1\] must not be identically zero"):
        fo.fractional.exact_loop(1 / (s + 1), zero)
    with pytest.raises(ValueError, match=r"^parts\[0\] must be a continuous-time system"):
        fo.fractional.exact_loop(ct.tf([1.0], [1.0, -0.5], 0.1))
    with pytest.raises(ValueError, match=r"^controller must not be identically zero"):
        fo.design.shaper_targets(fo.foptd(), zero, wgc=1.0)
    with pytest.raises(TypeError, match=r"^name must be a str, got 3"):
        fo.as_loop(1 / (s + 1), 3)


def test_the_exact_loop_metrics_of_a_loop_unstable_at_the_gains_are_nan_not_numbers():
    # the FOPTD plant alone, 5 e^{-s}/(1.5 s + 1), loses stability at K_m = 0.606 (the
    # exact-delay marginal gain): below the whole 0.8x-1.2x range around gain 1, and inside
    # the 0.5x-2x one; the exact spreads used to be numbers (2e6 %) with stable=True
    assert 0.5 < fo.marginal_gain(fo.foptd()).K_m < 0.8
    m = fo.paper.robustness.loop_metrics(fo.foptd(), gain=1.0)
    assert m.stable is False
    assert math.isnan(m.spread_paper_pct) and math.isnan(m.spread_wide_pct)


def test_gains_and_delays_that_leave_floating_point_are_refused_by_name():
    with pytest.raises(ValueError, match=r"^gains: the response at K = 1e\+300 leaves "
                                         r"floating point"):
        fo.step(1 / (s * (s + 1)), K=1e300, t=np.linspace(0.0, 10.0, 11))
    with pytest.raises(ValueError, match=r"^delay = 1e-300 s is beyond what a Pade "
                                         r"approximant of order 3"):
        fo.simulate.closed_loop_step_pade(1 / (s + 1), delay=1e-300, order=3, t_final=1.0)
    with pytest.raises(ValueError, match=r"^delay = 1e-300 s is beyond what a Pade"):
        fo.marginal_gain(1 / (s + 1), delay=1e-300, pade_order=3)
    with pytest.raises(ValueError, match=r"^delay/t_final gives 1e\+300"):
        fo.simulate.closed_loop_step(1 / (s + 1), delay=1.0, t_final=1e-300)
    with pytest.raises(ValueError, match=r"^t must hold finite times of at most 1e\+06 s"):
        fo.step(1 / (s * (s + 1)), t=np.linspace(0.0, 1e300, 11))


@pytest.mark.parametrize(("make", "trait"), [
    (lambda: fo.widgets.LoopExplorer(ct.tf([1], [1, 1]), ct.tf([1], [1, 0]),
                                     stages=[(0.5, 0.0)]), "realisation"),
    (lambda: fo.widgets.ShaperExplorer(), "form"),
    (lambda: fo.widgets.ShaperExplorer(), "param"),
])
def test_a_widgets_choice_refuses_an_array_or_an_unknown_string_by_name(make, trait):
    # traitlets' Enum tested `array in values`: numpy's "truth value is ambiguous"
    w = make()
    before = getattr(w, trait)
    with pytest.raises(TypeError, match=rf"^{trait} must be one of \["):
        setattr(w, trait, np.array([["exact", "offset"]]))
    with pytest.raises(ValueError, match=rf"^{trait} must be one of \[.*got 'nope'"):
        setattr(w, trait, "nope")
    assert getattr(w, trait) == before  # the widget is left as it was
