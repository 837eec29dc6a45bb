"""Property and fuzz suite: every public entry point, given bad values, answers or refuses.

For every callable in ``fotools.__all__`` (and the exercise checkers and the widget
setters) a known-good call is perturbed: one parameter is replaced by a value drawn from
a hypothesis strategy of bad inputs (NaN, +-inf, 0, negatives, huge and tiny numbers,
10**400, bools, strings, None, complex numbers, arrays of the wrong shape, Fractions).
Each call must, within a per-call time limit, either

* return a value whose numbers are finite (except for the functions that document
  inf/NaN results, listed in ``NONFINITE_OK``), or
* raise ``ValueError`` or ``TypeError`` whose message names the parameter.

The time limit (``LIMIT_S``, SIGALRM) is a hang detector, not a speed target. The
hypothesis profile is fixed and derandomized, so the suite is reproducible and bounded
(``MAX_EXAMPLES`` per entry point).
"""

from __future__ import annotations

import dataclasses
import inspect
import math
import signal
import warnings
from contextlib import contextmanager
from fractions import Fraction

import control as ct
import numpy as np
import pytest
import sympy as sp
import traitlets
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import fotools as fo

LIMIT_S = 20
MAX_EXAMPLES = 12

_S = ct.tf("s")
_L3 = 1 / (_S * (_S + 1) * (_S + 2))
_LAG = 1 / (_S + 1)
_CTRL = fo.pid(1.64, 2.64, 0.0)
_T = np.linspace(0.0, 10.0, 201)
_Y = 1 - np.exp(-_T) * np.cos(2 * _T)
_K, _X = sp.symbols("K x")
_FLOOP = fo.exact_loop(_LAG, fo.FractionalFactor(-0.5))  # 1/((s+1) s^0.5)
_PLANT2 = 1 / (_S * (_S + 1))

#: name -> (positional arguments, keyword arguments) of a call that succeeds.
CALLS = {
    "carlson": ((0.5, 2), {"about": 1.0, "max_denominator": 10}),
    "carlson_eq3": ((1, 2, 2), {}),
    "carlson_eq3_response": ((1, 2, 2, [1.0, 2.0]), {}),
    "carlson_order": ((0.5, 2), {"max_denominator": 10}),
    "carlson_polynomials": ((0.5, 2), {"max_denominator": 10}),
    "carlson_response": ((0.5, 2, [1.0, 2.0]), {"about": 1.0, "max_denominator": 10}),
    "order_fraction": ((0.5,), {"max_denominator": 10}),
    "bilinear_phase_peak": ((fo.carlson_first_order(0.5),), {}),
    "offset_a_for_peak": ((0.5, 2.0), {}),
    "offset_band": ((0.5, 1.0), {}),
    "offset_peak_frequency": ((0.5, 1.0), {}),
    "offset_peak_phase_deg": ((0.5, 1.0), {}),
    "offset_shaper": ((0.5, 1.0), {"K": 1.0}),
    "shifted_a_for_peak": ((0.5, 2.0), {}),
    "shifted_peak_frequency": ((0.5, 1.0), {}),
    "shifted_peak_phase_deg": ((0.5, 1.0), {}),
    "shifted_shaper": ((0.5, 1.0), {"K": 1.0}),
    "alpha_from_q": ((0.5,), {}),
    "carlson_first_order": ((0.5,), {}),
    "q_from_alpha": ((0.5,), {}),
    "valid_band": ((0.5,), {}),
    "ExactLoop": ((_LAG,), {"factors": (), "delay": 0.5}),
    "FractionalFactor": ((0.5,), {"a": 1.0, "K": 1.0}),
    "exact_frd": ((_LAG,), {"omega": [1.0, 2.0], "delay": 0.5}),
    "exact_loop": ((_LAG,), {"delay": 0.5}),
    "fractional_response": ((0.5, [1.0, 2.0]), {"a": 0.0, "K": 1.0}),
    "closed_loop_modes": ((_L3,), {"K": 1.0}),
    "pid": ((1.0, 1.0, 0.1), {"N": 10.0}),
    "dc_motor": ((), {"J": 0.01, "b": 0.1, "K": 0.01, "R": 1.0, "L": 0.5}),
    "foptd": ((), {"K": 5.0, "T": 1.5, "L": 1.0}),
    "closed_loop_step": ((_LAG,), {"K": 1.0, "delay": 0.5, "t_final": 2.0, "dt": 0.01}),
    "closed_loop_step_pade": ((_LAG,), {"K": 1.0, "delay": 0.5, "order": 3, "t_final": 2.0,
                                        "dt": 0.01}),
    "closed_loop_steps": ((_LAG, [1.0, 2.0]), {"delay": 0.5, "t_final": 2.0, "dt": 0.01}),
    "bode_ideal": ((1.5, 1.0), {}),
    "ideal_overshoot_pct": ((1.5,), {}),
    "ideal_peak": ((1.5,), {"wc": 1.0}),
    "ideal_phase_margin_deg": ((1.5,), {}),
    "ideal_step": ((1.5, [1.0, 2.0]), {"wc": 1.0, "method": "series"}),
    "flat_band": ((_L3, 0.5, 5.0), {"decades": 2.0, "points_per_decade": 50}),
    "gain_crossover": ((_L3,), {"w_range": (0.01, 100.0), "points_per_decade": 50}),
    "overshoot_spread": ((_LAG, [0.5, 1.0]), {"delay": 0.5, "t_final": 5.0, "dt": 0.05,
                                              "settle_tol": 0.02}),
    "phase_margin_deg": ((_L3, 0.5), {}),
    "phase_slope": ((_L3, [0.5, 1.0]), {}),
    "phase_slope_deg_per_decade": ((_L3, [0.5, 1.0]), {}),
    "realise": ((fo.exact_loop(fo.FractionalFactor(0.5)), 2), {"band": (0.1, 10.0)}),
    "step_metrics": ((_T, _Y, 1.0), {"settle_tol": 0.02, "y_left": _Y}),
    "routh_array": (([1.0, 2.0, 3.0, 4.0],), {}),
    "routh_conditions": ((sp.Poly(_X**3 + 2 * _X**2 + 3 * _X + _K, _X), _K), {"s": _X}),
    "gain_crossover_estimate": ((_L3, 1.0), {}),
    "marginal_gain": ((_L3,), {"delay": 0.5}),
    "stability_ratio": ((_L3, 2.0), {"delay": 0.5}),
    "alpha_search": ((fo.dc_motor(), _CTRL, [1.0, 2.0]), {"include_inverse_alpha": True}),
    "characteristic_polynomial": ((fo.dc_motor(), _CTRL), {"K": 2.0, "alpha": 3.0}),
    "paper_routh_rows": ((), {}),
    "shaped_loop": ((fo.dc_motor(), _CTRL, 2.0), {"include_inverse_alpha": True}),
    "oustaloup": ((0.5,), {"w_low": 0.01, "w_high": 100.0, "order": 2}),
    "oustaloup_zpk": ((0.5,), {"w_low": 0.01, "w_high": 100.0, "order": 2}),
    "flat_phase": ((fo.dc_motor(), fo.cases.dc_motor_controller()),
                   {"wgc": 0.265, "spread": False}),
    "shaper_reachable": ((-0.2, 0.5), {"stages": 1, "q_max": 0.99}),
    "shaper_targets": ((fo.dc_motor(), fo.cases.dc_motor_controller()), {"wgc": 0.265}),
    "single_stage_shaper": ((-0.2, 0.5), {"q_max": 0.99}),
    # ground truth and the alternatives (issue 18)
    "approximate": ((0.5,), {"method": "oustaloup", "band": (0.01, 100.0), "order": 2}),
    "approximation_zpk": ((0.5,), {"method": "oustaloup", "band": (0.01, 100.0), "order": 2}),
    "approximation_error": ((0.5, fo.approximate(0.5, method="oustaloup", band=(0.01, 100.0),
                                                  order=2)), {"band": (0.1, 10.0), "points": 101}),
    "FopidLoop": ((fo.exact_loop(_LAG), 1.0, 0.5, 0.5, 0.1, 0.5), {}),
    "as_loop": ((_LAG,), {}),
    "fopid_loop": ((_LAG, 1.0, 0.5, 0.5, 0.1, 0.5), {}),
    "fopid_controller": ((fo.monje_tuning(_PLANT2, wgc=1.0, pm_deg=60.0, A_db=-5.0, B_db=-10.0,
                                          grid=11),), {"order": 2, "band": (0.01, 100.0)}),
    "pid_tuning": ((_PLANT2,), {"wgc": 1.0, "pm_deg": 60.0}),
    "monje_tuning": ((_PLANT2,), {"wgc": 1.0, "pm_deg": 60.0, "A_db": -5.0, "B_db": -10.0,
                                  "grid": 11}),
    "fractional_step": ((_FLOOP,), {"K": 1.0, "t": [0.5, 1.0]}),
    "loop_at": ((_FLOOP, [1j, 2j]), {}),
    "loop_stable": ((_FLOOP,), {"K": 1.0}),
    "rhp_zero_count": ((_FLOOP,), {"K": 1.0}),
    "matignon_stable": (([1.0, 1.0], 0.5), {}),
    "realise_loop": ((_FLOOP,), {"method": "oustaloup", "order": 2, "wgc": 1.0}),
    "loop_metrics": ((_FLOOP,), {"gain": 1.0, "n_points": 200}),
    "robustness_note": (("eq24",), {}),
    "verdict_robustness": (("eq24",), {}),
}

#: Public names that are modules, constants, exceptions, warnings or result containers
#: (NamedTuples and dataclasses the functions above return), not entry points.
NOT_ENTRY_POINTS = {
    "DeadTimePlant",  # a NamedTuple (rational, delay) returned by foptd, which validates
    "cases", "design", "exercises", "ledger", "widgets", "CARLSON_MAX_ORDER",
    "OUSTALOUP_MAX_TF_ORDER", "UnstableLoopWarning", "UndecidableSignError", "DesignWarning",
    "CarlsonPolynomials", "Band", "PhasePeak", "ClosedLoopModes", "StepResult", "StepSweep",
    "FlatBand", "OvershootSpread", "Realisation", "StepMetrics", "RouthArray",
    "RouthConditions", "CrossoverEstimate", "MarginalGain", "AlphaSearch", "OustaloupZpk",
    "DesignResiduals", "FlatPhaseDesign", "OffsetStagesLoop", "ShaperStage", "ShaperTargets",
    "APPROXIMATION_METHODS", "ApproximationError", "ApproximationZpk", "FopidDesign",
    "FractionalStep", "Loop", "LoopStability", "MatignonResult", "RealisedMetrics", "Robustness",
}

#: Entry points whose documented results include inf or NaN (K_m = inf: stable for every
#: gain; NaN settling time or peak time; NaN rows for unstable gains; a growing unstable
#: response).
NONFINITE_OK = {
    "marginal_gain", "stability_ratio", "gain_crossover_estimate", "ideal_peak",
    "step_metrics", "overshoot_spread", "alpha_search", "closed_loop_step",
    "closed_loop_step_pade", "closed_loop_steps", "closed_loop_modes", "flat_phase",
    "flat_band", "offset_band", "valid_band", "realise", "shaper_targets",
    "loop_at",  # NaN at a pole or branch point of L (documented)
    "pid_tuning",  # t_max_db and s_max_db are NaN: pid_tuning does not evaluate them
}

#: Expensive entry points: fewer examples keep the suite within its time budget.
SLOW = {"flat_phase": 3, "shaper_targets": 4, "alpha_search": 4, "realise": 4,
        "overshoot_spread": 4, "marginal_gain": 6, "stability_ratio": 6, "ideal_overshoot_pct": 4,
        "ideal_peak": 4, "ideal_step": 6, "routh_conditions": 6, "characteristic_polynomial": 6,
        "monje_tuning": 4, "loop_metrics": 4, "fopid_controller": 6}

_BAD_FIXED = [math.nan, math.inf, -math.inf, 0, 0.0, -1, -1.0, -0.5, 1e300, -1e300, 1e-300,
              10**400, -(10**400), True, False, None, "1", "x", 1j, 1 + 2j, [], [1.0, 2.0, 3.0],
              [[1.0, 2.0], [3.0, 4.0]], np.array([[1.0, 2.0]]), np.array([]), np.array(np.nan),
              Fraction(1, 3), Fraction(10**30, 3), object(), (1.0,), {"a": 1}]

BAD = st.one_of(
    st.sampled_from(_BAD_FIXED),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**6), max_value=10**6),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=3),
)

PROFILE = settings(max_examples=MAX_EXAMPLES, derandomize=True, deadline=None, database=None,
                   suppress_health_check=list(HealthCheck))


class CallTimeout(Exception):
    """A call ran past LIMIT_S: a hang, which the suite reports as a bug."""


@contextmanager
def time_limit(seconds=LIMIT_S):
    def stop(signum, frame):
        raise CallTimeout(f"call still running after {seconds} s")

    old = signal.signal(signal.SIGALRM, stop)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def _numbers(x, depth=0):
    """Every float found in a result (arrays, tuples, dataclasses, transfer functions)."""
    if depth > 6 or x is None or isinstance(x, str | bool | sp.Basic | Fraction):
        return
    if isinstance(x, int | float | np.number):
        yield complex(x) if isinstance(x, complex | np.complexfloating) else float(x)
    elif isinstance(x, np.ndarray):
        if x.dtype.kind in "fc":
            yield from (complex(v) if x.dtype.kind == "c" else float(v) for v in x.ravel())
    elif isinstance(x, ct.TransferFunction):
        yield from _numbers(np.asarray(x.num[0][0], dtype=float), depth + 1)
        yield from _numbers(np.asarray(x.den[0][0], dtype=float), depth + 1)
    elif isinstance(x, ct.StateSpace):
        for m in (x.A, x.B, x.C, x.D):
            yield from _numbers(np.asarray(m, dtype=float), depth + 1)
    elif isinstance(x, tuple | list):
        for v in x:
            yield from _numbers(v, depth + 1)
    elif dataclasses.is_dataclass(x):
        for f in dataclasses.fields(x):
            yield from _numbers(getattr(x, f.name), depth + 1)
    elif isinstance(x, dict):
        for v in x.values():
            yield from _numbers(v, depth + 1)


def _finite(v) -> bool:
    return math.isfinite(v.real) and math.isfinite(v.imag) if isinstance(v, complex) \
        else math.isfinite(v)


def _substitute(name, which, value):
    args, kwargs = CALLS[name]
    args, kwargs = list(args), dict(kwargs)
    params = _params(name)
    pname = params[which]
    if which < len(args):
        args[which] = value
    else:
        kwargs[pname] = value
    return args, kwargs, pname


def _params(name):
    args, kwargs = CALLS[name]
    sig = inspect.signature(getattr(fo, name))
    positional = [p for p in sig.parameters.values()
                  if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD, p.VAR_POSITIONAL)]
    names = [positional[min(i, len(positional) - 1)].name for i in range(len(args))]
    return names + list(kwargs)


def _judge(name, pname, call):
    """Run one call under the time limit and apply the contract."""
    try:
        with time_limit(), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            out = call()
    except (ValueError, TypeError) as err:
        text = str(err)
        stem = pname.rstrip("s") if pname in ("parts", "gains") else pname
        assert stem in text or (pname == "parts" and "L" in text), (
            f"{name}({pname}=...): {type(err).__name__} does not name {pname!r}: {text}")
        return
    if name not in NONFINITE_OK:
        bad = [v for v in _numbers(out) if not _finite(v)]
        assert not bad, f"{name}({pname}=...) returned non-finite values {bad[:3]}"


def test_every_public_name_is_covered():
    missing = set(fo.__all__) - set(CALLS) - NOT_ENTRY_POINTS
    assert not missing, f"add these entry points to CALLS: {sorted(missing)}"


@pytest.mark.parametrize("name", sorted(CALLS))
def test_template_call_succeeds(name):
    args, kwargs = CALLS[name]
    with time_limit(), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = getattr(fo, name)(*args, **kwargs)
    if name not in NONFINITE_OK:
        assert all(_finite(v) for v in _numbers(out))


@pytest.mark.parametrize("name", sorted(CALLS))
def test_bad_values_answer_or_refuse_by_name(name):
    n_params = len(_params(name))
    if n_params == 0:
        pytest.skip(f"{name} has no parameter in its template")

    @settings(PROFILE, max_examples=SLOW.get(name, MAX_EXAMPLES))
    @given(which=st.integers(0, n_params - 1), value=BAD)
    def run(which, value):
        args, kwargs, pname = _substitute(name, which, value)
        _judge(name, pname, lambda: getattr(fo, name)(*args, **kwargs))

    run()


# -- exercise checkers ---------------------------------------------------------------------


def _labels():
    return list(fo.exercises.labels())


@pytest.mark.parametrize("label", _labels())
def test_exercise_checker_answers_every_bad_value(label):
    # the worked answer and the mistakes' answers are computed once and cached (some are
    # whole designs, ~10 s; tests/test_exercises.py has usually cached them already): warm
    # them up outside the hang detector, which is for the checks themselves
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fo.exercises.check(label, 12345.678)

    @settings(PROFILE, max_examples=6)
    @given(value=BAD)
    def run(value):
        if value is None:
            return  # None means "not answered yet": NotAnsweredError, by design
        with time_limit(), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            result = fo.exercises.check(label, value)
        # a verdict with a message, never an exception (a bad value may still happen to
        # be right: Fraction(1, 3) is within the tolerance of a spread near 0.3 points)
        assert isinstance(result, fo.exercises.CheckResult) and result.message

    run()


# -- widget setters ------------------------------------------------------------------------


def _widgets():
    from fotools.widgets import CarlsonExplorer, LoopExplorer, ShaperExplorer

    return {
        "ShaperExplorer": (ShaperExplorer, (), ("q", "a", "K")),
        "LoopExplorer": (lambda: LoopExplorer(fo.dc_motor(), _CTRL, [(0.33, 0.0)], K=300.0),
                         (), ("K", "delay")),
        "CarlsonExplorer": (CarlsonExplorer, (), ("q", "n")),
    }


@pytest.mark.parametrize("widget", ["ShaperExplorer", "LoopExplorer", "CarlsonExplorer"])
def test_widget_setters_clamp_or_refuse(widget):
    make, _, traits = _widgets()[widget]
    w = make()

    @settings(PROFILE, max_examples=15)
    @given(trait=st.sampled_from(traits), value=BAD)
    def run(trait, value):
        before = getattr(w, trait)
        try:
            with time_limit():
                setattr(w, trait, value)
        except traitlets.TraitError:
            assert getattr(w, trait) == before  # traitlets' own type check: unchanged
            return
        except (ValueError, TypeError) as err:
            assert trait in str(err), str(err)
            assert getattr(w, trait) == before
            return
        now = getattr(w, trait)
        assert isinstance(now, int | float) and math.isfinite(now), f"{trait} = {now!r}"

    run()
