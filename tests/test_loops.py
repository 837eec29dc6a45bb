"""The loop model (fotools.loops): one Loop, a product of factors that each say the same things.

References: each factor's value is checked against its closed form evaluated with Python's
own complex arithmetic (``**`` on the principal branch, not the library's code), on the
imaginary axis and off it; the analytic log-derivative against a central difference of
``log L`` in ``ln w`` (and in complex ``s``); the behaviour at infinity against the factor
evaluated at |s| = 1e8; scaling against the unscaled response times the gain.
"""

import ast
import math
import warnings
from pathlib import Path

import control as ct
import numpy as np
import pytest

import fotools as fo
from fotools import loops
from fotools.approximations import approximant

S = ct.tf("s")
BASE = fo.fractional.exact_loop(ct.tf([2.0], [1.0, 3.0]), delay=0.2)  # 2 e^{-0.2 s}/(s + 3)
W = np.array([0.05, 0.3, 1.0, 2.5, 17.0])
#: points off the imaginary axis, in the right half-plane and the left (away from cuts)
Z = np.array([0.7 + 0.4j, 3.0 - 2.0j, -0.5 + 1.5j, -2.0 - 0.3j, 0.01 + 9.0j])


def _base(s):
    return 2.0 / (s + 3.0) * np.exp(-0.2 * s)


#: name -> (factor, closed form F(s) by plain complex arithmetic)
FACTORS = {
    "FractionalFactor": (fo.FractionalFactor(-0.4, a=0.5), lambda s: (s + 0.5) ** -0.4),
    "FractionalFactor, K < 0": (fo.FractionalFactor(0.7, K=-1.5), lambda s: -1.5 * s ** 0.7),
    "OffsetFactor, eq. 24": (fo.OffsetFactor(0.66, 1.0, K=2.0, power=-1),
                             lambda s: 1 / (2.0 * (s ** 0.66 + 1.0))),
    "OffsetFactor, stage": (fo.OffsetFactor(-0.3, 2.0), lambda s: s ** -0.3 + 2.0),
    "OffsetFactor, a = 0, q < 0": (fo.OffsetFactor(-0.5, 0.0, power=-1), lambda s: 1 / s ** -0.5),
    "ZpkFactor": (fo.ZpkFactor([-1.0], [-4.0 + 1j, -4.0 - 1j], 5.0),
                  lambda s: 5.0 * (s + 1.0) / ((s + 4.0 - 1j) * (s + 4.0 + 1j))),
    "FopidFactor": (fo.FopidFactor(1.0, 0.5, 0.6, 0.2, 0.4),
                    lambda s: 1.0 + 0.5 * s ** -0.6 + 0.2 * s ** 0.4),
    "FopidFactor, mu = 0": (fo.FopidFactor(1.0, 0.5, 0.6, 0.2, 0.0),
                            lambda s: 1.0 + 0.5 * s ** -0.6 + 0.2),
}


def _loop(name):
    factor, ref = FACTORS[name]
    return BASE * factor, (lambda s: _base(s) * ref(s))


def test_every_factor_class_of_the_module_is_exercised():
    classes = {n for n in loops.__all__ if isinstance(getattr(loops, n), type)}
    assert classes - {"Loop", "Factor"} == {type(f).__name__ for f, _ in FACTORS.values()}


@pytest.mark.parametrize("name", sorted(FACTORS))
def test_response_against_its_closed_form(name):
    loop, ref = _loop(name)
    assert isinstance(loop, fo.Loop) and loop.delay == 0.2
    expected = ref(1j * W)
    np.testing.assert_allclose(loop.response(W), expected, rtol=1e-13)
    np.testing.assert_allclose(loop.magnitude(W), np.abs(expected), rtol=1e-13)


@pytest.mark.parametrize("name", sorted(FACTORS))
def test_value_off_the_axis_against_its_closed_form(name):
    loop, ref = _loop(name)
    np.testing.assert_allclose(loop(Z), ref(Z), rtol=1e-12)
    np.testing.assert_allclose(fo.timeresponse.loop_at(loop, Z), ref(Z), rtol=1e-12)
    np.testing.assert_allclose(loop(Z, with_delay=False), ref(Z) * np.exp(0.2 * Z), rtol=1e-12)


@pytest.mark.parametrize("name", sorted(FACTORS))
def test_phase_is_the_angle_of_the_response_up_to_whole_turns(name):
    loop, ref = _loop(name)
    turns = (loop.phase_rad(W) - np.angle(ref(1j * W))) / (2 * np.pi)
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-12)
    np.testing.assert_allclose(loop.phase_deg(W), np.degrees(loop.phase_rad(W)), rtol=1e-15)


@pytest.mark.parametrize("name", sorted(FACTORS))
def test_phase_is_continuous_on_a_fine_grid(name):
    loop, _ = _loop(name)
    w = np.geomspace(1e-4, 1e4, 4001)
    base = BASE.phase_rad(w)  # the delay's lag is linear in w: compare what the factor adds
    assert np.max(np.abs(np.diff(loop.phase_rad(w) - base))) < 0.05


@pytest.mark.parametrize("name", sorted(FACTORS))
def test_log_derivative_against_a_central_difference(name):
    loop, ref = _loop(name)
    h = 1e-5  # step in ln w; the difference errs by O(h^2) ~ 1e-10 relative
    for w in W:
        lo, hi = ref(1j * w * math.exp(-h)), ref(1j * w * math.exp(h))
        fd = np.log(hi / lo) / (2 * h)  # log of the ratio: no branch of log L is crossed
        assert loop.log_derivative(w)[0] == pytest.approx(fd, rel=1e-8, abs=1e-9)
    for s in Z:  # d ln L/ds off the axis, without the delay's -0.2
        fd = np.log(ref(s + 1e-6) / ref(s - 1e-6)) / 2e-6 + 0.2
        assert loop.dlog_ds(s) == pytest.approx(fd, rel=1e-7, abs=1e-8)


@pytest.mark.parametrize("name", sorted(FACTORS))
def test_behaviour_at_infinity_matches_the_factor_far_out(name):
    factor, ref = FACTORS[name]
    s = 1e20 * np.exp(0.3j)
    rho, c = factor.relative_degree, factor.leading_gain
    assert abs(ref(s) * s ** rho / c - 1) < 1e-3, (rho, c)
    loop = BASE * factor
    assert loop.relative_degree() == pytest.approx(1.0 + rho)
    assert loop.leading_gain() == pytest.approx(2.0 * c)


def test_the_offset_factor_with_a_0_and_q_below_0_has_the_right_degree():
    # 1/(s^-0.5 + 0) = s^0.5: relative degree -0.5 and leading gain 1 (before the redesign
    # it was given relative degree 0 and its leading gain divided by a = 0)
    f = fo.OffsetFactor(-0.5, 0.0, power=-1)
    assert f.relative_degree == -0.5 and f.leading_gain == 1.0
    with pytest.raises(ValueError, match="loop must be proper .* relative degree -0.5"):
        fo.Loop(factors=(f,)).high_frequency_gain()


@pytest.mark.parametrize("name", sorted(FACTORS))
@pytest.mark.parametrize("gain", [3.5, 0.02, -2.0])
def test_scaling_multiplies_the_response_and_keeps_the_slopes(name, gain):
    loop, _ = _loop(name)
    scaled = loop.scaled(gain)
    assert isinstance(scaled, fo.Loop) and scaled.factors == loop.factors
    np.testing.assert_allclose(scaled.response(W), gain * loop.response(W), rtol=1e-13)
    np.testing.assert_allclose(scaled.log_derivative(W), loop.log_derivative(W), rtol=1e-12)
    turns = (scaled.phase_rad(W) - loop.phase_rad(W) - (np.pi if gain < 0 else 0.0)) / (2 * np.pi)
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-12)
    assert scaled.delay == loop.delay


def test_scaling_refuses_a_zero_or_non_numeric_gain():
    loop, _ = _loop("FractionalFactor")
    with pytest.raises(ValueError, match="gain must not be 0"):
        loop.scaled(0.0)
    with pytest.raises(TypeError, match="gain"):
        loop.scaled("2")


def test_a_loop_times_a_number_is_its_scaling_and_products_collect_factors():
    loop, _ = _loop("FractionalFactor")
    a, b = loop * 3.0, loop.scaled(3.0)
    np.testing.assert_array_equal(a.num, b.num)
    np.testing.assert_array_equal(a.den, b.den)
    assert a.factors == b.factors and a.delay == b.delay
    both = loop * fo.fractional.exact_loop(1 / S, fo.FractionalFactor(0.5), delay=0.3)
    assert len(both.factors) == 2 and both.delay == pytest.approx(0.5)
    np.testing.assert_allclose(both.response(W), loop.response(W) * (1j * W) ** -0.5
                               * np.exp(-0.3j * W), rtol=1e-13)


@pytest.mark.parametrize("name", sorted(FACTORS))
def test_frd_holds_the_response_on_the_sorted_grid(name):
    loop, _ = _loop(name)
    data = loop.frd(W[::-1])
    assert isinstance(data, ct.FrequencyResponseData)
    np.testing.assert_allclose(data.omega, W)
    np.testing.assert_allclose(np.asarray(data.frdata).reshape(-1), loop.response(W), rtol=1e-14)


class _Integrator(fo.Factor):
    """A factor written outside the package: 1/s."""

    relative_degree = 1.0
    leading_gain = 1.0

    def at(self, s):
        return 1.0 / np.asarray(s, dtype=complex)

    def dlog(self, s):
        return -np.ones(np.shape(s), dtype=complex)

    def phase_rad(self, w):
        return np.full(np.shape(np.atleast_1d(w)), -np.pi / 2)


def test_a_factor_written_outside_the_package_is_measured_stepped_and_tested():
    # K/s: crossover K, 90 deg of margin, closed loop 1 - exp(-K t), stable at every K > 0
    loop = fo.Loop(factors=(_Integrator(),)).scaled(2.0)
    np.testing.assert_allclose(fo.gain_crossover(loop.scaled(3.0)), [6.0], rtol=1e-12)
    assert fo.phase_margin_deg(loop, 2.0) == pytest.approx(90.0, abs=1e-12)
    assert fo.phase_slope(loop, 1.0)[0] == 0.0
    t = np.array([0.1, 0.5, 2.0])
    y = fo.timeresponse.fractional_step(loop, t=t).y
    np.testing.assert_allclose(y, 1 - np.exp(-2.0 * t), atol=1e-8)
    assert fo.matignon.loop_stable(loop).stable
    report = fo.measure(loop)
    assert report.wgc == pytest.approx(2.0) and report.pm_deg == pytest.approx(90.0)


@pytest.mark.parametrize("bad", ["1/s", 3.0, None, np.array([1.0, 2.0]), object()])
def test_a_non_loop_is_refused_by_name_with_its_type(bad):
    kind = type(bad).__name__
    pattern = rf"must be a fotools\.Loop, a factor, .* got {kind}$"
    with pytest.raises(TypeError, match="^L " + pattern):
        fo.phase_slope(bad, 1.0)
    with pytest.raises(TypeError, match="^L " + pattern):
        fo.flat_band(bad, 1.0, 2.0)
    with pytest.raises(TypeError, match="^loop " + pattern):
        fo.paper.robustness.loop_metrics(bad, gain=1.0)
    with pytest.raises(TypeError, match="^loop " + pattern):
        fo.measure(bad)


def test_as_loop_reads_every_kind_of_loop():
    G = 4 / (S * (S + 1))
    w = np.array([0.5, 2.0])
    for given in (G, ct.ss(G)):
        loop = fo.as_loop(given)
        assert isinstance(loop, fo.Loop) and loop.is_rational and loop.delay == 0.0
        np.testing.assert_allclose(loop.response(w), [complex(G(1j * x)) for x in w], rtol=1e-12)
    P = fo.foptd()
    loop = fo.as_loop(P)
    assert loop.delay == P.delay and loop.factors == ()
    np.testing.assert_allclose(loop.response(w), P.loop.response(w))
    f = fo.FractionalFactor(0.5)
    assert fo.as_loop(f).factors == (f,)
    same = fo.fractional.exact_loop(G)
    assert fo.as_loop(same) is same


def test_a_plant_with_dead_time_multiplies_into_a_loop():
    C = fo.pid(0.364, 0.22, 0.149)
    P = fo.foptd()
    loop = fo.fractional.exact_loop(C) * P
    ref = fo.paper.cases.foptd_loop("pid")
    np.testing.assert_allclose(loop.response(W), ref.response(W), rtol=1e-12)
    assert loop.delay == 1.0


def test_a_rational_loop_is_a_state_space_system_and_a_fractional_one_is_not():
    loop, _ = _loop("ZpkFactor")
    sys = loop.system
    w = np.array([0.3, 4.0])
    ref = [complex(sys(1j * x)) for x in w]
    np.testing.assert_allclose(ref, loop.response(w) * np.exp(0.2j * w), rtol=1e-12)
    with pytest.raises(ValueError, match=r"must be rational .* \(FractionalFactor\); realise"):
        _loop("FractionalFactor")[0].system  # noqa: B018


def test_approximated_keeps_the_rational_part_and_replaces_each_fractional_factor():
    loop = BASE * fo.FractionalFactor(-0.4, a=0.5) * fo.OffsetFactor(0.66, 1.0, power=-1)
    real = loop.approximated(approximant("oustaloup", order=10, decades=4.0), centre=1.0)
    assert real.is_rational and real.delay == loop.delay
    w = np.geomspace(0.3, 3.0, 9)  # half a decade around the operating points
    ratio = real.response(w) / loop.response(w)
    assert np.max(np.abs(np.degrees(np.angle(ratio)))) < 0.05
    assert np.max(np.abs(20 * np.log10(np.abs(ratio)))) < 0.005
    with pytest.raises(ValueError, match=r"factors\[0\]: a FopidFactor has no rational "):
        fo.paper.robustness.realise_loop(BASE * fo.FopidFactor(1.0, 0.5, 0.6, 0.2, 0.4),
                                         method="oustaloup",
                        order=3, wgc=1.0)


def test_off_axis_refuses_an_offset_factor_that_can_vanish_on_the_principal_sheet():
    loop = BASE * fo.OffsetFactor(1.5, 1.0)
    loop.response(W)  # on the axis it is fine
    with pytest.raises(ValueError, match=r"loop\.factors\[0\] \(OffsetFactor\): q must lie in "
                                         r"\(-1, 1\) .* got q=1\.5"):
        fo.timeresponse.fractional_step(loop, t=[1.0])


@pytest.mark.parametrize("kwargs, message", [
    ({"q": 0.0, "a": 1.0}, r"q must lie in \(-2, 2\) and not be 0, got 0"),
    ({"q": 5.0, "a": 1.0}, r"q must lie in \(-2, 2\) and not be 0, got 5"),
    ({"q": 0.5, "a": -3.0}, "a must be >= 0"),
    ({"q": 0.5, "a": 1.0, "power": 2}, "power must be 1 or -1, got 2"),
    ({"q": 0.5, "a": 1.0, "power": True}, "power must be 1 or -1, got True"),
    ({"q": 0.5, "a": 1.0, "K": 0.0}, "K must be > 0"),
])
def test_offset_factor_arguments_are_checked(kwargs, message):
    with pytest.raises(ValueError, match=message):
        fo.OffsetFactor(**kwargs)


def test_factors_are_checked_by_position():
    with pytest.raises(TypeError, match=r"factors\[1\] must be a FractionalFactor, "
                                        r"OffsetFactor, ZpkFactor or FopidFactor, got str"):
        fo.Loop(factors=(fo.FractionalFactor(0.5), "s^0.5"))
    with pytest.raises(ValueError, match="Kp, Ki and Kd must not all be 0"):
        fo.FopidFactor(0.0, 0.0, 0.5, 0.0, 0.5)
    with pytest.raises(ValueError, match="must be proper: got 2 zeros and 1 poles"):
        fo.ZpkFactor([-1.0, -2.0], [-3.0], 1.0)


@pytest.mark.parametrize("name, build, replacement", [
    ("ExactLoop", lambda c: c(BASE.rational, delay=0.2), "fotools.Loop"),
    ("OffsetShapedLoop", lambda c: c(BASE, 0.66, 1.0, 2.0), "fotools.OffsetFactor"),
    ("ZpkShapedLoop", lambda c: c(BASE, [-1.0], [-4.0 + 1j, -4.0 - 1j], 5.0),
     "fotools.ZpkFactor"),
    ("OffsetStagesLoop", lambda c: c(BASE, (fo.ShaperStage(-0.3, 2.0),)), "fotools.OffsetFactor"),
    ("FopidLoop", lambda c: c(BASE, 1.0, 0.5, 0.6, 0.2, 0.4), "fotools.FopidFactor"),
])
def test_a_retired_loop_class_warns_names_its_replacement_and_gives_the_same_loop(
        name, build, replacement):
    for home in (fo, loops):
        with pytest.warns(DeprecationWarning, match=rf"{name} is retired .* use .*{replacement}"):
            old = getattr(home, name)
        assert name not in fo.__all__ and name not in dir(fo)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            loop = build(old)
        assert isinstance(loop, fo.Loop)
    new = {"ExactLoop": BASE,
           "OffsetShapedLoop": _loop("OffsetFactor, eq. 24")[0],
           "ZpkShapedLoop": _loop("ZpkFactor")[0],
           "OffsetStagesLoop": _loop("OffsetFactor, stage")[0],
           "FopidLoop": _loop("FopidFactor")[0]}[name]
    np.testing.assert_allclose(loop.response(W), new.response(W), rtol=1e-14)


def test_an_unknown_name_is_still_an_attribute_error():
    with pytest.raises(AttributeError, match="module 'fotools' has no attribute 'NoSuchLoop'"):
        fo.NoSuchLoop  # noqa: B018


def test_the_loop_explorer_builds_its_loop_from_the_library():
    widgets = pytest.importorskip("fotools.widgets")
    w = widgets.LoopExplorer(fo.foptd(), fo.pid(0.364, 0.22, 0.149),
                             stages=[widgets.Stage(0.66, 1.0, "offset", -1)])
    loop = w.loop()
    assert loop.factors == (fo.OffsetFactor(0.66, 1.0, power=-1),)
    ref = fo.paper.cases.foptd_loop("exact")  # eq. 24's loop, built by the case study
    np.testing.assert_allclose(w.response(W), ref.response(W), rtol=1e-12)
    np.testing.assert_allclose(w.log_derivative(W), ref.log_derivative(W), rtol=1e-11)
    np.testing.assert_allclose(w.phase_rad(W), ref.phase_rad(W), rtol=1e-12)


#: the package's loop and factor types: only fotools/loops.py may test for them
_LOOP_TYPES = {"Loop", "Factor", "FractionalFactor", "OffsetFactor", "ZpkFactor", "FopidFactor",
               "DeadTimePlant", "ExactLoop", "OffsetShapedLoop", "ZpkShapedLoop",
               "OffsetStagesLoop", "FopidLoop"}


def _type_tests(tree):
    own = {n.name for n in ast.walk(tree) if isinstance(n, ast.ClassDef)}  # its own classes
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) in ("isinstance", "type"):
            for n in ast.walk(node):
                name = getattr(n, "id", None) or getattr(n, "attr", None)
                if name in _LOOP_TYPES - own:
                    yield node.lineno, name


def test_no_module_outside_the_loop_module_tests_a_loops_type():
    src = Path(fo.__file__).parent
    found = []
    for path in sorted(src.rglob("*.py")):
        if path.name == "loops.py" and path.parent == src:
            continue
        for line, name in _type_tests(ast.parse(path.read_text())):
            found.append(f"{path.relative_to(src)}:{line} tests for {name}")
    assert not found, found
