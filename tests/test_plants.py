"""Tests for fotools.plants: eq. 17 and eq. 22 from their parameters."""

import control as ct
import numpy as np
import pytest

import fotools as fo
from fotools.plants import dc_motor, foptd


def test_dc_motor_reproduces_eq17():
    # eq. 17 of the paper: 0.01/(0.005 s^2 + 0.06 s + 0.1001)
    G = dc_motor()
    w = np.logspace(-2, 3, 50)
    ref = 0.01 / (0.005 * (1j * w) ** 2 + 0.06 * (1j * w) + 0.1001)
    np.testing.assert_allclose(G(1j * w), ref, rtol=1e-12)


@pytest.mark.parametrize("J,b,K,R,L", [(0.01, 0.1, 0.01, 1.0, 0.5), (0.02, 0.0, 0.5, 2.0, 0.1)])
def test_dc_motor_against_block_diagram(J, b, K, R, L):
    # independent route: feedback of the electrical and mechanical blocks through the back-emf
    forward = ct.tf([1], [L, R]) * K * ct.tf([1], [J, b])
    ref = ct.feedback(forward, K)
    w = np.logspace(-1, 2, 20)
    np.testing.assert_allclose(dc_motor(J=J, b=b, K=K, R=R, L=L)(1j * w), ref(1j * w), rtol=1e-10)


def test_dc_motor_is_overdamped():
    # Section III-A: "the plant is an overdamped system" -- two real poles (-2.0025, -9.9975)
    poles = np.sort(dc_motor().poles().real)
    np.testing.assert_allclose(poles, [-9.997499, -2.002501], atol=1e-6)
    assert np.all(dc_motor().poles().imag == 0)


@pytest.mark.parametrize("name", ["J", "K", "L"])
def test_dc_motor_rejects_nonpositive(name):
    with pytest.raises(ValueError, match=name):
        dc_motor(**{name: 0.0})


def test_foptd_eq22_exact_delay():
    P = foptd()
    assert P.delay == 1.0
    w = np.logspace(-2, 1, 30)
    ref = 5 * np.exp(-1j * w) / (1.5j * w + 1)  # eq. 22
    np.testing.assert_allclose(P.loop.response(w), ref, rtol=1e-12)
    assert isinstance(P.loop, fo.Loop) and P.loop.delay == 1.0


def test_foptd_rejects_bad_input():
    with pytest.raises(ValueError, match="T"):
        foptd(T=-1.0)
    with pytest.raises(ValueError, match="delay"):
        foptd(delay=-0.5)
    with pytest.raises(TypeError, match="L"):  # the old keyword is gone: dead time is delay
        foptd(L=1.0)
    with pytest.raises(ValueError, match="K"):
        foptd(K=0.0)
