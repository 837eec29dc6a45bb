"""Tests for fotools.controllers (fo.pid): eq. 18, eq. 23, derivative filter, eq. 18 claim."""

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fotools.controllers import closed_loop_modes, pid
from fotools.plants import dc_motor

gain = st.floats(-10, 10).filter(lambda x: abs(x) > 1e-3)


@settings(max_examples=50, deadline=None)
@given(Kp=gain, Ki=gain, Kd=gain)
def test_pid_frequency_response(Kp, Ki, Kd):
    # definition: Kp + Ki/s + Kd s, evaluated directly
    w = np.array([0.1, 1.0, 7.0])
    s = 1j * w
    np.testing.assert_allclose(pid(Kp, Ki, Kd)(s), Kp + Ki / s + Kd * s, rtol=1e-10)


@settings(max_examples=50, deadline=None)
@given(Kp=gain, Ki=gain, Kd=gain, N=st.floats(1, 50))
def test_pid_filtered_form(Kp, Ki, Kd, N):
    # Astrom-Hagglund form: Kd s / (1 + s Td/N), Td = Kd/Kp
    s = 1j * np.array([0.1, 1.0, 7.0])
    ref = Kp + Ki / s + Kd * s / (1 + s * (Kd / Kp) / N)
    np.testing.assert_allclose(pid(Kp, Ki, Kd, N=N)(s), ref, rtol=1e-9)


def test_eq18_and_eq23_coefficients():
    C18 = pid(1.64, 2.64, 0)
    np.testing.assert_allclose(C18.num[0][0], [1.64, 2.64])
    np.testing.assert_allclose(C18.den[0][0], [1.0, 0.0])
    C23 = pid(0.364, 0.22, 0.149)
    np.testing.assert_allclose(C23.num[0][0], [0.149, 0.364, 0.22])
    np.testing.assert_allclose(C23.den[0][0], [1.0, 0.0])


def test_pd_without_integrator_has_no_pole_at_origin():
    C = pid(2.0, 0.0, 0.5, N=10)
    assert np.all(np.abs(C.poles()) > 1.0)  # single pole at -N Kp/Kd = -40
    np.testing.assert_allclose(C.poles(), [-40.0])


def test_pid_bad_input():
    with pytest.raises(ValueError, match="N"):
        pid(0.0, 1.0, 1.0, N=10)
    with pytest.raises(ValueError, match="N"):
        pid(1.0, 1.0, 1.0, N=-1)
    with pytest.raises(ValueError, match="nonzero"):
        pid(0, 0, 0)
    with pytest.raises(ValueError, match="Kp"):
        pid(float("nan"), 1, 0)


def test_eq18_claim_damping_08_and_3_rad_s_does_not_hold():
    # Paper, Section III-A: the PI gains of eq. 18 give zeta_cl = 0.8 and w_cl = 3 rad/s.
    # Independent computation: the characteristic polynomial
    # s (0.005 s^2 + 0.06 s + 0.1001) + 0.01 (1.64 s + 2.64)
    #   = 0.005 s^3 + 0.06 s^2 + 0.1165 s + 0.0264
    ref = np.sort(np.roots([0.005, 0.06, 0.1165, 0.0264]).real)
    modes = closed_loop_modes(pid(1.64, 2.64, 0) * dc_motor())
    np.testing.assert_allclose(np.sort(modes.poles.real), ref, rtol=1e-9)
    # pinned: three REAL poles -0.2609, -2.0994, -9.6397 rad/s (no complex pair at all)
    np.testing.assert_allclose(np.sort(modes.poles.real), [-9.63974, -2.09935, -0.26091], atol=1e-5)
    np.testing.assert_allclose(modes.poles.imag, 0.0, atol=1e-12)
    np.testing.assert_allclose(modes.zeta, 1.0)  # every mode has damping 1, not 0.8
    assert not np.any(np.isclose(modes.wn, 3.0, atol=0.5))  # no mode near 3 rad/s


def test_closed_loop_modes_second_order():
    # s^2 + 2 zeta wn s + wn^2 with wn = 3, zeta = 0.8
    L = ct.tf([9.0], [1.0, 4.8, 0.0])
    m = closed_loop_modes(L)
    np.testing.assert_allclose(m.wn, [3.0, 3.0])
    np.testing.assert_allclose(m.zeta, [0.8, 0.8])


def test_closed_loop_modes_pole_at_origin_has_nan_damping():
    # D + K N = s^2 + s + s = s (s + 2): poles 0 and -2
    m = closed_loop_modes(ct.tf([1.0, 0.0], [1.0, 1.0, 0.0]))
    np.testing.assert_allclose(m.poles, [0.0, -2.0], atol=1e-12)
    assert np.isnan(m.zeta[0]) and m.zeta[1] == 1.0


def test_closed_loop_modes_show_as_a_table_of_their_values():
    # a notebook shows the modes as a table, not as a tuple of arrays; s^2 + 4.8 s + 9 has
    # the pair -2.4 -/+ 1.8j (wn = 3, zeta = 0.8), and the pole at 0 of s (s + 2) no damping
    rows = closed_loop_modes(ct.tf([9.0], [1.0, 4.8, 0.0]))._repr_markdown_().splitlines()
    assert rows[0] == "| pole | natural frequency (rad/s) | damping ratio |"
    assert rows[2:] == ["| -2.4 - 1.8j | 3 | 0.8 |", "| -2.4 + 1.8j | 3 | 0.8 |"]
    at_origin = closed_loop_modes(ct.tf([1.0, 0.0], [1.0, 1.0, 0.0]))._repr_markdown_()
    assert at_origin.splitlines()[2:] == ["| 0 | 0 | - |", "| -2 | 2 | 1 |"]
