"""Tests of fotools.matignon: Matignon's test and the argument principle.

References: the closed form for 1/(s^alpha + 1) (poles exp(+-j pi/alpha),
stable exactly for alpha < 2), the Hurwitz condition (numpy roots) at q = 1,
the argument principle on the exact response (an independent count), and
fractional_step (stable settles, unstable grows).
"""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

import fotools as fo
from fotools.matignon import loop_stable, matignon_stable
from fotools.paper import cases
from fotools.timeresponse import fractional_step

S = ct.tf("s")


@pytest.mark.parametrize("alpha", [0.3, 0.9, 1.0, 1.5, 1.9, 1.99, 2.01, 2.2, 2.5])
def test_one_over_s_alpha_plus_one(alpha):
    # lambda = -1, |arg| = 180 deg: stable iff 180 > 90 alpha, margin 180 - 90 alpha
    if alpha < 2:
        r = matignon_stable([1.0, 1.0], alpha)
        assert r.stable is True
        assert r.margin_deg == pytest.approx(180 - 90 * alpha, abs=1e-9)
        poles = r.poles
        expected_sheet = alpha > 1  # exp(j pi/alpha) is on the principal sheet iff alpha > 1
        assert (poles.size == 2) == expected_sheet
    # the argument principle on the exact loop s^-alpha agrees, on both sides of alpha = 2
    loop = fo.Loop(factors=(fo.FractionalFactor(-alpha),))
    assert loop_stable(loop).stable is (alpha < 2)
    assert loop_stable(loop).rhp_poles == (0 if alpha < 2 else 2)


def test_q_above_two_refused_and_bad_input():
    with pytest.raises(ValueError, match="q must lie in"):
        matignon_stable([1, 1], 2.2)
    with pytest.raises(ValueError, match="coeffs"):
        matignon_stable([1], 0.5)
    with pytest.raises(ValueError, match="coeffs"):
        matignon_stable([1, 0, 0], 0.5)
    with pytest.raises(ValueError, match="coeffs"):
        matignon_stable([1, np.nan], 0.5)


def test_unstable_poles_on_the_principal_sheet():
    # s^1.5 - s^0.75 ... : lambda^2 - 2 lambda cos(50 deg) + 1, roots at +-50 deg, q = 0.75:
    # 50 < 67.5 so unstable; poles at exp(+-j 50/0.75 deg) = exp(+-j 66.7 deg), Re > 0
    c = np.cos(np.radians(50))
    r = matignon_stable([1.0, -2 * c, 1.0], 0.75)
    assert r.stable is False
    assert r.margin_deg == pytest.approx(50 - 67.5, abs=1e-9)
    assert np.allclose(np.sort(np.angle(r.poles, deg=True)), [-200 / 3, 200 / 3])


@pytest.mark.parametrize("seed", range(8))
def test_q_one_is_hurwitz(seed):
    rng = np.random.default_rng(seed)
    coeffs = rng.uniform(0.1, 3.0, size=4) * rng.choice([1, 1, 1, -1], size=4)
    r = matignon_stable(coeffs, 1.0)
    hurwitz = bool(np.all(np.roots(coeffs[::-1]).real < 0))
    assert r.stable is hurwitz


@pytest.mark.parametrize("seed", range(10))
def test_commensurate_agrees_with_argument_principle(seed):
    # P(s) = s^{3q} + b s^{2q} + c s^{q} + d = s^{3q} (1 + L), L = (b s^{2q} + c s^q + d) s^{-3q},
    # written as three fractional factors of the loop
    rng = np.random.default_rng(100 + seed)
    q = rng.uniform(0.3, 0.65)
    b, c, d = rng.uniform(0.2, 3.0, 3)
    r = matignon_stable([d, c, b, 1.0], q)
    if abs(r.margin_deg) < 1.0:
        pytest.skip("too close to the boundary for a numerical winding count")
    # 1 + L as a sum is not a product of the package's factors: a factor written here
    terms = ((1, b), (2, c), (3, d))

    from fotools.timeresponse import rhp_zero_count

    class _Sum(fo.Factor):  # the sum b s^-q + c s^-2q + d s^-3q on the principal branch
        relative_degree, leading_gain = q, b

        def at(self, s):
            s = np.asarray(s, dtype=complex)
            return sum(v * np.exp(-k * q * np.log(s)) for k, v in terms)

        def dlog(self, s):
            s = np.asarray(s, dtype=complex)
            return sum(-k * q * v * np.exp(-k * q * np.log(s)) for k, v in terms) / self.at(s)

        def phase_rad(self, w):
            return np.angle(self.at(1j * np.asarray(w)))

    expected = 0 if r.stable else int(np.sum(np.real(r.poles) > 0))
    assert rhp_zero_count(fo.Loop(factors=(_Sum(),))) == expected


def test_cross_check_with_fractional_step():
    # stable by the test: settles at 1; unstable: grows
    t = np.linspace(0, 60, 301)
    for alpha, stable in ((1.8, True), (2.15, False)):
        # 1 + s^alpha = 1 + lambda^2 with lambda = s^(alpha/2): commensurate of order alpha/2
        assert matignon_stable([1, 0, 1], alpha / 2).stable is stable
        loop = fo.Loop(factors=(fo.FractionalFactor(-alpha),))
        y = fractional_step(loop, t=t).y
        if stable:
            assert abs(y[-1] - 1.0) < 0.05 and np.max(np.abs(y[-30:] - 1)) < 0.05
        else:
            assert np.max(np.abs(y[-30:])) > 100


def test_case_study_loops_stable():
    c = cases.dc_motor_case("cascade_exact")
    assert loop_stable(c.loop, K=c.gain).stable
    ex = cases.foptd_loop("exact")
    assert loop_stable(ex).stable
    # e^{-s}/s loses stability at K = pi/2
    assert not loop_stable(fo.Loop(1 / S, delay=1.0), K=1.6).stable
