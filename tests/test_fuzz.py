"""Property and fuzz suite: every public entry point, given bad values, answers or refuses.

For every callable in ``fotools.__all__`` (and the exercise checkers and the widget
setters) a known-good call is perturbed: one parameter is replaced by a value drawn from
a hypothesis strategy of bad inputs (NaN, +-inf, 0, negatives, huge and tiny numbers,
10**400, bools, strings, None, complex numbers, arrays of the wrong shape, Fractions).
Each call must, within a per-call time limit, either

* return a value whose numbers are finite (except for the functions that document
  inf/NaN results, listed in ``NONFINITE_OK``), or
* raise ``ValueError`` or ``TypeError`` whose message names the parameter.

Then each public function (``INVARIANTS``, keyed by name) is called with valid but
extreme values, and its result must pass the invariants its docstring documents,
checked against an independent reference where there is one; every other public name
is listed in ``NOTHING_TO_CHECK`` with the reason (modules, constants, exceptions,
result classes).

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
from conftest import public_names
from hypothesis import HealthCheck, given, reject, settings
from hypothesis import strategies as st

import fotools as fo

PUBLIC = public_names()  # every public name: the core and the names in their modules

LIMIT_S = 20
MAX_EXAMPLES = 12

_S = ct.tf("s")
_L3 = 1 / (_S * (_S + 1) * (_S + 2))
_LAG = 1 / (_S + 1)
_CTRL = fo.pid(1.64, 2.64, 0.0)
_T = np.linspace(0.0, 10.0, 201)
_Y = 1 - np.exp(-_T) * np.cos(2 * _T)
_K, _X = sp.symbols("K x")
_FLOOP = fo.fractional.exact_loop(_LAG, fo.FractionalFactor(-0.5))  # 1/((s+1) s^0.5)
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
    "Loop": ((_LAG,), {"factors": (), "delay": 0.5}),
    "OffsetFactor": ((0.5, 1.0), {"K": 1.0, "power": -1}),
    "ZpkFactor": (([-1.0], [-2.0], 1.0), {}),
    "FractionalFactor": ((0.5,), {"a": 1.0, "K": 1.0}),
    "exact_frd": ((_LAG,), {"omega": [1.0, 2.0], "delay": 0.5}),
    "exact_loop": ((_LAG,), {"delay": 0.5}),
    "fractional_response": ((0.5, [1.0, 2.0]), {"a": 0.0, "K": 1.0}),
    "closed_loop_modes": ((_L3,), {"K": 1.0}),
    "pid": ((1.0, 1.0, 0.1), {"N": 10.0}),
    "dc_motor": ((), {"J": 0.01, "b": 0.1, "K": 0.01, "R": 1.0, "L": 0.5}),
    "foptd": ((), {"K": 5.0, "T": 1.5, "delay": 1.0}),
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
    "realise": ((fo.fractional.exact_loop(fo.FractionalFactor(0.5)), 2), {"band": (0.1, 10.0)}),
    "carlson_zpk": ((0.5, 2), {"about": 1.0}),
    "carlson_offset_zpk": ((Fraction(2, 3), 1.0, 2), {"about": 1.0}),
    "carlson_offset_inverse": ((Fraction(2, 3), 1.0, 2), {"about": 1.0}),
    "model_error": ((_L3 * _LAG, _L3), {"band": (0.1, 10.0), "points": 50}),
    "step_metrics": ((_T, _Y, 1.0), {"settle_tol": 0.02, "y_left": _Y}),
    "routh_array": (([1.0, 2.0, 3.0, 4.0],), {}),
    "routh_conditions": ((sp.Poly(_X**3 + 2 * _X**2 + 3 * _X + _K, _X), _K), {"s": _X}),
    "gain_crossover_estimate": ((_L3, 1.0), {}),
    "marginal_gain": ((_L3,), {"delay": 0.5}),
    "measure": ((_L3,), {"K": 0.5, "gains": [0.5, 1.0], "tol_deg": 5.0, "t_final": 40.0}),
    "step_peak": ((_L3,), {"K": 0.5, "t_final": 40.0}),
    "stability_ratio": ((_L3, 2.0), {"delay": 0.5}),
    "alpha_search": ((fo.dc_motor(), _CTRL, [1.0, 2.0]), {"include_inverse_alpha": True}),
    "characteristic_polynomial": ((fo.dc_motor(), _CTRL), {"K": 2.0, "alpha": 3.0}),
    "paper_routh_rows": ((), {}),
    "shaped_loop": ((fo.dc_motor(), _CTRL, 2.0), {"include_inverse_alpha": True}),
    "oustaloup": ((0.5,), {"w_low": 0.01, "w_high": 100.0, "order": 2}),
    "oustaloup_zpk": ((0.5,), {"w_low": 0.01, "w_high": 100.0, "order": 2}),
    "flat_phase": ((fo.dc_motor(), fo.paper.cases.dc_motor_controller()),
                   {"wgc": 0.265, "spread": False}),
    "shaper_reachable": ((-0.2, 0.5), {"stages": 1, "q_max": 0.99}),
    "shaper_targets": ((fo.dc_motor(), fo.paper.cases.dc_motor_controller()), {"wgc": 0.265}),
    "single_stage_shaper": ((-0.2, 0.5), {"q_max": 0.99}),
    # ground truth and the alternatives (issue 18)
    "approximate": ((0.5,), {"method": "oustaloup", "band": (0.01, 100.0), "order": 2}),
    "approximation_zpk": ((0.5,), {"method": "oustaloup", "band": (0.01, 100.0), "order": 2}),
    "approximation_error": ((0.5, fo.approximate(0.5, method="oustaloup", band=(0.01, 100.0),
                                                  order=2)), {"band": (0.1, 10.0), "points": 101}),
    "FopidFactor": ((1.0, 0.5, 0.5, 0.1, 0.5), {}),
    "as_loop": ((_LAG,), {}),
    "fopid_loop": ((_LAG, 1.0, 0.5, 0.5, 0.1, 0.5), {}),
    "fopid_controller": ((fo.monje_tuning(_PLANT2, wgc=1.0, pm_deg=60.0, A_db=-5.0, B_db=-10.0,
                                          grid=11),), {"order": 2, "band": (0.01, 100.0)}),
    "pid_tuning": ((_PLANT2,), {"wgc": 1.0, "pm_deg": 60.0}),
    "monje_tuning": ((_PLANT2,), {"wgc": 1.0, "pm_deg": 60.0, "A_db": -5.0, "B_db": -10.0,
                                  "grid": 11}),
    "fractional_step": ((_FLOOP,), {"K": 1.0, "t": [0.5, 1.0]}),
    "step": ((_FLOOP,), {"K": 1.0, "t": [0.5, 1.0], "method": "auto"}),
    "stable": ((_FLOOP,), {"K": 1.0}),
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
    "cases", "exercises", "ledger", "widgets", "paper", "CARLSON_MAX_ORDER",
    "OUSTALOUP_MAX_TF_ORDER", "UnstableLoopWarning", "UndecidableSignError", "DesignWarning",
    "CarlsonPolynomials", "Band", "PhasePeak", "ClosedLoopModes", "StepResult", "StepSweep",
    "FlatBand", "OvershootSpread", "Realisation", "StepMetrics", "RouthArray",
    "RouthConditions", "CrossoverEstimate", "MarginalGain", "AlphaSearch", "OustaloupZpk",
    "DesignResiduals", "FlatPhaseDesign", "ShaperStage", "ShaperTargets", "Factor",
    "APPROXIMATION_METHODS", "ApproximationError", "ApproximationZpk", "FopidDesign",
    "FractionalStep", "LoopStability", "MatignonResult", "RealisedMetrics", "Robustness",
    "LoopReport", "StepPeak", "StepResponse", "Stability",
}

#: Entry points whose documented results include inf or NaN (K_m = inf: stable for every
#: gain; NaN settling time or peak time; NaN rows for unstable gains; a growing unstable
#: response).
NONFINITE_OK = {
    "measure", "step_peak",  # no peak time without overshoot; NaN overshoot where unstable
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
    sig = inspect.signature(PUBLIC[name])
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
    missing = set(PUBLIC) - set(CALLS) - NOT_ENTRY_POINTS
    assert not missing, f"add these entry points to CALLS: {sorted(missing)}"


#: Entry points whose first call takes several seconds (about 6 s) and is then cached: warmed
#: up outside the hang detector (which is for the calls under test, as for the exercises).
CACHED_SLOW = {"robustness_note", "verdict_robustness"}


@pytest.mark.parametrize("name", sorted(CALLS))
def test_template_call_succeeds(name):
    args, kwargs = CALLS[name]
    if name in CACHED_SLOW:
        PUBLIC[name](*args, **kwargs)
    with time_limit(), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = PUBLIC[name](*args, **kwargs)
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
        _judge(name, pname, lambda: PUBLIC[name](*args, **kwargs))

    run()


# -- exercise checkers ---------------------------------------------------------------------


def _labels():
    return list(fo.paper.exercises.labels())


@pytest.mark.parametrize("label", _labels())
def test_exercise_checker_answers_every_bad_value(label):
    # the worked answer and the mistakes' answers are computed once and cached (some are
    # whole designs, ~10 s; tests/test_exercises.py has usually cached them already): warm
    # them up outside the hang detector, which is for the checks themselves
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fo.paper.exercises.check(label, 12345.678)

    @settings(PROFILE, max_examples=6)
    @given(value=BAD)
    def run(value):
        if value is None:
            return  # None means "not answered yet": NotAnsweredError, by design
        with time_limit(), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            result = fo.paper.exercises.check(label, value)
        # a verdict with a message, never an exception (a bad value may still happen to
        # be right: Fraction(1, 3) is within the tolerance of a spread near 0.3 points)
        assert isinstance(result, fo.paper.exercises.CheckResult) and result.message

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


# -- documented invariants on valid but extreme inputs -------------------------------------
#
# Each entry of INVARIANTS draws a call that the docs accept (extreme within the documented
# range: frequencies over many decades, orders near +-1, gains over four decades, ...),
# runs it under the time limit and asserts what the docstring promises, against an
# independent reference where there is one (a closed form, numpy's roots, a second
# method). A documented refusal (ValueError or TypeError naming a drawn parameter) is
# rejected as an example, not passed: hypothesis fails the test if every example is
# refused (``Unsatisfiable``), so no invariant holds vacuously.

INV_EXAMPLES = 8


class _Refused(Exception):
    pass


def _run(f, *args, **kwargs):
    """Call f under the time limit; a refusal that names a parameter of f is a rejection."""
    try:
        with time_limit(), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return f(*args, **kwargs)
    except (ValueError, TypeError) as err:
        names = list(inspect.signature(f).parameters)
        if any(n in str(err) for n in names):
            reject()
        raise


def _logu(lo, hi):
    """Log-uniform floats in [lo, hi] (so extremes on both ends are drawn)."""
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: 10.0 ** e)


_Q = st.one_of(st.sampled_from([-0.999, -0.99, -0.5, -0.01, 0.001, 0.01, 0.5, 0.99, 0.999]),
               st.floats(-0.999, -0.001), st.floats(0.001, 0.999))
_QFRAC = st.sampled_from([Fraction(1, 2), Fraction(-1, 2), Fraction(1, 3), Fraction(-2, 3),
                          Fraction(1, 4), Fraction(-3, 4), Fraction(1, 5), Fraction(4, 5)])


def _tf_at(sys, w):
    """Independent evaluation of a SISO transfer function at s = j w (numpy polyval)."""
    sys = ct.tf(sys) if isinstance(sys, ct.StateSpace) else sys
    num, den = (np.asarray(x[0][0], dtype=float) for x in (sys.num, sys.den))
    s = 1j * np.atleast_1d(np.asarray(w, dtype=float))
    return np.polyval(num, s) / np.polyval(den, s)


def _ss_at(sys, w):
    """C (jwI - A)^-1 B + D of a state-space model, by a linear solve."""
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    out = []
    for wk in np.atleast_1d(w):
        out.append((C @ np.linalg.solve(1j * wk * np.eye(A.shape[0]) - A, B) + D)[0, 0])
    return np.array(out)


def _at(sys, w):
    return _ss_at(sys, w) if isinstance(sys, ct.StateSpace) else _tf_at(sys, w)


def _poles_zeros(sys):
    if isinstance(sys, ct.StateSpace):
        return np.linalg.eigvals(np.asarray(sys.A, dtype=float)), np.asarray(sys.zeros())
    return (np.roots(np.asarray(sys.den[0][0], dtype=float)),
            np.roots(np.asarray(sys.num[0][0], dtype=float)))


def _deg(z):
    return np.degrees(np.angle(z))


def _n_rhp(coeffs):
    return int(np.sum(np.roots(np.asarray(coeffs, dtype=float)).real > 0))


def _closed_loop_roots(L, K):
    num, den = (np.asarray(x[0][0], dtype=float) for x in (L.num, L.den))
    return np.roots(np.polyadd(den, K * num))


INVARIANTS: dict = {}


def invariant(*names, examples=INV_EXAMPLES):
    """Register ``check(draw, name)`` as the documented invariant of ``names``."""
    def register(check):
        for name in names:
            INVARIANTS[name] = (check, examples)
        return check
    return register


#: Public names with nothing to check on their own, and why.
NOTHING_TO_CHECK = {
    **{n: "a submodule used as a namespace; its functions are checked through fotools "
          "(exercises: test_exercise_checker_answers_every_bad_value; widgets: the setters)"
       for n in ("cases", "exercises", "ledger", "widgets", "paper")},
    **{n: "a constant (its use is checked through the functions that enforce it)"
       for n in ("CARLSON_MAX_ORDER", "OUSTALOUP_MAX_TF_ORDER", "APPROXIMATION_METHODS")},
    "Factor": "the base class of the loop's factors, abstract: every factor is checked "
              "against its closed form, on and off the axis, in tests/test_loops.py",
    **{n: "an exception or warning class" for n in (
        "UnstableLoopWarning", "UndecidableSignError", "DesignWarning")},
    **{n: "a result container (NamedTuple or dataclass) returned, and checked, by a function"
       for n in ("DeadTimePlant", "CarlsonPolynomials", "Band", "PhasePeak", "ClosedLoopModes",
                 "StepResult", "StepSweep", "FlatBand", "OvershootSpread", "Realisation",
                 "StepMetrics", "RouthArray", "RouthConditions", "CrossoverEstimate",
                 "MarginalGain", "AlphaSearch", "OustaloupZpk", "DesignResiduals",
                 "FlatPhaseDesign", "ShaperStage", "ShaperTargets",
                 "ApproximationError", "ApproximationZpk", "FopidDesign", "FractionalStep",
                 "LoopStability", "MatignonResult", "RealisedMetrics", "Robustness",
                 "LoopReport", "StepPeak", "StepResponse", "Stability")},
}


# ---- Carlson ----

def _carlson_case(draw):
    q = draw(_QFRAC)
    n = draw(st.integers(1, 3))
    if fo.approximations.carlson_order(q, n) > 13:
        n = 1 if abs(q.denominator) > 3 else 2
    return q, n


@invariant("carlson", "carlson_response")
def _inv_carlson(draw, name):
    # biproper, stable and minimum phase, of order m((p+1)^n - 1)/p; exactly 1 at s = about
    # (a fixed point of the iteration), and the TF agrees with the iteration run at each
    # frequency (carlson_response): two ways of computing the same approximant
    q, n = _carlson_case(draw)
    about = draw(_logu(1e-3, 1e3))
    w = about * np.array([0.1, 1.0, 10.0])
    H = _run(fo.carlson, q, n, about=about)
    r = _run(fo.carlson_response, q, n, w, about=about)
    poles, zeros = _poles_zeros(H)
    assert len(poles) == len(zeros) == fo.approximations.carlson_order(q, n)
    assert np.all(poles.real < 0) and np.all(zeros.real < 0), (poles, zeros)
    num, den = (np.asarray(x[0][0], dtype=float) for x in (H.num, H.den))
    assert np.polyval(num, about) / np.polyval(den, about) == pytest.approx(1.0, rel=1e-9)
    assert np.allclose(_tf_at(H, w), r, rtol=1e-7)
    # at the centre: on the side of q, within 90|q| of q 90 deg (n = 1 for q = 1/2 gives
    # 53.1 deg; the error falls fast with n)
    assert np.sign(_deg(r[1])) == np.sign(q) and abs(_deg(r[1]) - 90 * q) < 90 * abs(q)


def _zpk_at(z, p, k, w):
    jw = 1j * np.asarray(w, dtype=float)[:, None]
    return k * np.prod(jw - z, axis=1) / np.prod(jw - p, axis=1)


@invariant("carlson_zpk")
def _inv_carlson_zpk(draw, name):
    # the factored approximant (50-digit roots) equals about^q times fo.carlson's expanded
    # transfer function (integer polynomials, no root finding); stable and minimum phase,
    # of the order carlson_order gives
    q, n = _carlson_case(draw)
    about = draw(_logu(1e-3, 1e3))
    w = about * np.array([0.1, 1.0, 10.0])
    z, p, k = _run(fo.realisation.carlson_zpk, q, n, about=about)
    assert len(z) == len(p) == fo.approximations.carlson_order(q, n)
    assert np.all(p.real < 0) and np.all(z.real < 0), (p, z)
    ref = _tf_at(fo.carlson(q, n, about=about), w) * about ** float(q)
    np.testing.assert_allclose(_zpk_at(z, p, k, w), ref, rtol=1e-7)


@invariant("carlson_offset_zpk", "carlson_offset_inverse")
def _inv_carlson_offset(draw, name):
    # 1/(H + a), H Carlson's approximant of s^q at `about`: against the iteration run at
    # each frequency (carlson_response, no polynomials, no roots); stable for every a >= 0
    # (H is positive real), with one state per order of H
    q, n = _carlson_case(draw)
    about = draw(_logu(1e-2, 1e2))
    a = draw(st.one_of(st.just(0.0), _logu(1e-3, 1e3)))
    w = about * np.array([0.1, 1.0, 10.0])
    ref = 1.0 / (fo.carlson_response(q, n, w, about=about) * about ** float(q) + a)
    if name == "carlson_offset_zpk":
        z, p, k = _run(fo.realisation.carlson_offset_zpk, q, a, n, about=about)
        got, poles = _zpk_at(z, p, k, w), p
    else:
        S = _run(fo.realisation.carlson_offset_inverse, q, a, n, about=about)
        got, poles = _ss_at(S, w), np.linalg.eigvals(np.asarray(S.A, dtype=float))
    assert len(poles) == fo.approximations.carlson_order(q, n)
    assert np.all(poles.real < 0), poles
    np.testing.assert_allclose(got, ref, rtol=1e-7)


@invariant("model_error")
def _inv_model_error(draw, name):
    # a model that is the exact loop times a lag 1/(1 + s/p) (or a lead 1 + s/p): the ratio
    # is known, and both errors grow with w, so they are 10 log10(1 + (w_hi/p)^2) dB and
    # atan(w_hi/p) degrees, reached at the top of the band (a grid point)
    p = draw(_logu(1e-2, 1e2))
    lo = draw(_logu(1e-3, 1e1))
    hi = lo * draw(_logu(1.5, 1e4))
    lead = draw(st.booleans())
    extra = ct.tf([1 / p, 1], [1]) if lead else ct.tf([1], [1 / p, 1])
    exact = fo.fractional.exact_loop(_LAG, fo.FractionalFactor(-0.5), delay=0.3)
    model = fo.fractional.exact_loop(_LAG * extra, fo.FractionalFactor(-0.5), delay=0.3)
    points = draw(st.integers(2, 300))
    gain_db, phase_deg = _run(fo.realisation.model_error, model, exact, band=(lo, hi),
                              points=points)
    x = hi / p
    assert gain_db == pytest.approx(10 * math.log10(1 + x * x), rel=1e-9, abs=1e-12)
    assert phase_deg == pytest.approx(math.degrees(math.atan(x)), rel=1e-9, abs=1e-12)


@invariant("carlson_order", "carlson_polynomials", "order_fraction")
def _inv_carlson_orders(draw, name):
    q = draw(st.floats(-0.99, 0.99).filter(lambda x: abs(x) > 0.01))
    maxd = draw(st.integers(1, 10))
    ref = Fraction(q).limit_denominator(maxd)  # the best ratio with p <= max_denominator
    if name == "order_fraction":
        got = _run(fo.approximations.order_fraction, q, max_denominator=maxd)
        assert got.denominator <= maxd and abs(q - got) <= abs(q - ref) + 1e-15, (got, ref)
        return
    if ref == 0:
        reject()
    n = draw(st.integers(1, 3))
    m, p = abs(ref.numerator), ref.denominator
    order = m * ((p + 1) ** n - 1) // p
    if order > fo.approximations.CARLSON_MAX_ORDER:
        reject()
    if name == "carlson_order":
        assert _run(fo.approximations.carlson_order, q, n, max_denominator=maxd) == order
        return
    P = _run(fo.carlson_polynomials, q, n, max_denominator=maxd)
    assert len(P.num) == len(P.den) == order + 1
    assert all(isinstance(c, int) for c in (*P.num, *P.den))
    assert sum(P.num) == sum(P.den)  # H(1) = 1 exactly: s = 1 is the iteration's fixed point


@invariant("carlson_eq3", "carlson_eq3_response")
def _inv_carlson_eq3(draw, name):
    # the printed eq. 3, as a transfer function and run at each frequency: the same values
    p = draw(st.integers(2, 4))
    m = draw(st.integers(1, p - 1))
    n = draw(st.integers(1, 2))
    w = np.array(draw(st.lists(_logu(1e-3, 1e3), min_size=1, max_size=4)))
    r = _run(fo.approximations.carlson_eq3_response, m, p, n, w)
    assert r.shape == w.shape and np.all(np.isfinite(r))
    H = _run(fo.approximations.carlson_eq3, m, p, n)
    assert np.allclose(_tf_at(H, w), r, rtol=1e-6, atol=1e-12)


# ---- first-order forms and shapers ----

@invariant("as_loop")
def _inv_as_loop(draw, name):
    # a transfer function becomes a loop with its own response and no delay; a loop is
    # returned as it is; scaling the result by g multiplies its response by g
    K, a, w = draw(_logu(1e-3, 1e3)), draw(_logu(1e-3, 1e3)), draw(_logu(1e-4, 1e4))
    G = K / (ct.tf([1.0, 0.0], [1.0]) + a)
    L = _run(fo.as_loop, G)
    assert isinstance(L, fo.Loop) and L.delay == 0
    expected = K / (1j * w + a)
    assert complex(np.ravel(L.response(w))[0]) == pytest.approx(expected, rel=1e-12)
    assert fo.as_loop(L) is L
    g = draw(_logu(1e-3, 1e3))
    assert complex(np.ravel(L.scaled(g).response(w))[0]) == pytest.approx(g * expected,
                                                                  rel=1e-12)


@invariant("alpha_from_q", "q_from_alpha")
def _inv_alpha_q(draw, name):
    # alpha > 0, < 1 exactly for a differentiator; q in the open (-1, 1); each the inverse
    # of the other where the inverse is well conditioned
    if name == "alpha_from_q":
        q = draw(_Q)
        a = _run(fo.alpha_from_q, q)
        assert a > 0 and (a < 1) == (q > 0) and a == pytest.approx((1 - q) / (1 + q))
        if abs(q) < 0.99:
            assert fo.q_from_alpha(a) == pytest.approx(q, rel=1e-9, abs=1e-12)
    else:
        a = draw(st.one_of(_logu(1e-300, 1e300), st.sampled_from([1e17, 1e-17, 1.0])))
        q = _run(fo.q_from_alpha, a)
        assert -1 < q < 1 and (q > 0) == (a < 1) and (q == 0) == (a == 1)
        if 1e-6 < a < 1e6:
            assert fo.alpha_from_q(q) == pytest.approx(a, rel=1e-8)


@invariant("carlson_first_order", "valid_band")
def _inv_first_order(draw, name):
    q = draw(_Q)
    a = (1 - q) / (1 + q)
    if name == "valid_band":
        b = _run(fo.firstorder.valid_band, q)
        assert b.w_low <= 1 <= b.w_high and b.w_low * b.w_high == pytest.approx(1.0)
        assert (b.w_low, b.w_high) == pytest.approx((min(a, 1 / a), max(a, 1 / a)))
        return
    H = _run(fo.carlson_first_order, q)
    h = _tf_at(H, 1.0)[0]  # unit gain at 1 rad/s, phase 2 atan q there
    assert abs(h) == pytest.approx(1.0, rel=1e-9)
    assert _deg(h) == pytest.approx(math.degrees(2 * math.atan(q)), abs=1e-7)


def _peak_check(sys, omega, phase_deg):
    """phase_deg is the phase of sys at omega, and a local extremum of |phase|."""
    h = _tf_at(sys, [omega / 1.05, omega, omega * 1.05])
    ph = _deg(h)
    assert ph[1] == pytest.approx(phase_deg, abs=1e-6 + 1e-6 * abs(phase_deg))
    assert abs(ph[1]) >= abs(ph[0]) - 1e-9 and abs(ph[1]) >= abs(ph[2]) - 1e-9, ph


@invariant("bilinear_phase_peak")
def _inv_bilinear(draw, name):
    b1, b0, a1, a0 = (draw(_logu(1e-4, 1e4)) for _ in range(4))
    sys = ct.tf([b1, b0], [a1, a0])
    pk = _run(fo.shapers.bilinear_phase_peak, sys)
    assert pk.omega == pytest.approx(math.sqrt(b0 * a0 / (b1 * a1)), rel=1e-9)
    _peak_check(sys, pk.omega, pk.phase_deg)


@invariant("offset_shaper", "shifted_shaper", "offset_peak_frequency", "offset_peak_phase_deg",
           "shifted_peak_frequency", "shifted_peak_phase_deg", "offset_band")
def _inv_shapers(draw, name):
    # the closed-form peaks of eqs. 10, 12, 13 are the phase extrema of the realisations
    # (checked by evaluating them), the frequencies lie where the docs say, and the band's
    # geometric centre is the offset peak
    q = draw(st.floats(-0.98, 0.98).filter(lambda x: abs(x) > 0.02))
    a = draw(st.one_of(st.just(0.0), _logu(1e-3, 1e3)))
    K = draw(_logu(1e-3, 1e3))
    al = (1 - q) / (1 + q)
    form = "offset" if name.startswith("offset") else "shifted"
    sys = _run(PUBLIC[f"{form}_shaper"], q, a, K=K)
    h0 = _tf_at(sys, 0.0)[0].real
    assert h0 == pytest.approx(K * (a + al) if form == "offset" else
                               K * (al + a) / (1 + al * a), rel=1e-9)
    poles, zeros = _poles_zeros(sys)
    assert np.all(poles.real < 0) and np.all(zeros.real <= 0)
    w = _run(PUBLIC[f"{form}_peak_frequency"], q, a)
    ph = _run(PUBLIC[f"{form}_peak_phase_deg"], q, a)
    assert math.isfinite(w) and math.isfinite(ph)
    if form == "offset":
        lo_hi = sorted([1.0, 1 / al])
        assert lo_hi[0] * (1 - 1e-9) <= w <= lo_hi[1] * (1 + 1e-9)
        b = _run(fo.shapers.offset_band, q, a)
        assert b.w_low <= b.w_high and math.sqrt(b.w_low * b.w_high) == pytest.approx(w)
    else:
        assert w >= 1 - 1e-12
    if a == 0:
        assert ph == pytest.approx(math.degrees(2 * math.atan(q)), abs=1e-9)
    if 1e-6 < w < 1e6:
        _peak_check(sys, w, ph)


@invariant("offset_a_for_peak", "shifted_a_for_peak")
def _inv_a_for_peak(draw, name):
    # each is the inverse of its partner's peak frequency (eq. 10, eq. 13 solved for a)
    q = draw(st.floats(0.05, 0.95) if name.startswith("offset") else
             st.floats(-0.95, 0.95).filter(lambda x: abs(x) > 0.05))
    al = (1 - q) / (1 + q)
    t = draw(st.floats(0.001, 0.999))
    wr = (1 / al) ** t if name.startswith("offset") else 1 + draw(_logu(1e-3, 1e3))
    a = _run(PUBLIC[name], q, wr)
    assert a >= 0
    partner = (fo.shapers.offset_peak_frequency if name.startswith("offset")
               else fo.shapers.shifted_peak_frequency)
    assert partner(q, a) == pytest.approx(wr, rel=1e-7)


# ---- exact fractional parts ----

@invariant("FractionalFactor", "fractional_response")
def _inv_fractional(draw, name):
    q = draw(st.floats(-3.0, 3.0))
    a = draw(st.one_of(st.just(0.0), _logu(1e-3, 1e3)))
    K = draw(_logu(1e-3, 1e3))
    w = np.array(draw(st.lists(_logu(1e-4, 1e4), min_size=1, max_size=4)))
    h = (_run(fo.FractionalFactor, q, a=a, K=K).response(w) if name == "FractionalFactor"
         else _run(fo.fractional.fractional_response, q, w, a=a, K=K))
    # |.| = K |jw + a|^q, phase q atan2(w, a) on the principal branch
    assert np.allclose(np.abs(h), K * np.hypot(w, a) ** q, rtol=1e-9)
    assert np.allclose(np.angle(h / np.abs(h) * np.exp(-1j * q * np.arctan2(w, a))), 0,
                       atol=1e-9)


def _loop_case(draw):
    K = draw(_logu(1e-3, 1e3))
    pole = draw(_logu(1e-3, 1e3))
    q = draw(st.floats(-0.99, 0.99))
    a = draw(st.one_of(st.just(0.0), _logu(1e-2, 1e2)))
    delay = draw(st.one_of(st.just(0.0), _logu(1e-3, 10.0)))
    rational = ct.tf([K], [1.0, pole])
    return rational, fo.FractionalFactor(q, a=a), delay


def _loop_ref(rational, factor, delay, w):
    return (_tf_at(rational, w) * (1j * w + factor.a) ** factor.q * np.exp(-1j * w * delay))


@invariant("Loop", "exact_loop", "exact_frd", "loop_at")
def _inv_exact_loop(draw, name):
    # the loop's response is the product of its parts' responses times exp(-j w delay)
    rational, factor, delay = _loop_case(draw)
    w = np.sort(draw(st.lists(_logu(1e-3, 1e3), min_size=1, max_size=4, unique=True)))
    ref = _loop_ref(rational, factor, delay, w)
    if name == "exact_frd":
        got = np.squeeze(_run(fo.fractional.exact_frd, rational, factor, omega=w,
                              delay=delay).complex)
    elif name == "loop_at":
        got = _run(fo.timeresponse.loop_at, fo.fractional.exact_loop(rational, factor,
                                                                     delay=delay), 1j * w)
    else:
        f = fo.Loop if name == "Loop" else fo.fractional.exact_loop
        loop = (_run(f, rational, factors=(factor,), delay=delay) if name == "Loop"
                else _run(f, rational, factor, delay=delay))
        got = loop.response(w)
    assert np.allclose(np.atleast_1d(got), ref, rtol=1e-9, atol=1e-300)


# ---- controllers, plants, closed loops ----

@invariant("pid")
def _inv_pid(draw, name):
    Kp, Ki, Kd = (draw(_logu(1e-3, 1e3)) for _ in range(3))
    N = draw(st.one_of(st.none(), _logu(1e-1, 1e3)))
    w = np.array([1e-2, 1.0, 1e2])
    C = _run(fo.pid, Kp, Ki, Kd, N=N)
    s = 1j * w
    ref = Kp + Ki / s + (Kd * s if N is None else Kd * s / (1 + s * Kd / (N * Kp)))
    assert np.allclose(_tf_at(C, w), ref, rtol=1e-9)


@invariant("closed_loop_modes")
def _inv_modes(draw, name):
    # the poles are the roots of den + K num (numpy); wn = |p|, zeta = -Re p / |p|
    K = draw(_logu(1e-3, 1e3))
    L = _L3 * draw(_logu(1e-2, 1e2))
    m = _run(fo.controllers.closed_loop_modes, L, K=K)
    ref = _closed_loop_roots(L, K)
    assert np.allclose(np.sort_complex(np.asarray(m.poles)), np.sort_complex(ref), rtol=1e-6)
    assert np.allclose(m.wn, np.abs(m.poles)) and np.all(np.abs(m.zeta) <= 1 + 1e-12)
    assert np.allclose(m.zeta, -np.real(m.poles) / np.abs(m.poles))


@invariant("dc_motor", "foptd")
def _inv_plants(draw, name):
    if name == "dc_motor":
        J, b, K, R, L = (draw(_logu(1e-3, 1e3)) for _ in range(5))
        G = _run(fo.dc_motor, J=J, b=b, K=K, R=R, L=L)
        assert _tf_at(G, 0.0)[0].real == pytest.approx(K / (b * R + K * K), rel=1e-9)
        assert np.all(_poles_zeros(G)[0].real < 0)  # a passive motor is stable
    else:
        K, T, delay = draw(_logu(1e-3, 1e3)), draw(_logu(1e-3, 1e3)), draw(_logu(1e-3, 1e3))
        P = _run(fo.foptd, K=K, T=T, delay=delay)
        assert P.delay == delay and _tf_at(P.rational, 0.0)[0].real == pytest.approx(K)
        assert _poles_zeros(P.rational)[0] == pytest.approx([-1 / T])


def _lag_step_reference(t, K, delay):
    """y of K e^{-s delay}/(s+1) under unity feedback: K/(1+K)(1 - e^{-(1+K)t}) with no
    delay; with one, 0 up to the delay and K(1 - e^{-(t-delay)}) on [delay, 2 delay]
    (method of steps: the error is 1 until the output arrives)."""
    if delay == 0:
        return K / (1 + K) * (1 - np.exp(-(1 + K) * t)), np.ones_like(t, dtype=bool)
    y = np.where(t < delay, 0.0, K * (1 - np.exp(-(t - delay))))
    return y, t <= 2 * delay * (1 - 1e-9)


@invariant("closed_loop_step", "closed_loop_steps", "closed_loop_step_pade", examples=6)
def _inv_closed_loop_step(draw, name):
    K = draw(_logu(1e-2, 30.0))
    delay = 0.0 if name == "closed_loop_step_pade" else draw(
        st.one_of(st.just(0.0), _logu(1e-2, 5.0)))
    if name == "closed_loop_step_pade":
        delay = draw(_logu(1e-3, 0.05))
    t_final = max(3 * delay, draw(_logu(0.1, 20.0)))
    dt = (delay / 200 if delay else t_final / 2000)
    if name == "closed_loop_steps":
        sw = _run(fo.simulate.closed_loop_steps, _LAG, [K, 2 * K], delay=delay, t_final=t_final,
                  dt=dt)
        t, y = sw.t, sw.y[0]
    elif name == "closed_loop_step":
        r = _run(fo.simulate.closed_loop_step, _LAG, K=K, delay=delay, t_final=t_final, dt=dt)
        t, y = r.t, r.y
        assert r.y_left.shape == y.shape
        if K < 1:  # |K L| < 1 at every frequency: stable for every delay
            assert r.stable
    else:
        order = draw(st.integers(2, 6))
        r = _run(fo.simulate.closed_loop_step_pade, _LAG, K=K, delay=delay, order=order,
                 t_final=t_final, dt=dt)
        t, y = r.t, r.y
    assert t[0] == 0 and np.all(np.diff(t) > 0)
    assert t_final * (1 - 1e-12) <= t[-1] <= t_final + (t[1] - t[0]) * (1 + 1e-9)
    assert y[0] == pytest.approx(0.0, abs=1e-12)  # strictly proper loop: y(0) = 0
    ref, where = _lag_step_reference(t, K, delay)
    if name == "closed_loop_step_pade":  # a short delay: close to the delay-free closed form
        ref = K / (1 + K) * (1 - np.exp(-(1 + K) * np.maximum(t - delay, 0)))
        assert np.max(np.abs(y - ref)) <= 0.05 * K / (1 + K) + K * delay
        return
    assert np.allclose(y[where], ref[where], atol=1e-3 * max(K, 1))


# ---- Bode's ideal loop ----

def _mittag_leffler_step(gamma, x):
    """1 - E_gamma(-x^gamma) by its series in 60-digit arithmetic (x <= ~10)."""
    import mpmath as mp

    with mp.workdps(60):
        z = -mp.mpf(x) ** mp.mpf(gamma)
        total, k = mp.mpf(0), 0
        while True:
            term = z ** k / mp.gamma(mp.mpf(gamma) * k + 1)
            total += term
            k += 1
            if k > 20 and abs(term) < mp.mpf(10) ** -30:
                break
        return float(1 - total)


@invariant("bode_ideal", "ideal_phase_margin_deg")
def _inv_bode_ideal(draw, name):
    gamma = draw(st.floats(0.01, 1.99))
    wc = draw(_logu(1e-4, 1e4))
    loop = _run(fo.bode_ideal, gamma, wc)
    h = loop.response(np.array([wc]))[0]
    assert abs(h) == pytest.approx(1.0, rel=1e-9) and _deg(h) == pytest.approx(-90 * gamma)
    pm = _run(fo.bodeideal.ideal_phase_margin_deg, gamma)
    assert pm == pytest.approx(180 - 90 * gamma) == fo.phase_margin_deg(loop, wc)


@invariant("ideal_step", "fractional_step", "step", examples=5)
def _inv_ideal_step(draw, name):
    # 1 - E_gamma(-(wc t)^gamma) against the Mittag-Leffler series in 60 digits; y(0) = 0
    gamma = draw(st.floats(0.05, 1.95))
    wc = draw(_logu(1e-3, 1e3))
    x = np.array(sorted(draw(st.lists(st.floats(0.05, 6.0), min_size=1, max_size=3))))
    t = np.concatenate([[0.0], x / wc])
    if name == "ideal_step":
        method = draw(st.sampled_from(["series", "talbot"]))
        y = _run(fo.bodeideal.ideal_step, gamma, t, wc=wc, method=method)
        tol = 1e-6
    elif name == "step":
        res = _run(fo.step, fo.bode_ideal(gamma, wc), t=t)
        y, tol = res.outputs, max(1e-5, 10 * float(np.max(res.error)))
        assert res.method == "talbot" and np.all(np.isfinite(res.error))
    else:
        res = _run(fo.timeresponse.fractional_step, fo.bode_ideal(gamma, wc), t=t)
        y, tol = res.y, max(1e-5, 10 * res.error_max)
        assert np.all(np.isfinite(res.error))
    assert np.all(np.isfinite(y)) and y[0] == pytest.approx(0.0, abs=1e-9)
    ref = [_mittag_leffler_step(gamma, xk) for xk in x]
    assert np.allclose(y[1:], ref, atol=tol), (gamma, wc, y[1:], ref)


@invariant("ideal_overshoot_pct", "ideal_peak", examples=4)
def _inv_ideal_peak(draw, name):
    # the peak is the maximum of the step response (series, on a grid around it); 0 % and no
    # peak for gamma <= 1; the peak time scales as 1/wc, the value does not
    gamma = draw(st.floats(0.2, 1.95))
    wc = draw(_logu(1e-3, 1e3))
    over = _run(fo.bodeideal.ideal_overshoot_pct, gamma)
    assert 0 <= over < 100
    if gamma <= 1:
        assert over == 0
        return
    tp, yp = _run(fo.bodeideal.ideal_peak, gamma, wc=wc)
    assert yp == pytest.approx(1 + over / 100, rel=1e-6)
    tp1, _ = fo.bodeideal.ideal_peak(gamma, wc=1.0)
    assert tp * wc == pytest.approx(tp1, rel=1e-6)
    grid = tp1 * np.linspace(0.9, 1.1, 21)
    y = fo.bodeideal.ideal_step(gamma, grid, wc=1.0)
    assert yp >= np.max(y) - 1e-7 and yp - np.max(y) < 1e-3 * yp


# ---- loop shaping ----

def _l3(draw):
    return _L3 * draw(_logu(1e-2, 1e2))


def _l3_phase_deg(w):  # 1/(s(s+1)(s+2)): -90 - atan w - atan(w/2), continuous
    return -90 - np.degrees(np.arctan(w) + np.arctan(w / 2))


@invariant("phase_margin_deg", "phase_slope", "phase_slope_deg_per_decade")
def _inv_phase(draw, name):
    L = _l3(draw)
    w = np.array(draw(st.lists(_logu(1e-4, 1e4), min_size=1, max_size=4)))
    slope_ref = -(w / (1 + w**2) + (w / 2) / (1 + w**2 / 4))  # d phase / d ln w, rad
    if name == "phase_margin_deg":
        assert _run(fo.phase_margin_deg, L, w[0]) == pytest.approx(
            180 + _l3_phase_deg(w[0]), abs=1e-9)
    elif name == "phase_slope":
        assert np.allclose(_run(fo.phase_slope, L, w), slope_ref, rtol=1e-9, atol=1e-15)
    else:
        assert np.allclose(_run(fo.isodamping.phase_slope_deg_per_decade, L, w),
                           slope_ref * 180 * math.log(10) / math.pi, rtol=1e-9, atol=1e-13)


@invariant("measure", "step_peak", examples=4)
def _inv_report(draw, name):
    """K/(s(s + a)): the overshoot is the closed form 100 exp(-pi zeta/sqrt(1 - zeta^2)),
    zeta = a/(2 sqrt(K)), 0 when zeta >= 1; measure's margins are phase_margin_deg's."""
    a = draw(st.floats(0.5, 3.0))
    K = draw(_logu(0.1, 10.0))
    L = ct.tf([1.0], [1.0, a, 0.0])
    zeta = a / (2 * math.sqrt(K))
    ref = 100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)) if zeta < 1 else 0.0
    t_final = min(60.0 / (zeta * math.sqrt(K)), 1e4)
    if name == "step_peak":
        p = _run(fo.report.step_peak, L, K=K, t_final=t_final)
        assert p.overshoot_pct == pytest.approx(ref, abs=1e-4)
        assert (p.kind == "none") == (ref < 1e-9)
        return
    r = _run(fo.measure, L, K=K, gains=[K, 2 * K], t_final=t_final)
    assert r.step.overshoot_pct == pytest.approx(ref, abs=1e-4) and r.stable
    assert r.overshoots_pct[0] == r.step.overshoot_pct and r.unstable_gains == ()
    assert r.pm_deg == pytest.approx(float(fo.phase_margin_deg(ct.tf([K], [1.0, a, 0.0]),
                                                               r.wgc)), abs=1e-9)


@invariant("gain_crossover", "flat_band")
def _inv_crossover(draw, name):
    L = _l3(draw)
    if name == "gain_crossover":
        ppd = draw(st.integers(5, 400))
        w = _run(fo.gain_crossover, L, w_range=(1e-4, 1e4), points_per_decade=ppd)
        c = float(L.num[0][0][-1]) / float(L.den[0][0][0])
        # |jw (jw + 1)(jw + 2)|^2 = c^2: x^3 + 5x^2 + 4x - c^2 = 0 with x = w^2
        ref = np.sort([math.sqrt(x.real) for x in np.roots([1.0, 5.0, 4.0, -c * c])
                       if abs(x.imag) < 1e-9 and x.real > 0])
        assert np.all(np.diff(w) > 0) and np.allclose(np.abs(_tf_at(L, w)), 1.0, rtol=1e-8)
        assert np.allclose(w, ref, rtol=1e-8), (w, ref)
        return
    wgc = draw(_logu(1e-2, 1e2))
    tol = draw(_logu(0.1, 20.0))
    b = _run(fo.flat_band, L, wgc, tol, decades=2.0, points_per_decade=50)
    assert b.w_low <= wgc <= b.w_high, b
    assert b.phase_deg == pytest.approx(_l3_phase_deg(wgc))
    inside = np.geomspace(b.w_low, b.w_high, 25)
    assert np.all(np.abs(_l3_phase_deg(inside) - b.phase_deg) <= tol * (1 + 1e-6))
    if not b.clipped:  # just outside, the phase has left the band
        for edge, f in ((b.w_low, 1 / 1.02), (b.w_high, 1.02)):
            assert abs(_l3_phase_deg(edge * f) - b.phase_deg) > tol


@invariant("step_metrics")
def _inv_step_metrics(draw, name):
    # a second-order step: overshoot exp(-pi z/sqrt(1-z^2)), peak time pi/(wn sqrt(1-z^2));
    # overshoot >= 0, 0 <= peak, settling <= t[-1]
    zeta = draw(st.floats(0.05, 0.95))
    wn = draw(_logu(1e-2, 1e2))
    final = draw(st.one_of(st.just(1.0), _logu(1e-3, 1e3)))
    wd = wn * math.sqrt(1 - zeta**2)
    t = np.linspace(0, 40 / (zeta * wn), 20001)
    y = final * (1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t)))
    m = _run(fo.isodamping.step_metrics, t, y, final, settle_tol=0.02)
    assert m.overshoot_pct >= 0 and 0 <= m.peak_time <= t[-1] and 0 <= m.settling_time <= t[-1]
    # the sampled maximum lies below the true one by at most about (wd dt)^2/2 of the swing
    assert m.overshoot_pct == pytest.approx(100 * math.exp(-math.pi * zeta / math.sqrt(
        1 - zeta**2)), abs=100 * (wd * (t[1] - t[0])) ** 2)
    assert m.peak_time == pytest.approx(math.pi / wd, abs=2 * (t[1] - t[0]))
    # measured in the step's direction: the mirrored response has the same metrics
    assert _run(fo.isodamping.step_metrics, t, -y, -final, settle_tol=0.02)[:3] == pytest.approx(
        tuple(m)[:3], nan_ok=True)
    outside = np.abs(y - final) > 0.02 * abs(final)
    last = t[np.nonzero(outside)[0][-1] + 1] if outside.any() else t[0]
    assert m.settling_time == pytest.approx(last, abs=t[1] - t[0])


# ---- Routh ----

@invariant("routh_array")
def _inv_routh(draw, name):
    # the first column's sign changes count numpy's right-half-plane roots
    deg = draw(st.integers(1, 7))
    coeffs = [draw(st.floats(-1e3, 1e3).filter(lambda c: abs(c) > 1e-3)) for _ in range(deg + 1)]
    r = np.roots(coeffs)
    if np.any(np.abs(r.real) < 1e-6 * max(1.0, np.max(np.abs(r)))):
        reject()  # a root on (or numerically at) the imaginary axis
    R = _run(fo.routh_array, coeffs)
    assert R.n_rhp == R.sign_changes() == _n_rhp(coeffs)
    assert R.is_stable() == (_n_rhp(coeffs) == 0)


@invariant("routh_conditions", examples=4)
def _inv_routh_conditions(draw, name):
    # x^3 + a2 x^2 + a1 x + K is stable exactly for 0 < K < a1 a2
    a2, a1 = draw(st.integers(1, 50)), draw(st.integers(1, 50))
    poly = sp.Poly(_X**3 + a2 * _X**2 + a1 * _X + _K, _X)
    rc = _run(fo.routh_conditions, poly, _K, s=_X)
    assert rc.interval is not None
    lo, hi = float(rc.interval.inf), float(rc.interval.sup)
    assert (lo, hi) == pytest.approx((0.0, a1 * a2))
    for K, stable in ((hi * 0.99, True), (hi * 1.01, False), (hi * 0.01, True)):
        assert (_n_rhp([1, a2, a1, K]) == 0) == stable


# ---- stability of loops with a delay ----

def _delay_loop(draw):
    L = _L3 if draw(st.booleans()) else _LAG * _LAG * _LAG
    delay = draw(st.one_of(st.none(), st.just(0.0), _logu(1e-3, 10.0)))
    return L, delay


def _stable_at(L, delay, K):
    """Independent stability check: numpy roots without a delay; with one, the Nyquist
    criterion on the exact frequency response (L is stable, so N = 0 is needed)."""
    if not delay:
        return bool(np.all(_closed_loop_roots(L, K).real < 0))
    w = np.geomspace(1e-4, 1e3, 200001)
    h = K * _tf_at(L, w) * np.exp(-1j * w * delay)
    # -1 is encircled iff the response crosses the negative real axis left of -1
    im = h.imag
    cross = np.nonzero(np.sign(im[:-1]) != np.sign(im[1:]))[0]
    re_cross = h.real[cross] - im[cross] * (h.real[cross + 1] - h.real[cross]) / (
        im[cross + 1] - im[cross])
    return not np.any(re_cross < -1)


@invariant("marginal_gain", "stability_ratio", examples=5)
def _inv_marginal_gain(draw, name):
    # stable at 0.99 K_m, unstable at 1.01 K_m (independent check); at w_pc, |K_m L| = 1 and
    # the phase with the delay is -180 (mod 360)
    L, delay = _delay_loop(draw)
    if name == "stability_ratio":
        K = draw(_logu(1e-3, 1e3))
        sr = _run(fo.stability_ratio, L, K, delay=delay)
        assert sr == pytest.approx(fo.marginal_gain(L, delay=delay).K_m / K)
        return
    m = _run(fo.marginal_gain, L, delay=delay)
    assert 0 < m.K_m < math.inf
    assert _stable_at(L, delay, 0.99 * m.K_m) and not _stable_at(L, delay, 1.01 * m.K_m)
    h = m.K_m * _tf_at(L, m.w_pc)[0] * np.exp(-1j * m.w_pc * (delay or 0.0))
    assert h == pytest.approx(-1.0, abs=1e-6)


@invariant("gain_crossover_estimate", examples=5)
def _inv_crossover_estimate(draw, name):
    L, delay = _delay_loop(draw)
    K = draw(_logu(1e-3, 1.0)) * fo.marginal_gain(L, delay=delay).K_m
    est = _run(fo.stability.gain_crossover_estimate, L, K, delay=delay)
    assert abs(K * _tf_at(L, est.w_gc)[0]) == pytest.approx(1.0, rel=1e-6)
    assert est.w_gc_eq15 == pytest.approx(est.w_pc * math.sqrt(K / est.K_m))


# ---- the alpha search of eq. 16 ----

_MOTOR, _PI = fo.dc_motor(), fo.paper.cases.dc_motor_controller()


def _shaped_ref(alpha, w, inverse=True):
    s = 1j * w
    lead = (s + alpha) / (alpha * s + 1) / (alpha if inverse else 1.0)
    return lead * _tf_at(_PI, w) * _tf_at(_MOTOR, w)


@invariant("shaped_loop", "characteristic_polynomial", "alpha_search", "paper_routh_rows",
           examples=4)
def _inv_alpha_search(draw, name):
    alpha = draw(_logu(1e-3, 1e3))
    inverse = draw(st.booleans())
    if name == "shaped_loop":
        w = np.array([1e-3, 1.0, 1e3])
        L = _run(fo.alphasearch.shaped_loop, _MOTOR, _PI, alpha, include_inverse_alpha=inverse)
        assert np.allclose(_tf_at(L, w), _shaped_ref(alpha, w, inverse), rtol=1e-9)
    elif name == "characteristic_polynomial":
        # its roots are the closed-loop poles of K L (numpy roots of den + K num)
        K = draw(_logu(1e-2, 1e3))
        P = _run(fo.alphasearch.characteristic_polynomial, _MOTOR, _PI,
                 include_inverse_alpha=inverse,
                 K=K, alpha=alpha)
        L = fo.alphasearch.shaped_loop(_MOTOR, _PI, alpha, include_inverse_alpha=inverse)
        got = np.array([float(c) for c in P.all_coeffs()])
        num, den = (np.asarray(x[0][0], dtype=float) for x in (L.num, L.den))
        ref = np.polyadd(den, K * num)
        assert len(got) == len(ref)
        assert np.allclose(got / got[0], ref / ref[0], rtol=1e-9, atol=1e-12 * np.max(
            np.abs(ref / ref[0])))
    elif name == "alpha_search":
        res = _run(fo.alpha_search, _MOTOR, _PI, [alpha], include_inverse_alpha=inverse)
        ref = fo.marginal_gain(fo.alphasearch.shaped_loop(_MOTOR, _PI, alpha,
                                                          include_inverse_alpha=inverse))
        assert res.K_m[0] == pytest.approx(ref.K_m, rel=1e-6, nan_ok=True)
        if 0 < ref.K_m < math.inf:
            L = fo.alphasearch.shaped_loop(_MOTOR, _PI, alpha, include_inverse_alpha=inverse)
            assert _stable_at(L, 0, 0.99 * res.K_m[0]) != _stable_at(L, 0, 1.01 * res.K_m[0])
    else:
        # the printed s^4 and s^3 rows are the even and odd coefficients of eq. 16's
        # polynomial (up to one common factor)
        rows = _run(fo.alphasearch.paper_routh_rows, K=_K, alpha=_X)
        P = fo.alphasearch.characteristic_polynomial(_MOTOR, _PI, include_inverse_alpha=False, K=_K,
                                         alpha=_X)
        c = P.all_coeffs()
        assert P.degree() == 4
        ratio = sp.simplify(rows[4][0] / c[0])
        for got, want in zip((*rows[4], *rows[3]), (c[0], c[2], c[4], c[1], c[3], 0),
                             strict=True):
            assert sp.simplify(got - ratio * want) == 0, (got, want, ratio)


# ---- rational approximations of s^q ----

#: Phase error at the band centre, in degrees per unit |q|, for orders 3-4 (Carlson 2-3)
#: over a band two decades either side: Oustaloup's is documented (the edge error,
#: |q| 0.57 deg two decades inside each edge, from both edges at the centre: 1.15 |q|, and a
#: ripple that is small at 2-4 pairs per decade); the others are the measured envelope over
#: q in (-1, 1) and centres 1e-4..1e4 rad/s
#: (Matsuda interpolates on the real axis and the refined filter is fitted at the edges,
#: so neither is exact at the centre).
_CENTRE_TOL = {"carlson": 0.5, "oustaloup": 1.2, "refined-oustaloup": 16.0, "matsuda": 20.0,
               "cfe": 1.0}


@invariant("approximate", "approximation_zpk", "oustaloup", "oustaloup_zpk",
           "approximation_error")
def _inv_approximations(draw, name):
    # stable and minimum phase, poles and zeros in the open left half-plane (documented for
    # all five, with the refined filter's one root at s = 0), at every order (Matsuda's
    # right-half-plane pairs appeared from order 7), phase at the band centre within the
    # tolerance above of q 90 deg, gain there |j w_c|^q
    oust = name.startswith("oustaloup")
    method = "oustaloup" if oust else draw(st.sampled_from(fo.APPROXIMATION_METHODS))
    q = float(draw(_QFRAC)) if method == "carlson" else draw(
        st.floats(-0.99, 0.99).filter(lambda x: abs(x) > 0.01))
    top = {"carlson": 3, "matsuda": 12, "cfe": 12}.get(method, 30 if oust else 40)
    if name in ("approximate", "oustaloup", "approximation_error"):
        top = min(top, 4 if name == "oustaloup" else 8)  # expanded or evaluated systems
    order = draw(st.integers(2, 3) if method == "carlson" else st.integers(3, max(3, top)))
    wc = draw(_logu(1e-4, 1e4))
    band = (wc / 100, wc * 100)
    if name == "approximation_error":
        H = fo.approximate(q, method=method, band=band, order=order)
        inner = (wc / 10, wc * 10)
        err = _run(fo.approximation_error, q, H, band=inner, points=201)
        w = np.geomspace(*inner, 201)
        e = _at(H, w) / (1j * w) ** q
        assert err.phase_deg == pytest.approx(np.max(np.abs(_deg(e))), rel=1e-6, abs=1e-9)
        assert err.gain_db == pytest.approx(np.max(np.abs(20 * np.log10(np.abs(e)))),
                                            rel=1e-6, abs=1e-9)
        return
    if oust:
        f = fo.approximations.oustaloup if name == "oustaloup" else fo.approximations.oustaloup_zpk
        out = _run(f, q, w_low=band[0], w_high=band[1], order=order)
    else:
        f = fo.approximate if name == "approximate" else fo.approximation_zpk
        out = _run(f, q, method=method, band=band, order=order)
    if name in ("approximate", "oustaloup"):
        poles, zeros = _poles_zeros(out)
        h = _at(out, wc)[0]
    else:
        poles, zeros = np.asarray(out.poles), np.asarray(out.zeros)
        s = 1j * wc
        # paired in order of magnitude: 61 roots near 1e6 overflow a product of zeros alone
        zs, ps = (r[np.argsort(np.abs(r))] for r in (zeros, poles))
        h = out.gain * np.prod((s - zs) / (s - ps))
    scale = max(1.0, np.max(np.abs(poles)))
    origin = np.abs(poles) == 0
    if method == "refined-oustaloup" and q < 0:  # documented: one pole at the origin
        assert np.sum(origin) == 1, poles
        poles = poles[~origin]
    if method == "refined-oustaloup" and q > 0:  # documented: one zero at the origin
        at0 = np.abs(zeros) <= 1e-9 * scale
        assert np.sum(at0) == 1, zeros
        zeros = zeros[~at0]
    assert np.all(poles.real < 0), poles
    assert np.all(zeros.real < 0), zeros
    if oust:
        assert len(poles) == len(zeros) == 2 * order + 1
        assert np.all(np.abs(poles.imag) == 0) and np.all(np.abs(zeros.imag) == 0)
    assert abs(_deg(h) - 90 * q) <= _CENTRE_TOL[method] * abs(q), (method, q, order, _deg(h))
    if method != "refined-oustaloup":  # documented: (d/b)^q below |s^q| in mid-band
        assert 20 * math.log10(abs(h) / wc**q) == pytest.approx(0.0, abs=0.5)


# ---- flat-phase design ----

@invariant("single_stage_shaper", "shaper_reachable", examples=6)
def _inv_single_stage(draw, name):
    # the stage solves q atan(1/u) = phase and q u/(1 + u^2) = -slope (the slope of
    # (j w + u)^q at w = 1, rad per neper), with |q| <= q_max; reachable with one stage
    # exactly when the closed form has a solution
    sigma = draw(st.floats(-2.0, 2.0))
    # delta = 0 is left out: no shaper is needed, which shaper_reachable calls reachable and
    # single_stage_shaper (a stage with q != 0) calls None
    delta = draw(st.floats(-3.0, 3.0).filter(lambda d: abs(d) > 1e-9))
    q_max = draw(st.floats(0.05, 1.0))
    stage = _run(fo.design.single_stage_shaper, sigma, delta, q_max=q_max)
    if name == "shaper_reachable":
        reach = _run(fo.design.shaper_reachable, sigma, delta, stages=1, q_max=q_max)
        assert np.asarray(reach).dtype == bool
        assert bool(np.all(reach)) == (stage is not None), (sigma, delta, stage, reach)
        return
    if stage is None:
        reject()
    q, u = stage.q, stage.a
    assert abs(q) <= q_max * (1 + 1e-12) and u >= 0
    h = fo.fractional.fractional_response(q, [1.0], a=u)[0]
    assert np.angle(h) == pytest.approx(delta, abs=1e-9)
    assert q * u / (1 + u * u) == pytest.approx(-sigma, abs=1e-9)


@invariant("shaper_targets", "flat_phase", examples=3)
def _inv_flat_phase(draw, name):
    wgc = draw(_logu(0.05, 2.0))
    pm = draw(st.floats(30.0, 80.0))
    base = _tf_at(_PI, [wgc])[0] * _tf_at(_MOTOR, [wgc])[0]
    if name == "shaper_targets":
        t = _run(fo.design.shaper_targets, _MOTOR, _PI, wgc=wgc, pm_deg=pm)
        # independent: central difference of the numpy phase in ln w
        h = 1e-5
        ph = np.unwrap(np.angle(_tf_at(_PI, wgc * np.exp([-h, h])) *
                                _tf_at(_MOTOR, wgc * np.exp([-h, h]))))
        assert t.base_slope == pytest.approx((ph[1] - ph[0]) / (2 * h), abs=1e-6)
        assert math.radians(t.base_pm_deg - 180) == pytest.approx(
            np.angle(base) + 2 * math.pi * round((math.radians(t.base_pm_deg - 180)
                                                  - np.angle(base)) / (2 * math.pi)))
        assert math.degrees(t.phase_change_rad) == pytest.approx(pm - t.base_pm_deg)
        return
    d = _run(fo.flat_phase, _MOTOR, _PI, wgc=wgc, pm_deg=pm, spread=False)
    if not d.met:
        reject()
    # a met design: unit gain, the target margin and a zero slope at wgc, on its own loop
    g = d.loop.response(np.array([wgc]))[0]  # d.loop includes the gain d.K
    assert abs(g) == pytest.approx(1.0, rel=1e-4)
    assert fo.phase_margin_deg(d.loop, wgc) == pytest.approx(pm, abs=1e-3)
    assert fo.phase_slope(d.loop, [wgc])[0] == pytest.approx(0.0, abs=1e-5)


# ---- fractional PID ----

def _fopid_ref(Kp, Ki, lam, Kd, mu, w):
    s = 1j * w
    return (Kp + Ki * s ** (-lam) + Kd * s ** mu) * _tf_at(_PLANT2, w)


@invariant("FopidFactor", "fopid_loop")
def _inv_fopid_loop(draw, name):
    Kp, Ki, Kd = (draw(_logu(1e-3, 1e3)) for _ in range(3))
    lam, mu = draw(st.floats(0.01, 1.99)), draw(st.floats(0.01, 1.99))
    w = np.array(draw(st.lists(_logu(1e-3, 1e3), min_size=1, max_size=3)))
    loop = (fo.fractional.exact_loop(_PLANT2) * _run(fo.FopidFactor, Kp, Ki, lam, Kd, mu)
            if name == "FopidFactor" else _run(fo.fopid.fopid_loop, _PLANT2, Kp, Ki, lam, Kd, mu))
    assert np.allclose(loop.response(w), _fopid_ref(Kp, Ki, lam, Kd, mu, w), rtol=1e-9)


@invariant("OffsetFactor", "ZpkFactor")
def _inv_offset_zpk(draw, name):
    # the factor's value on the axis is its closed form, and its phase the angle up to turns
    w = np.array(draw(st.lists(_logu(1e-3, 1e3), min_size=1, max_size=3)))
    s = 1j * w
    if name == "OffsetFactor":
        q, a = draw(st.floats(-1.99, 1.99).filter(lambda x: abs(x) > 1e-3)), draw(_logu(1e-3, 1e3))
        K, p = draw(_logu(1e-3, 1e3)), draw(st.sampled_from([1, -1]))
        f = _run(fo.OffsetFactor, q, a, K=K, power=p)
        ref = (K * (s ** q + a)) ** p
    else:
        z, pole = -draw(_logu(1e-3, 1e3)), -draw(_logu(1e-3, 1e3))
        k = draw(st.floats(-1e3, 1e3).filter(lambda x: abs(x) > 1e-3))
        f = _run(fo.ZpkFactor, [z], [pole], k)
        ref = k * (s - z) / (s - pole)
    assert np.allclose(f.at(s), ref, rtol=1e-9)
    turns = (f.phase_rad(w) - np.angle(ref)) / (2 * np.pi)
    assert np.allclose(turns, np.round(turns), atol=1e-9)


def _meets_crossover(design, wgc, pm):
    h = design.loop.response(np.array([wgc]))[0]
    assert abs(h) == pytest.approx(1.0, rel=1e-6)  # condition 1: unit gain at wgc
    assert fo.phase_margin_deg(design.loop, wgc) == pytest.approx(pm, abs=1e-6)  # cond. 2


@invariant("pid_tuning", "monje_tuning", "fopid_controller", examples=3)
def _inv_tuning(draw, name):
    wgc = draw(_logu(0.1, 3.0))
    pm = draw(st.floats(30.0, 80.0))
    if name == "pid_tuning":
        flat = draw(st.booleans())
        d = _run(fo.pid_tuning, _PLANT2, wgc=wgc, pm_deg=pm, flat=flat)
        _meets_crossover(d, wgc, pm)
        assert min(d.Kp, d.Ki, d.Kd) >= 0 and (d.lam, d.mu) == (1.0, 1.0)
        if flat:  # condition 3: the phase is flat at wgc
            assert fo.phase_slope(d.loop, [wgc])[0] == pytest.approx(0.0, abs=1e-8)
        return
    d = _run(fo.monje_tuning, _PLANT2, wgc=wgc, pm_deg=pm, A_db=-5.0, B_db=-10.0, grid=11)
    _meets_crossover(d, wgc, pm)  # conditions 1-3 hold even when met is False
    if name == "monje_tuning":
        assert fo.phase_slope(d.loop, [wgc])[0] == pytest.approx(0.0, abs=1e-6)
        return
    # the rational realisation is stable and close to the exact controller at wgc
    order = draw(st.integers(3, 4))
    C = _run(fo.fopid.fopid_controller, d, order=order, band=(wgc / 100, wgc * 100))
    assert np.all(_poles_zeros(C)[0].real < 0)
    exact = d.Kp + d.Ki * (1j * wgc) ** (-d.lam) + d.Kd * (1j * wgc) ** d.mu
    assert _at(C, wgc)[0] == pytest.approx(exact, rel=0.05)


# ---- time responses and stability of exact fractional loops ----

@invariant("loop_stable", "rhp_zero_count", "stable")
def _inv_loop_stable(draw, name):
    # for a rational loop, against numpy's roots of den + K num
    L = _l3(draw)
    K = draw(st.one_of(_logu(1e-3, 1e3), st.floats(-10.0, -1e-3)))
    roots = _closed_loop_roots(L, K)
    if np.any(np.abs(roots.real) < 1e-6):
        reject()
    n_rhp = int(np.sum(roots.real > 0))
    if name == "loop_stable":
        r = _run(fo.matignon.loop_stable, fo.fractional.exact_loop(L), K=K)
        assert r.stable == (n_rhp == 0) and r.rhp_poles == n_rhp and r.open_loop_rhp_poles == 0
    elif name == "stable":  # the Routh array, and the argument principle with a tiny delay
        r = _run(fo.stable, L, K=K)
        assert r == fo.Stability(n_rhp == 0, n_rhp, "routh")
    else:
        assert _run(fo.timeresponse.rhp_zero_count, fo.fractional.exact_loop(L), K=K) == n_rhp


@invariant("matignon_stable")
def _inv_matignon(draw, name):
    # q = 1: the ordinary Hurwitz test (numpy roots); any q: the poles solve the equation
    q = draw(st.one_of(st.just(1.0), st.floats(0.05, 1.95)))
    coeffs = [draw(st.floats(-10.0, 10.0).filter(lambda c: abs(c) > 1e-2)) for _ in
              range(draw(st.integers(2, 5)))]
    lam = np.roots(coeffs[::-1])
    args = np.abs(np.angle(lam))
    if np.any(np.abs(args - q * np.pi / 2) < 1e-6):
        reject()
    r = _run(fo.matignon.matignon_stable, coeffs, q)
    assert r.stable == bool(np.all(args > q * np.pi / 2))
    if q == 1.0:  # s = lambda: every root is a pole (the real ones were dropped)
        assert r.stable == (_n_rhp(coeffs[::-1]) == 0 and np.all(np.abs(lam.real) > 0))
        np.testing.assert_allclose(np.sort_complex(r.poles), np.sort_complex(lam), atol=1e-9)
    for p in np.atleast_1d(r.poles):
        val = sum(c * np.exp(k * q * np.log(p)) for k, c in enumerate(coeffs))
        assert abs(val) <= 1e-6 * sum(abs(c) * abs(p) ** (k * q) for k, c in enumerate(coeffs))


# ---- realisations ----

@invariant("realise", "realise_loop", examples=4)
def _inv_realise(draw, name):
    # the realised loop is stable where the exact factor is, and its phase at the band
    # centre is the exact loop's within the realisation's own reported error
    q = float(draw(st.sampled_from([Fraction(1, 2), Fraction(-1, 2), Fraction(1, 3),
                                    Fraction(-2, 3)])))
    wc = draw(_logu(1e-2, 1e2))
    loop = fo.fractional.exact_loop(_LAG, fo.FractionalFactor(q))
    if name == "realise":
        n = draw(st.integers(1, 2))
        r = _run(fo.realise, loop, n, band=(wc / 10, wc * 10))
        sys = r.system
        err = r.max_phase_error_deg
        # the two errors are finite, and they are the largest |phase| and |20 log10| of the
        # ratio realised / exact on realise's 400-point grid, the exact loop 1/(s + 1) s^q
        # written out here on the principal branch
        assert math.isfinite(err) and math.isfinite(r.max_gain_error_db)
        w = np.logspace(math.log10(wc / 10), math.log10(wc * 10), 400)
        ratio = _at(sys, w) / ((1j * w) ** q / (1j * w + 1.0))
        assert err == pytest.approx(float(np.max(np.abs(_deg(ratio)))), abs=1e-6)
        assert r.max_gain_error_db == pytest.approx(
            float(np.max(np.abs(20 * np.log10(np.abs(ratio))))), abs=1e-6)
    else:
        method = draw(st.sampled_from(["oustaloup", "cfe", "matsuda"]))
        rl = _run(fo.paper.robustness.realise_loop, loop, method=method, order=3, wgc=wc)
        sys = rl.system
        err = _CENTRE_TOL[method] * abs(q) + 1.0
    assert np.all(_poles_zeros(sys)[0].real < 0)
    got = _deg(_at(sys, wc)[0])
    want = loop.phase_deg(np.array([wc]))[0]
    assert abs((got - want + 180) % 360 - 180) <= err + 1e-6, (got, want, err)


@invariant("overshoot_spread", examples=3)
def _inv_overshoot_spread(draw, name):
    # the spread is max - min of the overshoots; every overshoot >= 0; each one is
    # step_metrics of closed_loop_step at that gain
    g = sorted(draw(st.lists(_logu(0.2, 0.9), min_size=2, max_size=3)))
    delay = draw(_logu(0.05, 1.0))
    r = _run(fo.isodamping.overshoot_spread, _LAG, g, delay=delay, t_final=30.0, dt=delay / 20)
    o = np.asarray(r.overshoot_pct)
    assert np.all(o >= 0) and r.spread_pct == pytest.approx(np.max(o) - np.min(o))
    s = fo.simulate.closed_loop_step(_LAG, K=g[0], delay=delay, t_final=30.0, dt=delay / 20)
    m = fo.isodamping.step_metrics(s.t, s.y, g[0] / (1 + g[0]), y_left=s.y_left)
    assert o[0] == pytest.approx(m.overshoot_pct, abs=1e-6)


@invariant("loop_metrics", examples=1)
def _inv_loop_metrics(draw, name):
    gain = draw(_logu(0.1, 10.0))
    r = _run(fo.paper.robustness.loop_metrics, _FLOOP, gain=gain, n_points=200)
    assert abs(gain * _FLOOP.response(np.array([r.wgc]))[0]) == pytest.approx(1.0, rel=1e-6)
    assert r.slope_deg_per_decade == pytest.approx(
        fo.isodamping.phase_slope_deg_per_decade(_FLOOP, [r.wgc])[0], rel=1e-6)
    # each spread is max - min of the overshoots over its gain range (0.8x-1.2x, 0.5x-2x),
    # read as loop_metrics reads them: finite, and at least the difference between the
    # overshoots at the two ends of the range
    assert math.isfinite(r.spread_paper_pct) and math.isfinite(r.spread_wide_pct)
    from fotools.isodamping import simulation_horizon

    t_final = simulation_horizon(r.wgc)

    def overshoot(k):
        T = min(t_final, 20.0 / r.wgc)
        while True:
            t = np.linspace(0.0, T, 200)
            m = fo.isodamping.step_metrics(t, fo.timeresponse.fractional_step(_FLOOP, K=k, t=t).y,
                                           1.0)
            if m.peak_time < 0.75 * T or T >= t_final:
                return m.overshoot_pct
            T = t_final

    ends = {"paper": (0.8, 1.2), "wide": (0.5, 2.0)}
    for which, spread in (("paper", r.spread_paper_pct), ("wide", r.spread_wide_pct)):
        lo, hi = ends[which]
        assert spread >= abs(overshoot(hi * gain) - overshoot(lo * gain)) - 1e-9, which


@invariant("verdict_robustness", "robustness_note", examples=1)
def _inv_robustness(draw, name):
    # eq24 only: eq21 takes another 6 s (verdict_robustness is cached per claim)
    # about 6 s once, then cached: outside the hang detector
    fo.paper.robustness.verdict_robustness("eq24")
    r = _run(fo.paper.robustness.verdict_robustness, "eq24")
    assert len(r.realisations) == 10
    assert all(math.isfinite(m.phase_error_deg) and math.isfinite(m.gain_error_db)
               for m in r.realisations)
    # the exact loop is its own reference: zero error (loop_metrics' documented value)
    assert (r.exact.phase_error_deg, r.exact.gain_error_db) == (0.0, 0.0)
    assert r.flat_robust in (True, False) and r.iso_robust in (True, False)
    note = _run(fo.paper.robustness.robustness_note, "eq24")
    assert ("robust" in note) and (("depends" in note) != (r.flat_robust and r.iso_robust))


# ---- the table is complete, and every invariant holds ----

def test_every_public_name_has_an_invariant_or_a_reason():
    names = set(PUBLIC)
    both = set(INVARIANTS) & set(NOTHING_TO_CHECK)
    assert not both, f"listed both with an invariant and with nothing to check: {sorted(both)}"
    missing = names - set(INVARIANTS) - set(NOTHING_TO_CHECK)
    assert not missing, f"add an invariant (or a reason) for: {sorted(missing)}"
    stale = (set(INVARIANTS) | set(NOTHING_TO_CHECK)) - names
    assert not stale, f"not public names: {sorted(stale)}"
    assert all(len(reason) > 10 for reason in NOTHING_TO_CHECK.values())
    for name in NOTHING_TO_CHECK:  # only modules, constants and classes
        obj = PUBLIC[name]
        assert inspect.ismodule(obj) or isinstance(obj, type | str | int | tuple), name


@pytest.mark.parametrize("name", sorted(INVARIANTS))
def test_documented_invariant_holds_on_extreme_valid_calls(name):
    check, examples = INVARIANTS[name]

    @settings(PROFILE, max_examples=examples)
    @given(data=st.data())
    def run(data):
        check(data.draw, name)

    run()
