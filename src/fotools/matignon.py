r"""Stability of fractional-order systems: Matignon's test and the argument principle.

**Which test applies where.**

* *Commensurate order* -- the characteristic function is a polynomial in
  :math:`\lambda = s^q`, :math:`P(s) = \sum_k a_k s^{kq}` (for example
  :math:`s^{1.5} + 0.5 s + 1` with :math:`q = 0.5`). Use
  :func:`matignon_stable`: it finds the roots :math:`\lambda_i` of
  :math:`\sum_k a_k\lambda^k` and applies Matignon's theorem, stable if and
  only if :math:`|\arg\lambda_i| > q\pi/2` for every root. The margin
  :math:`\min_i |\arg\lambda_i| - 90q` degrees says how far the roots are from
  the stability boundary. Exact up to polynomial root finding.
* *Any loop* (non-commensurate orders such as the paper's eq. 21 cascade
  :math:`s^{0.33}(s+5.8)^{-0.8}(s+58)^{-0.99}`, shifted factors
  :math:`(s+a)^q`, a dead time) -- there is no polynomial in one
  :math:`\lambda`. Use :func:`loop_stable`: the argument principle on the exact
  frequency response of :math:`1 + KL`, on the principal branch, counts the
  closed-loop poles in the right half-plane
  (:func:`fotools.timeresponse.rhp_zero_count`). The branch cuts
  :math:`(-\infty, -a]` lie in the closed left half-plane, so the contour
  never crosses one; :math:`s^q` factors (cut ending at 0) and integrators
  are passed on a small half-circle to the right of the origin.

For a commensurate loop both apply and agree (``tests/test_matignon.py``).

References
----------
D. Matignon, "Stability results for fractional differential equations with
applications to control processing", Computational Engineering in Systems
Applications, IMACS, Lille, 1996, 963-968.
I. Petras, "Stability of fractional-order systems with rational orders: a
survey", Fract. Calc. Appl. Anal. 12(3), 2009, 269-298.
"""

from __future__ import annotations

from typing import NamedTuple

import control as ct
import numpy as np

from . import _validate as _v
from .loops import Loop, as_loop
from .timeresponse import rhp_zero_count

__all__ = ["MatignonResult", "LoopStability", "matignon_stable", "loop_stable"]


class MatignonResult(NamedTuple):
    """Matignon's test of a commensurate-order characteristic polynomial."""

    stable: bool
    q: float
    lambda_roots: np.ndarray
    arg_deg: np.ndarray
    margin_deg: float
    poles: np.ndarray


MatignonResult.stable.__doc__ = "Every root has ``|arg lambda| > 90 q`` degrees (bool)."
MatignonResult.q.__doc__ = "Commensurate order q (float)."
MatignonResult.lambda_roots.__doc__ = "Roots of sum_k a_k lambda^k (numpy.ndarray, complex)."
MatignonResult.arg_deg.__doc__ = "``|arg lambda_i|`` in degrees, one per root (numpy.ndarray)."
MatignonResult.margin_deg.__doc__ = (
    "``min_i |arg lambda_i| - 90 q``, degrees: > 0 stable, < 0 unstable (float)."
)
MatignonResult.poles.__doc__ = (
    "Poles in s on the principal sheet, ``lambda^(1/q)`` for the roots with "
    "``|arg lambda| < q pi`` "
    "(the others have no pole on that sheet and give no exponential mode) (numpy.ndarray)."
)


class LoopStability(NamedTuple):
    """Closed-loop stability of an exact loop by the argument principle."""

    stable: bool
    rhp_poles: int
    open_loop_rhp_poles: int


LoopStability.stable.__doc__ = "No closed-loop pole in the right half-plane (bool)."
LoopStability.rhp_poles.__doc__ = "Closed-loop poles (zeros of 1 + KL) with Re s > 0 (int)."
LoopStability.open_loop_rhp_poles.__doc__ = "Right-half-plane poles of the open loop (int)."


def matignon_stable(coeffs, q) -> MatignonResult:
    r"""Matignon's stability test for :math:`\sum_k a_k s^{kq} = 0`.

    Parameters
    ----------
    coeffs : array_like
        Real coefficients :math:`a_0, a_1, \dots, a_n` in *ascending* powers of
        :math:`\lambda = s^q` (``[1, 1]`` is :math:`1 + s^q`); at least two,
        with :math:`a_n \ne 0`.
    q : float
        Commensurate order, in (0, 2).

    Returns
    -------
    MatignonResult
        ``stable``, ``q``, ``lambda_roots``, ``arg_deg``, ``margin_deg`` and
        ``poles`` (the roots in s on the principal sheet).

    Raises
    ------
    ValueError
        If q is outside (0, 2), the coefficients are not finite and real, fewer
        than two, or all the non-constant ones are zero.

    See Also
    --------
    loop_stable : the closed loop of a fractional open loop.

    Notes
    -----
    A root :math:`\lambda = 0` (:math:`a_0 = 0`) is a pole at :math:`s = 0`:
    not asymptotically stable, margin :math:`-90q`. For :math:`q = 1` the test
    is the Hurwitz condition on the roots, and ``poles`` are the roots
    themselves (negative real ones included).

    Examples
    --------
    :math:`1/(s^\alpha + 1)` is stable exactly for :math:`\alpha < 2`:

    >>> r = matignon_stable([1, 1], 1.5)
    >>> r.stable, round(r.margin_deg, 6)            # 180 - 135
    (True, 45.0)
    >>> matignon_stable([1, 1], 1.99).stable, round(matignon_stable([1, 1], 1.99).margin_deg, 6)
    (True, 0.9)

    At :math:`q = 1` it is the integer-order test, :math:`s^2 + 3s + 2 = (s + 1)(s + 2)`:

    >>> sorted(matignon_stable([2, 3, 1], 1.0).poles.real.tolist())
    [-2.0, -1.0]
    """
    q = _v.real_scalar(q, "q")
    if not 0 < q < 2:
        raise ValueError(f"q must lie in (0, 2), got {q!r}")
    a = _v.real_array(coeffs, "coeffs")
    if a.ndim != 1 or a.size < 2 or not np.all(np.isfinite(a)):
        raise ValueError(f"coeffs must be a 1-D array of at least two finite reals, got {coeffs!r}")
    a = np.trim_zeros(a, "b")
    if a.size < 2:
        raise ValueError(f"coeffs must have a nonzero coefficient beyond a_0, got {coeffs!r}")
    lam = np.roots(a[::-1])
    args = np.abs(np.angle(lam))
    args = np.where(np.abs(lam) == 0, 0.0, args)
    arg_deg = np.degrees(args)
    margin = float(np.min(arg_deg) - 90.0 * q)
    if q == 1.0:  # s = lambda: every root is a pole, a negative real one included (no cut)
        return MatignonResult(bool(margin > 0), q, lam, arg_deg, margin, lam.astype(complex))
    sheet = args < q * np.pi
    # a real negative root lambda lies on the cut of s^q: it is reached from both sides,
    # at s = |lambda|^(1/q) exp(+-j pi/q), a conjugate pair of poles
    theta = np.angle(lam[sheet])
    neg = np.isclose(np.abs(theta), np.pi)
    theta = np.concatenate([theta[~neg], np.pi * np.ones(neg.sum()), -np.pi * np.ones(neg.sum())])
    mags = np.abs(np.concatenate([lam[sheet][~neg], lam[sheet][neg], lam[sheet][neg]]))
    poles = mags ** (1.0 / q) * np.exp(1j * theta / q)
    return MatignonResult(bool(margin > 0), q, lam, arg_deg, margin, poles)


def loop_stable(loop: Loop | ct.TransferFunction, *, K=1.0) -> LoopStability:
    r"""Closed-loop stability of :math:`KL/(1 + KL)` by the argument principle (exact response).

    For loops with non-commensurate fractional factors, shifted factors
    :math:`(s + a)^q`, offset factors :math:`1/(s^q + a)` and exact delays,
    where :func:`matignon_stable` does not apply (see the module docstring).

    Parameters
    ----------
    loop : Loop or control.TransferFunction
        As in :func:`fotools.timeresponse.fractional_step` (anything :func:`fotools.as_loop` takes).
    K : float, optional
        Loop gain, not 0.

    Returns
    -------
    LoopStability

    Raises
    ------
    ValueError
        As :func:`fotools.timeresponse.rhp_zero_count`.

    See Also
    --------
    matignon_stable : Matignon's test of a commensurate characteristic polynomial.

    Examples
    --------
    The paper's eq. 21 cascade on the DC motor, at the gain that keeps the PI
    loop's crossover:

    >>> from fotools.paper import cases
    >>> c = cases.dc_motor_case("cascade_exact")
    >>> loop_stable(c.loop, K=c.gain)
    LoopStability(stable=True, rhp_poles=0, open_loop_rhp_poles=0)
    """
    parts = as_loop(loop, "loop").off_axis("loop")
    parts.high_frequency_gain()  # refuses an improper loop before K is read
    K = _v.nonzero(K, "K")
    z = rhp_zero_count(loop, K=K)
    p = int(sum(1 for x in parts.poles() if np.real(x) > 1e-12))
    return LoopStability(z == 0, z, p)
