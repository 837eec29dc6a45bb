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
    (lambda: fo.carlson_order(0.5, 1e300), TypeError, "n must be an integer"),
    (lambda: fo.carlson_order(0.5, 10**400), ValueError, r"n must be an integer in \[1, 100\]"),
    (lambda: fo.carlson_order(0.5, 2.0), TypeError, "n must be an integer"),
    (lambda: fo.carlson_order(0.5, True), TypeError, "n must be an integer"),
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
    (lambda: fo.realise(fo.exact_loop(fo.FractionalFactor(1 / 3)), 4, band=(0.1, 10)),
     ValueError, "order 85"),
    # silently wrong results
    (lambda: fo.step_metrics(_T, _Y, 1.0, y_left=np.nan), ValueError, "y_left"),
    (lambda: fo.step_metrics(_T, np.where(_T > 0.5, np.nan, _Y), 1.0), ValueError,
     "y must be finite"),
    (lambda: fo.step_metrics(_T, _Y[:-5], 1.0), ValueError, "y must have the length of t"),
    (lambda: fo.step_metrics(_T[::-1], _Y, 1.0), ValueError, "t must be strictly increasing"),
    (lambda: fo.shaper_reachable(math.nan, 0.5, stages=1), ValueError, "base_slope"),
    (lambda: fo.shaper_reachable(-0.2, "0.5", stages=1), TypeError, "phase_change_rad"),
    (lambda: fo.q_from_alpha(1e17), ValueError, "alpha must lie in"),
    (lambda: fo.q_from_alpha(1e-17), ValueError, "alpha must lie in"),
    (lambda: fo.oustaloup(0.5, w_low=0.01, w_high=1e80, order=4), ValueError, "w_high"),
    (lambda: fo.phase_slope(ct.tf([1], [1, math.nan]), 1.0), ValueError, "finite coefficients"),
    (lambda: fo.gain_crossover(ct.tf([1], [1, math.nan, 1])), ValueError, "finite coeff"),
    (lambda: fo.marginal_gain(ct.tf([math.inf], [1, 1])), ValueError, "finite coeff"),
    # library exceptions that leaked
    (lambda: fo.characteristic_polynomial(1 / (s + 1), fo.pid(1, 1, 0), s=0), TypeError,
     "s must be a sympy.Symbol"),
    (lambda: fo.characteristic_polynomial(1 / (s + 1), fo.pid(1, 1, 0), K=1j), TypeError,
     "K must be a real number"),
    (lambda: fo.flat_phase(fo.dc_motor(), fo.cases.dc_motor_controller(), wgc=1e-300),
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
    m = fo.step_metrics(_T, _Y, 1.0)
    tp = (math.pi - math.atan(0.5)) / 2
    assert m.peak_time == pytest.approx(tp, abs=0.01)
    assert m.overshoot_pct == pytest.approx(100 * math.exp(-tp) * -math.cos(2 * tp), abs=0.05)
    # with explicit left limits equal to y the result is the same
    assert fo.step_metrics(_T, _Y, 1.0, y_left=_Y) == m


def test_shifted_peak_frequency_large_shift_is_finite():
    # eq. 13 sqrt((alpha + a)(1 + alpha a)/alpha) ~ a for a >> 1; it overflowed to inf
    alpha = fo.alpha_from_q(0.5)
    for a in (1e3, 1e160, 1e300):
        w = fo.shifted_peak_frequency(0.5, a)
        assert math.isfinite(w)
        assert w == pytest.approx(math.sqrt(alpha + a) * math.sqrt(1 / alpha + a), rel=1e-15)
        assert w / a == pytest.approx(1.0, rel=1e-2 if a == 1e3 else 1e-12)


def test_fraction_and_numpy_inputs_accepted():
    # Fractions and numpy scalars are real numbers; numpy integers are integers
    assert fo.carlson_order(Fraction(1, 2), np.int64(3)) == 13
    assert fo.q_from_alpha(Fraction(1, 2)) == pytest.approx(1 / 3)
    assert fo.q_from_alpha(np.float32(0.5)) == pytest.approx(1 / 3)
    assert fo.alpha_from_q(np.array(0.5)) == pytest.approx(1 / 3)


def test_realise_within_its_limit_matches_carlson():
    # order 21 for s^(1/3) at n = 3 (the largest for p = 3): the realised cascade equals
    # carlson(1/3, 3), built independently in exact integer arithmetic, and its phase at the
    # centre is 30 deg by symmetry; the cached roots give the same system twice
    loop = fo.exact_loop(fo.FractionalFactor(Fraction(1, 3)))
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
    from fotools import exercises

    return [lb for lb in exercises.labels()
            if exercises.exercise(lb).kind in ("number", "array", "tf")]


@pytest.mark.parametrize("label", _numeric_labels())
def test_worked_answer_rounded_to_4_significant_figures_passes(label):
    # regression: ex-single-stage-2 refused 0.7854 for pi/4 (tolerance 1e-6) and ex-dc-4
    # 10.49 for 10.4856 (1e-4): honest rounding to 4 significant figures must pass
    from fotools import exercises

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

    from fotools import exercises

    n, p = sp.symbols("n p")
    answer = sp.sympify(expr, locals={"n": n, "p": p})
    assert answer.atoms(sp.Float)
    assert exercises.check("ex-carlson-3", answer).passed


def test_sympy_answer_with_rounded_decimals_is_told_so():
    import sympy as sp

    from fotools import exercises

    n, p = sp.symbols("n p")
    result = exercises.check("ex-carlson-3", ((p + 1) ** n - 1) * sp.Float(0.3333) * 3 / p)
    assert not result.passed and "rounding of its decimal numbers" in result.message
    wrong = exercises.check("ex-carlson-3", ((p + 1) ** n - 1) * sp.Float(0.5) / p)
    assert not wrong.passed and "rounding" not in wrong.message


@pytest.mark.parametrize("label", ["ex-dc-4", "ex-single-stage-1", "ex-carlson-1"])
def test_huge_integer_answer_gets_a_message_not_overflow(label):
    from fotools import exercises

    result = exercises.check(label, 10**400)
    assert not result.passed and "too large for floating point" in result.message
