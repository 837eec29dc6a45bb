r"""One loop model: a rational part, a product of fractional factors and an exact delay.

.. math:: L(s) = R(s)\,\prod_k F_k(s)\,e^{-s\,\mathrm{delay}}

Every open loop of the book (the paper's two cases, the designed shapers, the FO-PID
loops, a realised shaper kept in zero-pole form) is one :class:`Loop`. What differs
from loop to loop is only its factors, and every factor says the same things about
itself:

* :class:`FractionalFactor`, :math:`K (s + a)^q`: Carlson's :math:`s^q`, the shifted shaper;
* :class:`OffsetFactor`, :math:`\bigl(K (s^q + a)\bigr)^{p}` with :math:`p = \pm 1`: eq. 9's
  stages, eq. 24's :math:`1/(s^{0.66} + 1)`;
* :class:`ZpkFactor`, :math:`k \prod (s - z_i)/\prod (s - p_j)`: a realised shaper;
* :class:`FopidFactor`, :math:`K_p + K_i s^{-\lambda} + K_d s^{\mu}`: Podlubny's FO-PID.

Each factor gives its value at a complex :math:`s` (principal branch), its logarithmic
derivative :math:`s\,F'(s)/F(s)`, its continuous phase on :math:`s = j\omega`, its
behaviour at infinity (:math:`F \sim c\,s^{-\rho}`), its poles if it has any, and
whether it may be evaluated off the imaginary axis. :class:`Loop` multiplies them; no
function outside this module asks which factors a loop holds.

:func:`as_loop` is the one coercer: a :class:`Loop` as it is, a python-control
``TransferFunction`` or ``StateSpace`` as the rational loop it is, a plant with dead
time (:class:`~fotools.plants.DeadTimePlant`) as its rational part and exact delay.
"""

from __future__ import annotations

import functools
import numbers
from dataclasses import dataclass, field

import control as ct
import numpy as np

from . import _validate as _v
from ._angles import root_angle, wrap
from ._statespace import series, tf_ss, zpk_ss

__all__ = ["Loop", "as_loop", "Factor", "FractionalFactor", "OffsetFactor", "ZpkFactor",
           "FopidFactor"]


def _power(q, s):
    r""":math:`s^q` on the principal branch."""
    return np.exp(q * np.log(s))


class Factor:
    """What every factor of a loop provides (see the module docstring).

    Subclasses define :meth:`at`, :meth:`dlog`, :meth:`phase_rad`, :attr:`relative_degree`
    and :attr:`leading_gain`; the rest has defaults. A factor written outside the
    package (a subclass) is then measured, stepped and tested for stability like the
    package's own: no function outside :mod:`fotools.loops` asks which factor it is.

    Examples
    --------
    >>> import numpy as np, fotools as fo
    >>> class Integrator(fo.Factor):                              # 1/s, written here
    ...     relative_degree, leading_gain = 1.0, 1.0
    ...     def at(self, s): return 1 / np.asarray(s, dtype=complex)
    ...     def dlog(self, s): return -np.ones(np.shape(s), dtype=complex)
    ...     def phase_rad(self, w): return np.full(np.shape(w), -np.pi / 2)
    >>> L = fo.Loop(factors=(Integrator(),)).scaled(2.0)
    >>> fo.gain_crossover(L), round(fo.phase_margin_deg(L, 2.0), 9)
    (array([2.]), 90.0)
    """

    def at(self, s) -> np.ndarray:
        """The factor's value at complex ``s`` (principal branch)."""
        raise NotImplementedError

    def dlog(self, s) -> np.ndarray:
        r"""Its logarithmic derivative :math:`s\,F'(s)/F(s)` at complex ``s``."""
        raise NotImplementedError

    def phase_rad(self, w) -> np.ndarray:
        r"""Its continuous phase in rad at :math:`s = j\omega`, ``w`` > 0 in rad/s."""
        raise NotImplementedError

    relative_degree: float = 0.0
    r""":math:`\rho` of :math:`F(s) \sim c\,s^{-\rho}` as :math:`|s| \to \infty`."""

    leading_gain: float = 1.0
    r""":math:`c` of :math:`F(s) \sim c\,s^{-\rho}` as :math:`|s| \to \infty`."""

    def poles(self) -> list:
        """Its poles in the complex plane (the rational factors have some)."""
        return []

    def off_axis_problem(self) -> str | None:
        """Why the factor cannot be evaluated off the imaginary axis, or None.

        Off the axis a factor must have no zeros or poles on the principal sheet
        that :meth:`poles` does not list, so that the closed-loop counts of
        :func:`fotools.matignon.loop_stable` and the contour of
        :func:`fotools.timeresponse.fractional_step` see everything.
        """
        return None

    @property
    def is_rational(self) -> bool:
        """True for a rational factor (zero-pole form)."""
        return False

    def approximated(self, approximant, *, centre) -> ZpkFactor:
        r"""The factor with :math:`s^q` replaced by a rational approximation.

        Parameters
        ----------
        approximant : callable
            ``approximant(q, centre)`` returns ``(zeros, poles, gain)`` of a rational
            approximation of :math:`s^q` centred at ``centre`` rad/s (a method of
            :mod:`fotools.approximations`, or Carlson's iteration:
            :func:`fotools.approximations.approximant`, as :func:`fotools.realise` passes).
        centre : float
            Operating frequency of the loop in rad/s (normally its crossover); each
            factor centres its approximant where its :math:`s^q` is evaluated there.

        Returns
        -------
        ZpkFactor
        """
        raise ValueError(f"a {type(self).__name__} has no rational approximation here")


@dataclass(frozen=True)
class FractionalFactor(Factor):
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

    def at(self, s):
        """Value at complex ``s``."""
        return self.K * _power(self.q, _v.complex_points(s, "s") + self.a)

    def dlog(self, s):
        r""":math:`q\,s/(s + a)`."""
        s = np.asarray(s, dtype=complex)
        return self.q * s / (s + self.a)

    def phase_rad(self, w):
        """Continuous phase: ``q*atan2(w, a)`` (+pi if K < 0)."""
        w = _v.omega(w, "w")
        return self.q * np.arctan2(w, self.a) + (np.pi if self.K < 0 else 0.0)

    @property
    def relative_degree(self):
        return -self.q

    @property
    def leading_gain(self):
        return self.K

    def response(self, omega) -> np.ndarray:
        """Complex response at the frequencies ``omega`` (rad/s)."""
        return self.at(1j * _v.omega(omega))

    def log_derivative(self, omega) -> np.ndarray:
        r""":math:`d\ln F/d\ln\omega = q\,j\omega/(j\omega + a)`."""
        return self.dlog(1j * _v.omega(omega))

    def approximated(self, approximant, *, centre) -> ZpkFactor:
        r""":math:`K H(s + a)`, :math:`H \approx s^q` centred at :math:`|j\,\mathrm{centre}
        + a|` (see :meth:`Factor.approximated`)."""
        z, p, k = approximant(self.q, abs(1j * centre + self.a))
        return ZpkFactor(np.asarray(z) - self.a, np.asarray(p) - self.a, self.K * k)


@dataclass(frozen=True)
class OffsetFactor(Factor):
    r"""An offset factor raised to :math:`\pm 1`: :math:`\bigl(K (s^q + a)\bigr)^{p}`.

    :math:`p = 1` is a stage of the designer's offset form (eq. 9); :math:`p = -1`
    with :math:`q = 0.66`, :math:`a = 1` is eq. 24's shaper :math:`1/(s^{0.66} + 1)`.

    Parameters
    ----------
    q : float
        Order, in (-2, 2), not 0. Off the imaginary axis (the step response and the
        closed-loop pole count) it must lie in (-1, 1): then :math:`s^q + a` has no
        zeros on the principal sheet.
    a : float
        Offset, >= 0 (in units of rad/s to the power q).
    K : float, optional
        Gain, > 0.
    power : int, optional
        1 (multiply) or -1 (divide).

    Examples
    --------
    >>> import numpy as np
    >>> f = OffsetFactor(0.5, 1.0, power=-1)                      # 1/(sqrt(s) + 1)
    >>> bool(np.isclose(f.at(4j), 1 / (np.sqrt(4j) + 1)))
    True
    >>> OffsetFactor(-0.5, 0.0, power=-1).relative_degree         # 1/s^-0.5 = s^0.5
    -0.5
    """

    q: float
    a: float
    K: float = 1.0
    power: int = 1

    def __post_init__(self):
        q = _v.real_scalar(self.q, "q")
        if not (-2.0 < q < 2.0) or q == 0.0:
            raise ValueError(f"q must lie in (-2, 2) and not be 0, got {_v.show(q)}")
        object.__setattr__(self, "q", q)
        object.__setattr__(self, "a", _v.nonnegative(self.a, "a"))
        object.__setattr__(self, "K", _v.positive(self.K, "K"))
        if isinstance(self.power, bool) or not isinstance(self.power, numbers.Real) or \
                self.power not in (1, -1):
            raise ValueError(f"power must be 1 or -1, got {self.power!r}")
        object.__setattr__(self, "power", int(self.power))

    def _inner(self, s):
        return self.K * (_power(self.q, _v.complex_points(s, "s")) + self.a)

    def at(self, s):
        """Value at complex ``s``."""
        inner = self._inner(s)
        return inner if self.power > 0 else 1.0 / inner

    def dlog(self, s):
        r""":math:`p\,q\,s^q/(s^q + a)`."""
        sq = _power(self.q, np.asarray(s, dtype=complex))
        return self.power * self.q * sq / (sq + self.a)

    def phase_rad(self, w):
        r"""Continuous phase: the angle of :math:`s^q + a` lies between 0 and
        :math:`q\pi/2`, inside :math:`(-\pi, \pi)` for :math:`|q| < 2`."""
        return self.power * np.angle(self._inner(1j * _v.omega(w, "w")))

    @property
    def _grows(self):  # s^q + a tends to s^q (q > 0, or a = 0), else to a
        return self.q > 0 or self.a == 0

    @property
    def relative_degree(self):
        return -self.power * (self.q if self._grows else 0.0)

    @property
    def leading_gain(self):
        inner = self.K * (1.0 if self._grows else self.a)
        return inner if self.power > 0 else 1.0 / inner

    def approximated(self, approximant, *, centre) -> ZpkFactor:
        r""":math:`(K(H + a))^p` with :math:`H = N/D \approx s^q` centred at ``centre``:
        :math:`K(N + aD)/D`, or its inverse."""
        z, p, k = approximant(self.q, centre)
        poly = k * np.poly(z) + self.a * np.poly(p)  # N + a D
        top = np.roots(poly)
        if self.power > 0:
            return ZpkFactor(top, p, self.K * poly[0])
        return ZpkFactor(p, top, 1.0 / (self.K * poly[0]))

    def off_axis_problem(self):
        if not -1.0 < self.q < 1.0:
            return (f"q must lie in (-1, 1) to be evaluated off the imaginary axis (s^q + a "
                    f"can vanish on the principal sheet), got q={_v.show(self.q)}")
        return None


@dataclass(frozen=True, eq=False)
class ZpkFactor(Factor):
    r"""A rational factor kept in zero-pole-gain form: :math:`k\prod(s - z_i)/\prod(s - p_j)`.

    For high-order realised shapers (Carlson approximants of order 10-40), whose
    expanded polynomials are inaccurate in floating point; the phase is summed from
    root angles, so it is continuous.

    Parameters
    ----------
    zeros, poles : array_like
        Zeros and poles (complex pairs together); no more zeros than poles.
    gain : float
        :math:`k`, real, not 0.

    Examples
    --------
    >>> import numpy as np
    >>> f = ZpkFactor([-1.0], [-2.0], 3.0)                         # 3 (s + 1)/(s + 2)
    >>> bool(np.isclose(f.at(1j), 3 * (1j + 1) / (1j + 2)))
    True
    """

    zeros: np.ndarray
    poles_: np.ndarray
    gain: float

    def __init__(self, zeros, poles, gain):
        z = np.atleast_1d(_v.complex_points(zeros, "zeros"))
        p = np.atleast_1d(_v.complex_points(poles, "poles"))
        for name, r in (("zeros", z), ("poles", p)):
            if r.ndim != 1 or not np.all(np.isfinite(r)):
                raise ValueError(f"{name} must be a 1-D array of finite numbers, got {r!r}")
        if z.size > p.size:
            raise ValueError(f"the factor must be proper: got {z.size} zeros and {p.size} poles")
        object.__setattr__(self, "zeros", z)
        object.__setattr__(self, "poles_", p)
        object.__setattr__(self, "gain", _v.nonzero(gain, "gain"))

    def at(self, s):
        s = _v.complex_points(s, "s")
        out = np.full(s.shape, self.gain, dtype=complex)
        for z in self.zeros:
            out = out * (s - z)
        for p in self.poles_:
            out = out / (s - p)
        return out

    def dlog(self, s):
        s = np.asarray(s, dtype=complex)
        d = np.zeros(s.shape, dtype=complex)
        for z in self.zeros:
            d = d + s / (s - z)
        for p in self.poles_:
            d = d - s / (s - p)
        return d

    def phase_rad(self, w):
        w = _v.omega(w, "w")
        ph = np.full(w.shape, np.pi if self.gain < 0 else 0.0)
        for z in self.zeros:
            ph = ph + root_angle(z, w)
        for p in self.poles_:
            ph = ph - root_angle(p, w)
        return ph

    @property
    def relative_degree(self):
        return float(self.poles_.size - self.zeros.size)

    @property
    def leading_gain(self):
        return self.gain

    def poles(self):
        return list(self.poles_)

    @property
    def is_rational(self):
        return True

    def approximated(self, approximant, *, centre) -> ZpkFactor:
        """The factor itself: it is rational already."""
        return self

    @functools.cached_property
    def system(self) -> ct.StateSpace:
        """The factor as a well-conditioned state-space cascade."""
        return zpk_ss(self.zeros, self.poles_, self.gain)

    def __repr__(self):
        return f"ZpkFactor({self.zeros.size} zeros, {self.poles_.size} poles, gain={self.gain:.6g})"


@dataclass(frozen=True)
class FopidFactor(Factor):
    r"""Podlubny's fractional PID: :math:`K_p + K_i s^{-\lambda} + K_d s^{\mu}`.

    Parameters
    ----------
    Kp, Ki, Kd : float
        Gains, >= 0, not all 0.
    lam, mu : float
        Orders of the integral and derivative terms, in [0, 1].

    Examples
    --------
    >>> import numpy as np
    >>> f = FopidFactor(1.0, 0.5, 0.5, 0.0, 0.5)                   # 1 + 0.5 s^-0.5
    >>> bool(np.isclose(f.at(1j), 1 + 0.5 * (1j) ** -0.5))
    True
    >>> f.relative_degree, f.leading_gain                         # tends to Kp = 1
    (-0.0, 1.0)
    """

    Kp: float
    Ki: float
    lam: float
    Kd: float
    mu: float

    def __post_init__(self):
        for name in ("Kp", "Ki", "Kd"):
            object.__setattr__(self, name, _v.nonnegative(getattr(self, name), name))
        for name in ("lam", "mu"):
            x = _v.real_scalar(getattr(self, name), name)
            if not 0 <= x <= 1:
                raise ValueError(f"{name} must lie in [0, 1], got {_v.show(x)}")
            object.__setattr__(self, name, x)
        if self.Kp == self.Ki == self.Kd == 0:
            raise ValueError("Kp, Ki and Kd must not all be 0 (the controller would be 0)")

    def _terms(self):
        return ((self.Kp, 0.0), (self.Ki, -self.lam), (self.Kd, self.mu))

    def at(self, s):
        s = _v.complex_points(s, "s")
        return sum(k * _power(e, s) for k, e in self._terms())

    def dlog(self, s):
        s = np.asarray(s, dtype=complex)
        return sum(e * k * _power(e, s) for k, e in self._terms()) / self.at(s)

    def phase_rad(self, w):
        """Continuous phase: every term has a real part >= 0, so the angle is in
        [-pi/2, pi/2]."""
        return np.angle(self.at(1j * _v.omega(w, "w")))

    @property
    def relative_degree(self):
        return -max(e for k, e in self._terms() if k)

    @property
    def leading_gain(self):
        top = -self.relative_degree
        return float(sum(k for k, e in self._terms() if k and e == top))

    @property
    def fractional_pid(self) -> tuple[float, float, float, float, float]:
        """``(Kp, Ki, lam, Kd, mu)``."""
        return (self.Kp, self.Ki, self.lam, self.Kd, self.mu)



@dataclass(frozen=True, eq=False)
class Loop:
    r"""An open loop: a rational part, a product of factors, an exact dead time.

    .. math:: L(s) = R(s)\,\prod_k F_k(s)\,e^{-s\,\mathrm{delay}}

    The loop's gain lives in its rational part (:meth:`scaled` multiplies it). Build
    a loop with :func:`fotools.fractional.exact_loop`, with :func:`as_loop`, or by
    multiplication: ``loop * factor``, ``loop * TransferFunction``, ``loop * loop``,
    ``loop * number`` are loops.

    Parameters
    ----------
    rational : control.TransferFunction, optional
        Rational part (default 1).
    factors : tuple, optional
        The factors (:class:`FractionalFactor`, :class:`OffsetFactor`,
        :class:`ZpkFactor`, :class:`FopidFactor`).
    delay : float, optional
        Dead time in s, >= 0, held exactly (never approximated).

    Notes
    -----
    The phase is *continuous* in :math:`\omega` (summed from the factors' angles,
    not unwrapped from samples), and the logarithmic derivative
    :math:`d\ln L/d\ln\omega` is analytic: its imaginary part is the phase slope of
    the iso-damping condition, its real part the magnitude slope.

    Examples
    --------
    >>> import numpy as np, control as ct, fotools as fo
    >>> s = ct.tf("s")
    >>> L = fo.Loop(1 / (s + 1), (fo.FractionalFactor(0.5),), delay=0.1)
    >>> w = np.array([1.0])
    >>> bool(np.allclose(L.response(w), np.sqrt(1j) / (1j + 1) * np.exp(-0.1j)))
    True
    >>> round(float(L.phase_deg(w)[0]), 3)                        # -45 + 45 - 0.1 rad
    -5.73
    >>> shaped = L * fo.OffsetFactor(0.66, 1.0, power=-1)         # eq. 24's shaper
    >>> len(shaped.factors), shaped.delay
    (2, 0.1)
    """

    rational: ct.TransferFunction = field(default_factory=lambda: ct.tf([1.0], [1.0]))
    factors: tuple = ()
    delay: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "rational", _v.nonzero_tf(self.rational, "rational"))
        if isinstance(self.factors, Factor) or not isinstance(self.factors, tuple | list):
            raise TypeError("factors must be a tuple of factors (FractionalFactor, OffsetFactor, "
                            f"ZpkFactor, FopidFactor), got {type(self.factors).__name__}")
        facs = tuple(self.factors)
        for i, f in enumerate(facs):
            if not isinstance(f, Factor):
                raise TypeError(f"factors[{i}] must be a FractionalFactor, OffsetFactor, "
                                f"ZpkFactor or FopidFactor, got {type(f).__name__}")
        object.__setattr__(self, "factors", facs)
        object.__setattr__(self, "delay", _v.nonnegative(self.delay, "delay"))

    # -- the rational part --------------------------------------------------
    @functools.cached_property
    def _coefficients(self):
        return _v.tf_coefficients(self.rational, "rational part")

    @property
    def num(self) -> np.ndarray:
        """Numerator of the rational part, highest power first."""
        return self._coefficients[0]

    @property
    def den(self) -> np.ndarray:
        """Denominator of the rational part, highest power first."""
        return self._coefficients[1]

    @property
    def is_rational(self) -> bool:
        """True if every factor is rational (the loop is a rational system and a delay)."""
        return all(f.is_rational for f in self.factors)

    @functools.cached_property
    def system(self) -> ct.StateSpace:
        """The rational part times the rational factors, as a well-conditioned state-space
        cascade, without the delay (for simulation).

        Raises
        ------
        ValueError
            If the loop has a fractional factor: realise it first
            (:func:`fotools.realise`).
        """
        if not self.is_rational:
            kinds = sorted({type(f).__name__ for f in self.factors if not f.is_rational})
            raise ValueError("the loop must be rational to be a state-space system, got "
                             f"fractional factors ({', '.join(kinds)}); realise it first")
        if not self.factors:
            return tf_ss(self.rational)
        # one cascade for all rational factors: matching zero and pole groups pair up
        zeros = np.concatenate([f.zeros for f in self.factors])
        poles = np.concatenate([f.poles_ for f in self.factors])
        gain = float(np.prod([f.gain for f in self.factors]))
        return series([tf_ss(self.rational), zpk_ss(zeros, poles, gain)])

    def rational_model(self, name: str = "L") -> tuple:
        """The loop as a python-control system and its delay in s, for the routes that need
        a rational model (the delay-line march, the Routh and marginal-gain searches).

        The rational part alone when there are no factors, else :attr:`system` (the rational
        factors in one cascade). ``name`` is the caller's name for the loop, for the error.

        Raises
        ------
        TypeError
            If the loop has a fractional factor: realise it first (:func:`fotools.realise`).

        Examples
        --------
        >>> import control as ct, fotools as fo
        >>> sys, delay = fo.as_loop(fo.foptd()).rational_model()   # 1/(1.5 s + 1), e^(-s)
        >>> sys.den[0][0].tolist(), delay
        ([1.5, 1.0], 1.0)
        >>> L = fo.Loop(ct.tf([1], [1, 1, 0]), (fo.ZpkFactor([], [-2.0], 1.0),))
        >>> L.rational_model()[0].nstates, round(fo.marginal_gain(L).K_m, 9)  # 1/(s(s+1)(s+2))
        (3, 6.0)
        """
        name = _v.text(name, "name")
        if not self.is_rational:
            raise TypeError(f"{name} has fractional factors ({len(self.fractional())}); realise "
                            "them as rational functions first (fotools.realise)")
        return (self.system if self.factors else self.rational), self.delay

    def fractional(self) -> tuple:
        """The factors that are not rational."""
        return tuple(f for f in self.factors if not f.is_rational)

    # -- on the imaginary axis ------------------------------------------------
    def response(self, omega) -> np.ndarray:
        r"""Complex response :math:`L(j\omega)` at ``omega`` (rad/s), one value each."""
        w = _v.omega(omega)
        _v.polyval_range(w, self.num, self.den)
        return self(1j * w)

    def phase_rad(self, omega) -> np.ndarray:
        r"""Continuous phase in rad at ``omega`` (rad/s).

        The rational part is anchored at its low-frequency phase (its Bode form
        :math:`k' s^l \prod(1 - s/z)/\prod(1 - s/p)`), so a right-half-plane zero
        lags: :math:`(1 - s/2)` has phase :math:`-\arctan(\omega/2)`.
        """
        w = _v.omega(omega)
        num, den = self.num, self.den
        _v.polyval_range(w, num, den)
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
        r"""Magnitude :math:`|L(j\omega)|` at ``omega`` (rad/s)."""
        return np.abs(self.response(omega))

    def log_derivative(self, omega) -> np.ndarray:
        r"""Analytic :math:`d\ln L/d\ln\omega` at ``omega`` (rad/s).

        Its imaginary part is the phase slope in rad per unit of :math:`\ln\omega`;
        its real part is the magnitude slope in nepers per neper (times 20 for dB per
        decade).
        """
        w = _v.omega(omega)
        _v.polyval_range(w, self.num, self.den)
        jw = 1j * w
        return jw * self.dlog_ds(jw) - jw * self.delay

    def frd(self, omega) -> ct.FrequencyResponseData:
        """The response on the grid ``omega`` as :class:`control.FrequencyResponseData`
        (``control.bode_plot`` and ``control.stability_margins`` then work on the exact
        loop, fractional factors and dead time included)."""
        w = np.sort(_v.omega(omega))
        return ct.frd(self.response(w), w)

    # -- in the complex plane -------------------------------------------------
    def __call__(self, s, *, with_delay=True) -> np.ndarray:
        """The loop's value at complex ``s`` (principal branch), with or without its delay."""
        s = np.asarray(s, dtype=complex)
        H = np.polyval(self.num, s) / np.polyval(self.den, s)
        for f in self.factors:
            H = H * f.at(s)
        if with_delay and self.delay:
            H = H * np.exp(-s * self.delay)
        return H

    def dlog_ds(self, s) -> np.ndarray:
        r""":math:`d\ln L/ds` at complex ``s``, without the delay's :math:`-\mathrm{delay}`."""
        s = np.asarray(s, dtype=complex)
        num, den = self.num, self.den
        d = (np.polyval(np.polyder(num), s) / np.polyval(num, s)
             - np.polyval(np.polyder(den), s) / np.polyval(den, s))
        for f in self.factors:
            d = d + f.dlog(s) / s
        return d

    def poles(self) -> list:
        """The loop's poles: the rational part's and the rational factors'."""
        out = list(np.roots(self.den))
        for f in self.factors:
            out += f.poles()
        return out

    def relative_degree(self) -> float:
        r""":math:`\rho` of :math:`L(s) \sim c\,s^{-\rho}` as :math:`|s| \to \infty`
        (without the delay)."""
        return float(self.den.size - self.num.size) + sum(f.relative_degree for f in
                                                          self.factors)

    def leading_gain(self) -> float:
        r""":math:`c` of :math:`L(s) \sim c\,s^{-\rho}` as :math:`|s| \to \infty`."""
        g = self.num[0] / self.den[0]
        for f in self.factors:
            g = g * f.leading_gain
        return float(np.real(g))

    def high_frequency_gain(self) -> float:
        """:math:`L(\\infty)` without the delay: 0 if strictly proper, the limit if of
        relative degree 0.

        Raises
        ------
        ValueError
            If the loop is improper (relative degree < 0).
        """
        rho = self.relative_degree()
        if rho < -1e-12:
            raise ValueError(f"loop must be proper (relative degree >= 0), got relative "
                             f"degree {rho:.6g}")
        return 0.0 if rho > 1e-12 else self.leading_gain()

    def delay_jumps(self, K, n) -> np.ndarray:
        r"""The jump :math:`y(n\tau^+) - y(n\tau^-)` of the closed-loop step response of
        :math:`KL` at the multiples ``n`` (1, 2, ...) of the delay :math:`\tau`.

        :math:`y = \sum_n (-1)^{n+1} f_n(t - n\tau)` with :math:`f_n` the inverse of
        :math:`(KL_0)^n/s`, whose value at :math:`0^+` is :math:`D^n`,
        :math:`D = KL_0(\infty)`; every other term is continuous there. So the jump is
        exactly :math:`(-1)^{n+1} D^n`, 0 for a strictly proper loop.
        """
        D = K * self.high_frequency_gain()
        n = np.asarray(n, dtype=float)
        return np.where(n % 2 == 1, 1.0, -1.0) * D ** n

    def off_axis(self, name: str = "loop") -> Loop:
        """The loop itself, once checked to be evaluable off the imaginary axis.

        Raises
        ------
        ValueError
            If a factor cannot be (:meth:`OffsetFactor.off_axis_problem`); the message
            names the factor.
        """
        for i, f in enumerate(self.factors):
            why = f.off_axis_problem()
            if why:
                raise ValueError(f"{name}.factors[{i}] ({type(f).__name__}): {why}")
        return self

    # -- algebra ----------------------------------------------------------------
    def scaled(self, gain) -> Loop:
        """The same loop times ``gain`` (a real number, not 0)."""
        gain = float(_v.nonzero(gain, "gain"))
        return Loop(self.rational * gain, self.factors, self.delay)

    def times(self, *factors) -> Loop:
        """The loop times more factors."""
        return Loop(self.rational, self.factors + tuple(factors), self.delay)

    def approximated(self, approximant, *, centre) -> Loop:
        r"""The loop with every fractional factor replaced by a rational approximation.

        Each factor's :math:`s^q` becomes ``approximant(q, c)`` at its operating point
        ``c``: :math:`|j\,\mathrm{centre} + a|` for :math:`(s + a)^q`, ``centre`` for
        :math:`s^q + a`. The rational part, the rational factors and the delay are kept.
        :func:`fotools.realise` (Carlson's iteration) and the robustness study of the book (any
        method of :mod:`fotools.approximations`) pass the approximant.

        Parameters
        ----------
        approximant : callable
            ``approximant(q, c) -> (zeros, poles, gain)``, an approximation of
            :math:`s^q` centred at ``c`` rad/s.
        centre : float
            Operating frequency in rad/s, normally the crossover.

        Returns
        -------
        Loop
            A rational loop (:attr:`is_rational`): its factors in zero-pole form.

        Examples
        --------
        >>> import control as ct, fotools as fo
        >>> L = fo.Loop(ct.tf([1], [1, 1]), (fo.OffsetFactor(0.5, 1.0, power=-1),))
        >>> R = L.approximated(fo.approximations.approximant("oustaloup", order=2), centre=1.0)
        >>> R.is_rational, len(R.poles())                         # 1 + (2N + 1) poles
        (True, 6)
        """
        centre, _ = _v.positive(centre, "centre"), _v.function(
            approximant, "approximant", "a function approximant(q, c) -> (zeros, poles, gain)")
        out = []
        for i, f in enumerate(self.factors):
            try:
                out.append(f.approximated(approximant, centre=centre))
            except ValueError as err:
                raise ValueError(f"factors[{i}]: {err} (centre = {_v.show(centre)})") from None
        return Loop(self.rational, tuple(out), self.delay)

    def without_factors(self) -> Loop:
        """The rational part and the delay alone."""
        return Loop(self.rational, (), self.delay)

    def __mul__(self, other):
        if isinstance(other, Loop):
            return Loop(self.rational * other.rational, self.factors + other.factors,
                        self.delay + other.delay)
        if isinstance(other, Factor):
            return self.times(other)
        if _is_plant(other):
            return self * as_loop(other, "other")
        if isinstance(other, ct.TransferFunction | ct.StateSpace):
            return Loop(self.rational * _v.siso_tf(other, "other"), self.factors, self.delay)
        if isinstance(other, numbers.Real) and not isinstance(other, bool):
            return self.scaled(other)
        return NotImplemented

    __rmul__ = __mul__

    def __repr__(self):
        parts = [f"rational={_tf_text(self.rational)}"]
        if self.factors:
            parts.append(f"factors={self.factors!r}")
        if self.delay:
            parts.append(f"delay={self.delay:g}")
        return f"Loop({', '.join(parts)})"


def _is_plant(x) -> bool:
    """A plant with dead time (:class:`fotools.DeadTimePlant`, which this module is below):
    a rational part and a delay."""
    return isinstance(getattr(x, "rational", None), ct.TransferFunction | ct.StateSpace) and \
        hasattr(x, "delay")


def _tf_text(tf) -> str:
    num, den = _v.tf_coefficients(tf, "rational part")
    return f"tf({np.round(num, 6).tolist()}, {np.round(den, 6).tolist()})"


def as_loop(L, name="L") -> Loop:
    """``L`` as a :class:`Loop`: the one coercer every function that takes a loop uses.

    Parameters
    ----------
    L : Loop, FractionalFactor, control.TransferFunction, control.StateSpace or DeadTimePlant
        The open loop: a loop as it is; a single-input single-output continuous-time
        rational system as the rational loop it is; a factor as the loop of that factor
        alone; a plant with dead time as its rational part with the delay held exactly.
    name : str, optional
        The parameter's name in the error message.

    Returns
    -------
    Loop

    Raises
    ------
    TypeError
        If ``L`` is none of these; the message names the parameter and the type.

    See Also
    --------
    fotools.fractional.exact_loop : a loop from its parts.
    fotools.report.measure : every number of a loop, from what this returns.

    Examples
    --------
    >>> import control as ct, fotools as fo
    >>> as_loop(ct.tf([1], [1, 0])).is_rational
    True
    >>> as_loop(fo.foptd()).delay                                 # the paper's eq. 22 plant
    1.0
    >>> as_loop("1/s", "loop")
    Traceback (most recent call last):
    ...
    TypeError: loop must be a fotools.Loop, a factor, a control.TransferFunction or \
StateSpace, or a DeadTimePlant, got str
    """
    name = _v.text(name, "name")
    if isinstance(L, Loop):
        return L
    if isinstance(L, ct.TransferFunction | ct.StateSpace):
        return Loop(rational=_v.nonzero_tf(L, name))
    if _is_plant(L):
        return Loop(rational=_v.nonzero_tf(L.rational, name), delay=_v.nonnegative(L.delay, name +
                                                                                  ".delay"))
    if isinstance(L, Factor):
        return Loop(factors=(L,))
    raise TypeError(f"{name} must be a fotools.Loop, a factor, a control.TransferFunction or "
                    f"StateSpace, or a DeadTimePlant, got {type(L).__name__}")


_RETIRED = ("ExactLoop", "OffsetShapedLoop", "ZpkShapedLoop", "OffsetStagesLoop", "FopidLoop")


def __getattr__(name):  # the loop classes this module had before the one-loop model
    if name not in _RETIRED:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from . import _retired

    return _retired.lookup(__name__, name)
