"""The loop model (fotools.loops): one protocol, one way to scale, every loop class behind it.

References: each loop's response is checked against its closed form evaluated with
Python's own complex arithmetic (``cmath``-style ``**`` on the principal branch, not the
library's code); the analytic log-derivative against a central difference of
``log L`` in ``ln w``; scaling against the unscaled response times the gain.
"""

import math

import control as ct
import numpy as np
import pytest

import fotools as fo
from fotools import loops

S = ct.tf("s")
BASE = fo.exact_loop(ct.tf([2.0], [1.0, 3.0]), delay=0.2)  # 2 e^{-0.2 s}/(s + 3)
W = np.array([0.05, 0.3, 1.0, 2.5, 17.0])


def _base(w):
    return 2.0 / (1j * w + 3.0) * np.exp(-0.2j * w)


#: name -> (loop, closed form of its response at one frequency, by plain complex arithmetic)
LOOPS = {
    "ExactLoop": (fo.exact_loop(BASE, fo.FractionalFactor(-0.4, a=0.5)),
                  lambda w: _base(w) * (1j * w + 0.5) ** -0.4),
    "OffsetShapedLoop": (loops.OffsetShapedLoop(BASE, 0.66, 1.0, 2.0),
                         lambda w: _base(w) / (2.0 * ((1j * w) ** 0.66 + 1.0))),
    "ZpkShapedLoop": (loops.ZpkShapedLoop(BASE, [-1.0], [-4.0 + 1j, -4.0 - 1j], 5.0),
                      lambda w: _base(w) * 5.0 * (1j * w + 1.0)
                      / ((1j * w + 4.0 - 1j) * (1j * w + 4.0 + 1j))),
    "OffsetStagesLoop": (loops.OffsetStagesLoop(BASE, (fo.ShaperStage(0.5, 1.0),
                                                       fo.ShaperStage(-0.3, 2.0))),
                         lambda w: _base(w) * ((1j * w) ** 0.5 + 1.0)
                         * ((1j * w) ** -0.3 + 2.0)),
    "FopidLoop": (loops.FopidLoop(BASE, 1.0, 0.5, 0.6, 0.2, 0.4),
                  lambda w: _base(w) * (1.0 + 0.5 * (1j * w) ** -0.6 + 0.2 * (1j * w) ** 0.4)),
}


def test_every_loop_class_of_the_module_is_listed():
    classes = {n for n in loops.__all__ if isinstance(getattr(loops, n), type)} - {"Loop"}
    assert classes | {"ExactLoop"} == set(LOOPS)


@pytest.mark.parametrize("name", sorted(LOOPS))
def test_every_loop_class_satisfies_the_protocol(name):
    loop, _ = LOOPS[name]
    assert isinstance(loop, fo.Loop)
    assert type(loop).__name__ == name
    assert loop.delay == 0.2  # the base loop's dead time, held by every derived loop


@pytest.mark.parametrize("name", sorted(LOOPS))
def test_response_against_its_closed_form(name):
    loop, ref = LOOPS[name]
    expected = np.array([ref(w) for w in W])
    np.testing.assert_allclose(loop.response(W), expected, rtol=1e-13)
    np.testing.assert_allclose(loop.magnitude(W), np.abs(expected), rtol=1e-13)


@pytest.mark.parametrize("name", sorted(LOOPS))
def test_phase_is_the_angle_of_the_response_up_to_whole_turns(name):
    loop, ref = LOOPS[name]
    expected = np.angle([ref(w) for w in W])
    turns = (loop.phase_rad(W) - expected) / (2 * np.pi)
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-12)
    np.testing.assert_allclose(loop.phase_deg(W), np.degrees(loop.phase_rad(W)), rtol=1e-15)


@pytest.mark.parametrize("name", sorted(LOOPS))
def test_log_derivative_against_a_central_difference(name):
    loop, ref = LOOPS[name]
    h = 1e-5  # step in ln w; the difference errs by O(h^2) ~ 1e-10 relative
    for w in W:
        lo, hi = ref(w * math.exp(-h)), ref(w * math.exp(h))
        # log of the ratio, so no branch of log L is crossed between the two points
        fd = np.log(hi / lo) / (2 * h)
        assert loop.log_derivative(w)[0] == pytest.approx(fd, rel=1e-8, abs=1e-9)


@pytest.mark.parametrize("name", sorted(LOOPS))
@pytest.mark.parametrize("gain", [3.5, 0.02, -2.0])
def test_scaling_multiplies_the_response_and_keeps_the_slopes(name, gain):
    loop, _ = LOOPS[name]
    scaled = loop.scaled(gain)
    assert type(scaled) is type(loop) and isinstance(scaled, fo.Loop)
    np.testing.assert_allclose(scaled.response(W), gain * loop.response(W), rtol=1e-13)
    np.testing.assert_allclose(scaled.log_derivative(W), loop.log_derivative(W), rtol=1e-12)
    turns = (scaled.phase_rad(W) - loop.phase_rad(W) - (np.pi if gain < 0 else 0.0)) / (2 * np.pi)
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-12)
    assert scaled.delay == loop.delay


@pytest.mark.parametrize("name", sorted(LOOPS))
def test_scaling_refuses_a_zero_or_non_numeric_gain(name):
    loop, _ = LOOPS[name]
    with pytest.raises(ValueError, match="gain must not be 0"):
        loop.scaled(0.0)
    with pytest.raises(TypeError, match="gain"):
        loop.scaled("2")


def test_exact_loop_times_a_number_is_its_scaling():
    loop, _ = LOOPS["ExactLoop"]
    a, b = loop * 3.0, loop.scaled(3.0)
    np.testing.assert_array_equal(a.rational.num[0][0], b.rational.num[0][0])
    np.testing.assert_array_equal(a.rational.den[0][0], b.rational.den[0][0])
    assert a.factors == b.factors and a.delay == b.delay


@pytest.mark.parametrize("name", sorted(LOOPS))
def test_frd_holds_the_response_on_the_sorted_grid(name):
    loop, _ = LOOPS[name]
    data = loop.frd(W[::-1])
    assert isinstance(data, ct.FrequencyResponseData)
    np.testing.assert_allclose(data.omega, W)
    np.testing.assert_allclose(np.asarray(data.frdata).reshape(-1), loop.response(W), rtol=1e-14)


class _Integrator(fo.Loop):
    """A loop written outside the package: K/s, crossover K, phase -90 deg everywhere."""

    def __init__(self, K):
        self.K = K

    @property
    def delay(self):
        return 0.0

    def response(self, omega):
        return self.K / (1j * np.atleast_1d(np.asarray(omega, dtype=float)))

    def phase_rad(self, omega):
        return np.full(np.atleast_1d(omega).shape, -np.pi / 2)

    def log_derivative(self, omega):
        return np.full(np.atleast_1d(omega).shape, -1.0 + 0j)

    def scaled(self, gain):
        return _Integrator(self.K * gain)


def test_a_loop_written_outside_the_package_is_measured_by_the_metrics():
    # the protocol is the whole contract: K/s crosses over at K with 90 deg of margin
    loop = _Integrator(2.0)
    assert isinstance(loop, fo.Loop)
    np.testing.assert_allclose(fo.gain_crossover(loop.scaled(3.0)), [6.0], rtol=1e-12)
    assert fo.phase_margin_deg(loop, 2.0) == pytest.approx(90.0, abs=1e-12)
    assert loop.magnitude(4.0)[0] == pytest.approx(0.5)  # inherited from Loop
    assert fo.phase_slope(loop, 1.0)[0] == 0.0


class _NoScaling:
    """Everything a loop has, except the one way to scale it."""

    delay = 0.0

    def response(self, omega):
        return 1 / (1j * np.atleast_1d(omega))

    def phase_rad(self, omega):
        return np.full(np.atleast_1d(omega).shape, -np.pi / 2)

    phase_deg = magnitude = frd = log_derivative = phase_rad


@pytest.mark.parametrize("bad", [_NoScaling(), "1/s", 3.0, None, np.array([1.0, 2.0])])
def test_a_non_loop_is_refused_by_name_with_its_type(bad):
    assert not isinstance(bad, fo.Loop)
    kind = type(bad).__name__
    with pytest.raises(TypeError, match=rf"^L must be a fotools\.loops\.Loop .* got {kind}$"):
        fo.phase_slope(bad, 1.0)
    with pytest.raises(TypeError, match=rf"^L must be a fotools\.loops\.Loop .* got {kind}$"):
        fo.flat_band(bad, 1.0, 2.0)
    with pytest.raises(TypeError, match=rf"^loop must be a fotools\.loops\.Loop .* got {kind}$"):
        fo.loop_metrics(bad, gain=1.0)
    with pytest.raises(TypeError, match=rf"^plant must be .* got {kind}$"):
        fo.as_loop(bad, "plant")


def test_a_rational_system_is_read_as_an_exact_loop():
    G = 4 / (S * (S + 1))
    loop = fo.as_loop(ct.ss(G))
    assert isinstance(loop, fo.ExactLoop) and loop.delay == 0.0
    w = np.array([0.5, 2.0])
    np.testing.assert_allclose(loop.response(w), [complex(G(1j * x)) for x in w], rtol=1e-12)


def test_realised_metrics_need_a_realised_loop():
    with pytest.raises(TypeError, match="loop must be a ZpkShapedLoop .* got ExactLoop"):
        fo.loop_metrics(fo.cases.foptd_loop("pid"), gain=1.0, method="cfe", order=5)


def test_old_homes_still_give_the_same_classes():
    assert fo.cases.OffsetShapedLoop is loops.OffsetShapedLoop
    assert fo.cases.ZpkShapedLoop is loops.ZpkShapedLoop
    assert fo.design.OffsetStagesLoop is fo.OffsetStagesLoop is loops.OffsetStagesLoop
    assert fo.fopid.FopidLoop is fo.FopidLoop is loops.FopidLoop


def test_the_loop_explorer_builds_its_loop_from_the_library():
    widgets = pytest.importorskip("fotools.widgets")
    w = widgets.LoopExplorer(fo.foptd(), fo.pid(0.364, 0.22, 0.149),
                             stages=[widgets.Stage(0.66, 1.0, "offset", -1)])
    loop = w.loop()
    assert isinstance(loop, fo.OffsetStagesLoop) and loop.powers == (-1,)
    # eq. 24's loop, built by the case study as an OffsetShapedLoop: the same response
    ref = fo.cases.foptd_loop("exact")
    np.testing.assert_allclose(w.response(W), ref.response(W), rtol=1e-12)
    np.testing.assert_allclose(w.log_derivative(W), ref.log_derivative(W), rtol=1e-11)
    np.testing.assert_allclose(w.phase_rad(W), ref.phase_rad(W), rtol=1e-12)


def test_offset_stage_powers_are_checked():
    with pytest.raises(ValueError, match="powers must hold 1 or -1 for each of the 1 stages"):
        loops.OffsetStagesLoop(BASE, (fo.ShaperStage(0.5, 1.0),), powers=(2,))
    with pytest.raises(TypeError, match="base must be an ExactLoop, got TransferFunction"):
        loops.OffsetStagesLoop(S, (fo.ShaperStage(0.5, 1.0),))
