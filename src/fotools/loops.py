r"""One loop model: the :class:`Loop` protocol and the loops built on an exact loop.

Every open loop of the book, the paper's two cases and the designed and FO-PID loops
alike, is evaluated exactly at :math:`s = j\omega` through the same small interface,
:class:`Loop`. The metrics of :mod:`fotools.isodamping` (crossover, phase margin,
phase slope, flat band), :func:`fotools.fractional_step`, :func:`fotools.loop_stable`,
:mod:`fotools.robustness` and :mod:`fotools.design` take any :class:`Loop`; a
rational ``control.TransferFunction`` or ``StateSpace`` is read as the loop it is
(:func:`as_loop`).

The loops:

* :class:`~fotools.fractional.ExactLoop` (in :mod:`fotools.fractional`): a rational
  part times exact factors :math:`K(s + a)^q` times a dead time; the base of all the
  others;
* :class:`OffsetShapedLoop`: an exact loop divided by an offset factor
  :math:`K(s^q + a)` (the paper's eq. 24 shaper :math:`1/(s^{0.66} + 1)`);
* :class:`ZpkShapedLoop`: an exact loop times a rational shaper kept in zero-pole form
  (high-order Carlson and Oustaloup realisations);
* :class:`OffsetStagesLoop`: an exact loop times offset stages
  :math:`\prod_i (s^{q_i} + a_i)` (the designer's offset form, eq. 9);
* :class:`FopidLoop`: an exact loop times :math:`K_p + K_i s^{-\lambda} + K_d s^{\mu}`.

A loop is scaled one way, ``loop.scaled(gain)``: the same loop with its response
multiplied by ``gain``. Data flows one way: plants and controllers make loops, loops
make responses, the metrics read the responses, and the design builds on the metrics;
this module imports none of the metrics, the cases or the design.

The exact step response and the stability counts (:func:`fotools.fractional_step`,
:func:`fotools.loop_at`, :func:`fotools.rhp_zero_count`, :func:`fotools.loop_stable`)
evaluate a loop off the imaginary axis too; the loops that allow it say how with
``laplace_parts()``: every loop of this module and :class:`~fotools.fractional.ExactLoop`.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import control as ct
import numpy as np

from . import _validate as _v
from ._angles import root_angle
from ._laplace import LaplaceParts
from ._statespace import series, tf_ss, zpk_ss
from .fractional import ExactLoop
from .plants import DeadTimePlant

__all__ = ["Loop", "as_loop", "OffsetShapedLoop", "ZpkShapedLoop", "OffsetStagesLoop",
           "FopidLoop"]


@runtime_checkable
class Loop(Protocol):
    r"""An open loop :math:`L(j\omega)` evaluated exactly: the interface every metric reads.

    Any object with these members is a loop (``isinstance(x, Loop)`` checks that they
    are there); :class:`~fotools.fractional.ExactLoop` is one without naming this
    class, the loops of this module subclass it to inherit :meth:`phase_deg`,
    :meth:`magnitude` and :meth:`frd`. Every method takes frequencies ``omega`` in
    rad/s (a float or an array, all > 0) and returns one value per frequency (1-D).

    Attributes
    ----------
    delay : float
        Dead time of the loop in s, held exactly (never approximated).

    Notes
    -----
    The phase is *continuous* in :math:`\omega` (built from the angles of the
    loop's factors, not unwrapped from samples), and the logarithmic derivative
    :math:`d\ln L/d\ln\omega` is analytic: its imaginary part is the phase slope
    of the iso-damping condition, its real part the magnitude slope.

    Examples
    --------
    >>> import numpy as np, control as ct, fotools as fo
    >>> L = fo.exact_loop(ct.tf([1], [1, 1]), delay=0.5)        # e^{-0.5 s}/(s + 1)
    >>> isinstance(L, Loop), isinstance(ct.tf([1], [1, 1]), Loop)
    (True, False)
    >>> w = np.array([1.0])
    >>> bool(np.isclose(L.scaled(3.0).response(w)[0], 3 * L.response(w)[0]))
    True
    >>> round(float(L.phase_deg(w)[0]), 3)                      # -45 deg - 0.5 rad
    -73.648
    """

    @property
    def delay(self) -> float:
        """Dead time in s."""
        ...

    def response(self, omega) -> np.ndarray:
        r"""Complex response :math:`L(j\omega)` at ``omega`` (rad/s)."""
        ...

    def phase_rad(self, omega) -> np.ndarray:
        """Continuous phase in rad at ``omega`` (rad/s)."""
        ...

    def log_derivative(self, omega) -> np.ndarray:
        r"""Analytic :math:`d\ln L/d\ln\omega` at ``omega`` (rad/s)."""
        ...

    def scaled(self, gain) -> Loop:
        """The same loop with its response multiplied by ``gain`` (a real number, not 0)."""
        ...

    def phase_deg(self, omega) -> np.ndarray:
        """Continuous phase in degrees at ``omega`` (rad/s)."""
        return np.degrees(self.phase_rad(omega))

    def magnitude(self, omega) -> np.ndarray:
        r"""Magnitude :math:`|L(j\omega)|` at ``omega`` (rad/s)."""
        return np.abs(self.response(omega))

    def frd(self, omega) -> ct.FrequencyResponseData:
        """The response on the grid ``omega`` as :class:`control.FrequencyResponseData`.

        ``control.bode_plot`` and ``control.stability_margins`` then work on the
        exact loop, fractional factors and dead time included.
        """
        w = np.sort(_v.omega(omega))
        return ct.frd(self.response(w), w)


def as_loop(L, name="L") -> Loop:
    """``L`` as a :class:`Loop`: a loop as it is, a rational system as an exact loop.

    Parameters
    ----------
    L : Loop, control.TransferFunction, control.StateSpace or DeadTimePlant
        The open loop (a rational system must be single-input single-output; a plant
        with dead time is its rational part with the delay held exactly).
    name : str, optional
        The parameter's name in the error message.

    Returns
    -------
    Loop

    Raises
    ------
    TypeError
        If ``L`` is neither a :class:`Loop` nor a rational system; the message
        names the parameter and the type received.

    See Also
    --------
    Loop : the protocol of what it returns.

    Examples
    --------
    >>> import control as ct
    >>> type(as_loop(ct.tf([1], [1, 0]))).__name__
    'ExactLoop'
    >>> as_loop("1/s", "loop")
    Traceback (most recent call last):
    ...
    TypeError: loop must be a fotools.loops.Loop (ExactLoop, OffsetShapedLoop, ZpkShapedLoop, \
OffsetStagesLoop, FopidLoop) or a control.TransferFunction or StateSpace, got str
    """
    if type(L) in _LOOP_CLASSES:  # the package's own loops: no attribute-by-attribute check
        return L
    if isinstance(L, ct.TransferFunction | ct.StateSpace):
        return ExactLoop(rational=_v.siso_tf(L, name))
    if isinstance(L, DeadTimePlant):  # a rational plant and its exact delay
        return ExactLoop(rational=_v.siso_tf(L.rational, name), delay=L.delay)
    if isinstance(L, Loop):
        return L
    raise TypeError(f"{name} must be a fotools.loops.Loop (ExactLoop, OffsetShapedLoop, "
                    "ZpkShapedLoop, OffsetStagesLoop, FopidLoop) or a control.TransferFunction "
                    f"or StateSpace, got {type(L).__name__}")


class _OnExactLoop(Loop):
    """A loop built on an :class:`~fotools.fractional.ExactLoop` ``base``, which holds its delay."""

    base: ExactLoop

    @property
    def delay(self) -> float:
        """Dead time of the loop in s (that of ``base``)."""
        return self.base.delay


def _offset_power(q, w):
    r""":math:`(j\omega)^q` on the principal branch (the :math:`s^q` of an offset factor)."""
    return np.exp(q * np.log(1j * w))


@dataclass(frozen=True)
class OffsetShapedLoop(_OnExactLoop):
    r"""An exact loop divided by an offset factor: :math:`L(s)/(K(s^q + a))`.

    Eq. 24's shaper :math:`1/(s^{0.66} + 1)` is not a product of
    :math:`(s+a)^q` factors, so :class:`~fotools.fractional.ExactLoop` cannot
    hold it; this class is a :class:`Loop`, so every metric accepts it.

    Parameters
    ----------
    base : ExactLoop
        The rest of the loop (controller, plant, delay).
    q : float
        Order of the offset factor, in (-1, 1), not 0.
    a : float
        Offset, >= 0.
    K : float, optional
        Gain, > 0.

    Examples
    --------
    >>> import numpy as np, fotools as fo
    >>> L = OffsetShapedLoop(fo.exact_loop(), 0.5, 1.0)          # 1/(sqrt(s) + 1)
    >>> bool(np.isclose(L.response(4.0)[0], 1 / (np.sqrt(4j) + 1)))
    True
    """

    base: ExactLoop
    q: float
    a: float
    K: float = 1.0

    def __post_init__(self):
        if not isinstance(self.base, ExactLoop):
            raise TypeError(f"base must be an ExactLoop, got {type(self.base).__name__}")
        object.__setattr__(self, "q", _v.order_q(self.q))
        object.__setattr__(self, "a", _v.nonnegative(self.a, "a"))
        object.__setattr__(self, "K", _v.positive(self.K, "K"))

    def _offset(self, w):
        return self.K * (_offset_power(self.q, w) + self.a)

    def response(self, omega) -> np.ndarray:
        """Complex response at ``omega`` (rad/s)."""
        w = _v.omega(omega)
        return self.base.response(w) / self._offset(w)

    def phase_rad(self, omega) -> np.ndarray:
        """Continuous phase in rad (the offset factor's angle stays in (0, q pi/2))."""
        w = _v.omega(omega)
        return self.base.phase_rad(w) - np.angle(self._offset(w))

    def log_derivative(self, omega) -> np.ndarray:
        r"""Analytic :math:`d\ln L/d\ln\omega`; the offset factor gives :math:`q s^q/(s^q + a)`."""
        w = _v.omega(omega)
        sq = _offset_power(self.q, w)
        return self.base.log_derivative(w) - self.q * sq / (sq + self.a)

    def laplace_parts(self) -> LaplaceParts:
        """The loop as a function of complex s: the parts of the base
        (:meth:`~fotools.fractional.ExactLoop.laplace_parts`) times the offset factor."""
        return self.base.laplace_parts().times(offset=(self.q, self.a, self.K))

    def scaled(self, gain) -> OffsetShapedLoop:
        """The same loop times ``gain`` (a real number, not 0)."""
        return OffsetShapedLoop(self.base.scaled(gain), self.q, self.a, self.K)


@dataclass(frozen=True, eq=False)
class ZpkShapedLoop(_OnExactLoop):
    r"""An exact loop times a rational shaper kept in zero-pole-gain form.

    For high-order realised shapers (Carlson approximants of order 10-40),
    whose expanded polynomials are inaccurate in floating point. The phase is
    continuous (summed root angles) and ``system`` is a well-conditioned
    state-space cascade of base and shaper, for simulation.

    Parameters
    ----------
    base : ExactLoop
        The rest of the loop (rational part and delay; no fractional factors).
    zeros, poles : array_like
        Zeros and poles of the shaper (left half-plane).
    gain : float
        Its gain: shaper = gain * prod(s - z)/prod(s - p).

    Examples
    --------
    >>> import numpy as np, fotools as fo
    >>> L = ZpkShapedLoop(fo.exact_loop(), [-1.0], [-2.0], 3.0)      # 3 (s+1)/(s+2)
    >>> bool(np.isclose(L.response(1.0)[0], 3 * (1j + 1) / (1j + 2)))
    True
    """

    base: ExactLoop
    zeros: np.ndarray
    poles: np.ndarray
    gain: float

    def __post_init__(self):
        if not isinstance(self.base, ExactLoop) or self.base.factors:
            raise TypeError("base must be an ExactLoop without fractional factors, got "
                            + (f"{type(self.base).__name__}" if not isinstance(self.base, ExactLoop)
                               else f"one with {len(self.base.factors)} factor(s)"))
        object.__setattr__(self, "zeros", np.asarray(self.zeros, dtype=complex))
        object.__setattr__(self, "poles", np.asarray(self.poles, dtype=complex))
        object.__setattr__(self, "gain", _v.nonzero(self.gain, "gain"))
        if self.zeros.size > self.poles.size:
            raise ValueError("the shaper must be proper: more zeros than poles")

    @functools.cached_property
    def system(self) -> ct.StateSpace:
        """Rational part (base times shaper) as a state-space cascade, without the delay."""
        return series([tf_ss(self.base.rational), zpk_ss(self.zeros, self.poles, self.gain)])

    def response(self, omega) -> np.ndarray:
        """Complex response at ``omega`` (rad/s)."""
        w = _v.omega(omega)
        jw = 1j * w[:, None]
        shaper = self.gain * np.prod(jw - self.zeros, axis=1) / np.prod(jw - self.poles, axis=1)
        return self.base.response(w) * shaper

    def phase_rad(self, omega) -> np.ndarray:
        """Continuous phase in rad."""
        w = _v.omega(omega)
        ph = self.base.phase_rad(w) + (np.pi if self.gain < 0 else 0.0)
        for z in self.zeros:
            ph = ph + root_angle(z, w)
        for p in self.poles:
            ph = ph - root_angle(p, w)
        return ph

    def log_derivative(self, omega) -> np.ndarray:
        r"""Analytic :math:`d\ln L/d\ln\omega`."""
        w = _v.omega(omega)
        jw = 1j * w[:, None]
        d = np.sum(jw / (jw - self.zeros), axis=1) - np.sum(jw / (jw - self.poles), axis=1)
        return self.base.log_derivative(w) + d

    def laplace_parts(self) -> LaplaceParts:
        """The loop as a function of complex s: the parts of the base
        (:meth:`~fotools.fractional.ExactLoop.laplace_parts`) times the zpk shaper."""
        return self.base.laplace_parts().times(zpk=(self.zeros, self.poles, self.gain))

    def scaled(self, gain) -> ZpkShapedLoop:
        """The same loop times ``gain`` (a real number, not 0)."""
        return ZpkShapedLoop(self.base.scaled(gain), self.zeros, self.poles, self.gain)


@dataclass(frozen=True, eq=False)
class OffsetStagesLoop(_OnExactLoop):
    r"""An exact loop times offset stages: :math:`L_0(s)\prod_i (s^{q_i} + a_i)^{p_i}`.

    The offset form of :func:`fotools.flat_phase` (eq. 9, every :math:`p_i = 1`), and
    the offset stages of :class:`fotools.widgets.LoopExplorer` (:math:`p_i = -1` is
    eq. 24's :math:`1/(s^q + a)`).

    Parameters
    ----------
    base : ExactLoop
        The rest of the loop (controller, plant, delay).
    stages : tuple
        The stages, each with an order ``q`` and an offset ``a``
        (:class:`fotools.design.ShaperStage`).
    powers : tuple of int, optional
        The power of each stage, 1 or -1 (default: 1 for every stage).

    Examples
    --------
    >>> import numpy as np, fotools as fo
    >>> L = OffsetStagesLoop(fo.exact_loop(), (fo.ShaperStage(0.5, 1.0),))
    >>> bool(np.isclose(L.response(4.0)[0], np.sqrt(4j) + 1))
    True
    >>> inverse = OffsetStagesLoop(fo.exact_loop(), (fo.ShaperStage(0.5, 1.0),), powers=(-1,))
    >>> bool(np.isclose(inverse.response(4.0)[0], 1 / (np.sqrt(4j) + 1)))
    True
    """

    base: ExactLoop
    stages: tuple
    powers: tuple = ()

    def __post_init__(self):
        if not isinstance(self.base, ExactLoop):
            raise TypeError(f"base must be an ExactLoop, got {type(self.base).__name__}")
        stages = tuple(self.stages)
        powers = tuple(self.powers) if self.powers else (1,) * len(stages)
        if len(powers) != len(stages) or any(p not in (1, -1) for p in powers):
            raise ValueError(f"powers must hold 1 or -1 for each of the {len(stages)} stages, "
                             f"got {self.powers!r}")
        object.__setattr__(self, "stages", stages)
        object.__setattr__(self, "powers", tuple(int(p) for p in powers))

    def response(self, omega) -> np.ndarray:
        """Complex response at ``omega`` (rad/s)."""
        w = _v.omega(omega)
        out = self.base.response(w)
        for st, p in zip(self.stages, self.powers, strict=True):
            factor = _offset_power(st.q, w) + st.a
            out = out * factor if p > 0 else out / factor
        return out

    def phase_rad(self, omega) -> np.ndarray:
        """Continuous phase in rad (each offset factor's angle lies between 0 and q pi/2)."""
        w = _v.omega(omega)
        ph = self.base.phase_rad(w)
        for st, p in zip(self.stages, self.powers, strict=True):
            ph = ph + p * np.angle(_offset_power(st.q, w) + st.a)
        return ph

    def log_derivative(self, omega) -> np.ndarray:
        r"""Analytic :math:`d\ln L/d\ln\omega`; a stage adds :math:`p\,q s^q/(s^q + a)`."""
        w = _v.omega(omega)
        d = self.base.log_derivative(w)
        for st, p in zip(self.stages, self.powers, strict=True):
            z = _offset_power(st.q, w)
            d = d + p * (st.q * z / (z + st.a))
        return d

    def laplace_parts(self) -> LaplaceParts:
        """The loop as a function of complex s: the parts of the base
        (:meth:`~fotools.fractional.ExactLoop.laplace_parts`) times each stage.

        Raises
        ------
        ValueError
            If a stage has an order outside (-1, 1) or a negative offset: then
            :math:`s^q + a` can vanish on the principal sheet, and the count of
            closed-loop poles would miss it.
        """
        parts = self.base.laplace_parts()
        for i, (st, p) in enumerate(zip(self.stages, self.powers, strict=True)):
            if not (-1.0 < st.q < 1.0 and st.q != 0.0 and st.a >= 0.0):
                raise ValueError(f"stages[{i}] must have q in (-1, 1), not 0, and a >= 0 to "
                                 f"be evaluated off the imaginary axis, got q={_v.show(st.q)}, "
                                 f"a={_v.show(st.a)}")
            q, a = float(st.q), float(st.a)
            parts = parts.times(stage=(q, a)) if p > 0 else parts.times(offset=(q, a, 1.0))
        return parts

    def scaled(self, gain) -> OffsetStagesLoop:
        """The same loop times ``gain`` (a real number, not 0)."""
        return OffsetStagesLoop(self.base.scaled(gain), self.stages, self.powers)


@dataclass(frozen=True)
class FopidLoop(_OnExactLoop):
    r"""An exact loop times :math:`K_p + K_i s^{-\lambda} + K_d s^{\mu}` (:mod:`fotools.fopid`).

    Parameters
    ----------
    base : ExactLoop
        The plant (and any delay).
    Kp, Ki, Kd : float
        Gains, >= 0.
    lam, mu : float
        Orders of the integral and derivative terms, in [0, 1].

    Examples
    --------
    >>> import numpy as np, control as ct, fotools as fo
    >>> L = FopidLoop(fo.exact_loop(ct.tf([1], [1, 1])), 1.0, 0.5, 0.5, 0.0, 0.5)
    >>> complex(np.round(L.response(1.0)[0], 6)) == complex(np.round(
    ...     (1 + 0.5 * (1j) ** -0.5) / (1j + 1), 6))
    True
    """

    base: ExactLoop
    Kp: float
    Ki: float
    lam: float
    Kd: float
    mu: float

    def __post_init__(self):
        if not isinstance(self.base, ExactLoop):
            raise TypeError(f"base must be an ExactLoop, got {type(self.base).__name__}")
        for name in ("Kp", "Ki", "Kd"):
            object.__setattr__(self, name, _v.nonnegative(getattr(self, name), name))
        for name in ("lam", "mu"):
            x = _v.real_scalar(getattr(self, name), name)
            if not 0 <= x <= 1:
                raise ValueError(f"{name} must lie in [0, 1], got {x!r}")
            object.__setattr__(self, name, x)

    def controller(self, s) -> np.ndarray:
        """:math:`C(s)` at complex points (principal branch)."""
        s = np.asarray(s, dtype=complex)
        return (self.Kp + self.Ki * np.exp(-self.lam * np.log(s))
                + self.Kd * np.exp(self.mu * np.log(s)))

    def response(self, omega) -> np.ndarray:
        """Complex response at ``omega`` (rad/s)."""
        w = _v.omega(omega)
        return self.base.response(w) * self.controller(1j * w)

    def phase_rad(self, omega) -> np.ndarray:
        """Continuous phase in rad (C's real part is positive, so its angle is in (-pi/2, pi/2))."""
        w = _v.omega(omega)
        return self.base.phase_rad(w) + np.angle(self.controller(1j * w))

    def log_derivative(self, omega) -> np.ndarray:
        r""":math:`d\ln L/d\ln\omega`, analytic."""
        w = _v.omega(omega)
        s = 1j * w
        dC = (-self.lam * self.Ki * np.exp(-self.lam * np.log(s))
              + self.mu * self.Kd * np.exp(self.mu * np.log(s)))
        return self.base.log_derivative(w) + dC / self.controller(s)

    def laplace_parts(self) -> LaplaceParts:
        """The loop as a function of complex s: the parts of the base
        (:meth:`~fotools.fractional.ExactLoop.laplace_parts`) times the FO-PID factor."""
        return self.base.laplace_parts().times(pid=self.fractional_pid)

    def scaled(self, gain) -> FopidLoop:
        """The same loop times ``gain`` (a real number, not 0)."""
        return FopidLoop(self.base.scaled(gain), self.Kp, self.Ki, self.lam, self.Kd, self.mu)

    @property
    def fractional_pid(self) -> tuple[float, float, float, float, float]:
        """``(Kp, Ki, lam, Kd, mu)``: the factor :func:`fotools.fractional_step` multiplies
        :attr:`base` by."""
        return (self.Kp, self.Ki, self.lam, self.Kd, self.mu)


_LOOP_CLASSES = frozenset({ExactLoop, OffsetShapedLoop, ZpkShapedLoop, OffsetStagesLoop,
                           FopidLoop})
