r"""Exact frequency responses of fractional-order factors and loops.

A loop in this book is a product of three kinds of parts:

* a rational transfer function (plant, PID controller, realised shapers),
* exact fractional factors :math:`K (s + a)^q` evaluated on the principal branch,
* a dead time :math:`e^{-sL}`.

:class:`ExactLoop` holds such a product and evaluates it exactly at
:math:`s = j\omega`. Its phase is *continuous* in :math:`\omega` (built from
pole, zero and factor angles, not unwrapped from samples), and its logarithmic
derivative :math:`d \ln L / d \ln \omega` is analytic, so the phase slope used
by the iso-damping metrics needs no finite differences.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field

import control as ct
import numpy as np

from . import _validate as _v
from ._angles import root_angle, wrap
from ._laplace import LaplaceParts

__all__ = ["FractionalFactor", "ExactLoop", "fractional_response", "exact_loop", "exact_frd"]


def fractional_response(q, omega, *, a=0.0, K=1.0) -> np.ndarray:
    r"""Exact response :math:`K (j\omega + a)^q` on the principal branch.

    Parameters
    ----------
    q : float or fractions.Fraction
        Fractional order, any finite real number (q > 0 differentiates,
        q < 0 integrates).
    omega : float or array_like
        Frequencies in rad/s, all > 0.
    a : float, optional
        Shift, >= 0 (``a = 0`` gives the pure operator :math:`s^q`).
    K : float, optional
        Real gain, not 0.

    Returns
    -------
    numpy.ndarray
        Complex response, one value per frequency (always 1-D).

    Raises
    ------
    ValueError
        If q, a or K is not finite, a < 0, K = 0 or any omega <= 0.

    See Also
    --------
    FractionalFactor : the same factor as an object.
    exact_loop : a loop of such factors, rational parts and dead time.
    exact_frd : the response of such a loop as a control.FrequencyResponseData.

    Notes
    -----
    The phase of :math:`(j\omega)^q` is :math:`q\pi/2` at every frequency
    (Section II-B of the paper); with a shift it is
    :math:`q \arctan(\omega/a)` (eq. 11-13).

    Examples
    --------
    >>> import numpy as np
    >>> H = fractional_response(0.5, [0.1, 1.0, 10.0])
    >>> np.degrees(np.angle(H))
    array([45., 45., 45.])
    >>> float(abs(fractional_response(-1, 2.0, a=0.0))[0])  # 1/s at 2 rad/s
    0.5
    """
    return FractionalFactor(q, a=a, K=K).response(omega)


@dataclass(frozen=True)
class FractionalFactor:
    r"""The exact fractional factor :math:`K (s + a)^q`.

    Parameters
    ----------
    q : float
        Order, any finite real number.
    a : float, optional
        Shift in rad/s, >= 0.
    K : float, optional
        Real gain, not 0.

    Examples
    --------
    >>> f = FractionalFactor(-0.8, a=5.8)
    >>> round(float(np.degrees(f.phase_rad(5.8))[0]), 6)  # -0.8 * 45 deg
    -36.0
    """

    q: float
    a: float = 0.0
    K: float = 1.0

    def __post_init__(self):
        object.__setattr__(self, "q", _v.any_order(self.q, "q"))
        object.__setattr__(self, "a", _v.nonnegative(self.a, "a"))
        object.__setattr__(self, "K", _v.nonzero(self.K, "K"))

    def response(self, omega) -> np.ndarray:
        """Complex response at the frequencies ``omega`` (rad/s)."""
        w = _v.omega(omega)
        return self.K * np.exp(self.q * np.log(1j * w + self.a))

    def phase_rad(self, omega) -> np.ndarray:
        """Continuous phase in radians: ``q*atan2(omega, a)`` (+pi if K < 0)."""
        w = _v.omega(omega)
        return self.q * np.arctan2(w, self.a) + (np.pi if self.K < 0 else 0.0)

    def log_derivative(self, omega) -> np.ndarray:
        r""":math:`d\ln F/d\ln\omega = q\,j\omega/(j\omega + a)`."""
        w = _v.omega(omega)
        return self.q * (1j * w) / (1j * w + self.a)


@dataclass(frozen=True)
class ExactLoop:
    r"""Product of a rational part, exact fractional factors and a dead time.

    .. math:: L(s) = R(s)\,\prod_k K_k (s + a_k)^{q_k}\, e^{-s\,\mathrm{delay}}

    Build it with :func:`exact_loop`, or multiply parts together:
    ``ExactLoop * TransferFunction``, ``ExactLoop * FractionalFactor``,
    ``ExactLoop * ExactLoop`` and ``ExactLoop * number`` all give an
    :class:`ExactLoop`. It is a :class:`fotools.loops.Loop`, the base of the
    other loops of :mod:`fotools.loops`; scale it with :meth:`scaled`.

    Parameters
    ----------
    rational : control.TransferFunction, optional
        Rational part (default 1).
    factors : tuple of FractionalFactor, optional
        Exact fractional factors.
    delay : float, optional
        Dead time in seconds, >= 0.

    Examples
    --------
    >>> import control as ct
    >>> s = ct.tf("s")
    >>> L = exact_loop(1 / (s + 1), FractionalFactor(0.5), delay=0.1)
    >>> w = np.array([1.0])
    >>> bool(np.allclose(L.response(w), np.sqrt(1j) / (1j + 1) * np.exp(-0.1j)))
    True
    >>> float(np.degrees(L.phase_rad(w))[0])  # -45 + 45 - 0.1 rad
    -5.729...
    """

    rational: ct.TransferFunction = field(default_factory=lambda: ct.tf([1.0], [1.0]))
    factors: tuple = ()
    delay: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "rational", _v.siso_tf(self.rational, "rational"))
        if isinstance(self.factors, FractionalFactor) or not isinstance(self.factors,
                                                                         tuple | list):
            raise TypeError(f"factors must be a tuple of FractionalFactor, got "
                            f"{type(self.factors).__name__}")
        facs = tuple(self.factors)
        for i, f in enumerate(facs):
            if not isinstance(f, FractionalFactor):
                raise TypeError(
                    f"factors[{i}] must be a FractionalFactor, got {type(f).__name__}"
                )
        object.__setattr__(self, "factors", facs)
        object.__setattr__(self, "delay", _v.nonnegative(self.delay, "delay"))

    # -- evaluation -----------------------------------------------------
    def response(self, omega) -> np.ndarray:
        r"""Complex response :math:`L(j\omega)`, one value per frequency."""
        w = _v.omega(omega)
        num, den = _v.tf_coefficients(self.rational, "rational part")
        _v.polyval_range(w, num, den)
        H = np.polyval(num, 1j * w) / np.polyval(den, 1j * w)
        for f in self.factors:
            H = H * f.response(w)
        if self.delay:
            H = H * np.exp(-1j * w * self.delay)
        return H

    def phase_rad(self, omega) -> np.ndarray:
        r"""Continuous (unwrapped) phase in radians at ``omega`` (rad/s).

        Built from the angles of the rational part's zeros and poles, the
        exact factors and the delay, so it does not depend on the grid. The
        rational part is anchored at its low-frequency phase (its Bode form
        :math:`k' s^l \prod(1 - s/z)/\prod(1 - s/p)`), so a right-half-plane
        zero lags: :math:`(1 - s/2)` has phase :math:`-\arctan(\omega/2)`.
        """
        w = _v.omega(omega)
        num, den = _v.tf_coefficients(self.rational, "rational part")
        # Bode form: R = k' s^l prod(1 - s/z) / prod(1 - s/p), each factor starting at
        # phase 0 at w = 0+, so the phase is anchored at its low-frequency value
        # (a right-half-plane zero gives -atan(w/z), never 2 pi - atan(w/z))
        zeros, poles = np.roots(num), np.roots(den)
        gain = num[0] / den[0]
        guess = np.zeros(w.shape)
        for roots, sign in ((zeros, 1.0), (poles, -1.0)):
            for r in roots:
                if r == 0:
                    guess += sign * np.pi / 2
                    continue
                gain *= (-r) ** sign
                guess += sign * (root_angle(r, w) - root_angle(r, np.zeros(1)))
        guess += np.pi if np.real(gain) < 0 else 0.0
        # snap to the exact value of the rational part (the roots may be inexact)
        H = np.polyval(num, 1j * w) / np.polyval(den, 1j * w)
        phase = guess + wrap(np.angle(H) - guess)
        for f in self.factors:
            phase = phase + f.phase_rad(w)
        return phase - w * self.delay

    def phase_deg(self, omega) -> np.ndarray:
        """Continuous phase in degrees at ``omega`` (rad/s)."""
        return np.degrees(self.phase_rad(omega))

    def magnitude(self, omega) -> np.ndarray:
        """Magnitude :math:`|L(j\\omega)|`."""
        return np.abs(self.response(omega))

    def log_derivative(self, omega) -> np.ndarray:
        r"""Analytic :math:`d\ln L/d\ln\omega` at ``omega``.

        Its imaginary part is the phase slope in rad per unit of
        :math:`\ln\omega`; its real part is the magnitude slope in nepers per
        neper (multiply by 20 for dB per decade).
        """
        w = _v.omega(omega)
        jw = 1j * w
        num, den = _v.tf_coefficients(self.rational, "rational part")
        _v.polyval_range(w, num, den)
        # d ln R / d ln w = jw * (N'/N - D'/D)
        d = jw * (np.polyval(np.polyder(num), jw) / np.polyval(num, jw)
                  - np.polyval(np.polyder(den), jw) / np.polyval(den, jw))
        for f in self.factors:
            d = d + f.log_derivative(w)
        return d - jw * self.delay

    def frd(self, omega) -> ct.FrequencyResponseData:
        """The exact response on the grid ``omega`` as :class:`control.FrequencyResponseData`."""
        w = np.sort(_v.omega(omega))
        return ct.frd(self.response(w), w)

    def laplace_parts(self) -> LaplaceParts:
        """The loop as a function of complex s: what :func:`fotools.fractional_step`,
        :func:`fotools.loop_at`, :func:`fotools.rhp_zero_count` and
        :func:`fotools.loop_stable` evaluate off the imaginary axis."""
        return LaplaceParts(self.rational, self.factors, delay=self.delay)

    # -- algebra ----------------------------------------------------------
    def scaled(self, gain) -> ExactLoop:
        """The same loop times ``gain`` (a real number, not 0): the scaling of every
        :class:`fotools.loops.Loop`; ``loop * gain`` gives the same loop."""
        gain = float(_v.nonzero(gain, "gain"))
        return ExactLoop(self.rational * gain, self.factors, self.delay)

    def __mul__(self, other):
        if isinstance(other, ExactLoop):
            return ExactLoop(self.rational * other.rational, self.factors + other.factors,
                             self.delay + other.delay)
        if isinstance(other, FractionalFactor):
            return ExactLoop(self.rational, self.factors + (other,), self.delay)
        if isinstance(other, ct.TransferFunction | ct.StateSpace):
            return ExactLoop(self.rational * _v.siso_tf(other, "other"), self.factors, self.delay)
        if isinstance(other, int | float | np.number) and not isinstance(other, bool):
            return self.scaled(other)
        return NotImplemented

    __rmul__ = __mul__


def exact_loop(*parts, delay=0.0) -> ExactLoop:
    """Multiply rational parts, fractional factors and loops into one :class:`ExactLoop`.

    Parameters
    ----------
    *parts : TransferFunction, StateSpace, FractionalFactor, ExactLoop or float
        Factors of the loop, in any order.
    delay : float, optional
        Extra dead time in seconds, >= 0.

    Returns
    -------
    ExactLoop

    Raises
    ------
    TypeError
        If a part is of another type.

    See Also
    --------
    fotools.loops.Loop : the protocol the result satisfies.
    fotools.realisation.realise : a rational realisation of it.

    Examples
    --------
    >>> import control as ct
    >>> L = exact_loop(ct.tf([5], [1.5, 1]), FractionalFactor(-0.66, a=1.0), delay=1.0)
    >>> L.delay, len(L.factors)
    (1.0, 1)
    """
    loop = ExactLoop(delay=delay)
    for i, part in enumerate(parts):
        if isinstance(part, numbers.Real) and not isinstance(part, bool):
            part = _v.nonzero(part, f"parts[{i}]")
        prod = loop.__mul__(part)
        if prod is NotImplemented:
            raise TypeError(
                f"parts[{i}] must be a TransferFunction, FractionalFactor, ExactLoop or "
                f"number, got {type(part).__name__}"
            )
        loop = prod
    return loop


def exact_frd(*parts, omega, delay=0.0) -> ct.FrequencyResponseData:
    """Exact response of a product of parts as :class:`control.FrequencyResponseData`.

    ``ct.bode_plot`` and ``ct.stability_margins`` then work on the exact loop,
    fractional factors and dead time included.

    Parameters
    ----------
    *parts : TransferFunction, FractionalFactor, ExactLoop or float
        As in :func:`exact_loop`.
    omega : array_like
        Frequencies in rad/s, all > 0.
    delay : float, optional
        Dead time in seconds, >= 0.

    See Also
    --------
    exact_loop : the same product as an :class:`ExactLoop`.
    fractional_response : one fractional factor's response.

    Examples
    --------
    >>> import control as ct
    >>> w = np.logspace(-2, 2, 2001)
    >>> data = exact_frd(ct.tf([1], [1, 0]), omega=w, delay=1.0)  # e^{-s}/s
    >>> gm, pm, _, w_pc, w_gc, _ = ct.stability_margins(data)
    >>> round(float(w_gc), 3), round(float(pm), 2)   # |L| = 1 at 1 rad/s, PM = 90 - 57.3
    (1.0, 32.7)
    >>> round(float(w_pc), 4), round(float(gm), 4)   # phase -180 at pi/2, GM = pi/2
    (1.5708, 1.5708)
    """
    return exact_loop(*parts, delay=delay).frd(omega)
