r"""Exact frequency responses of fractional-order factors and loops.

A loop in this book is a product of three kinds of parts:

* a rational transfer function (plant, PID controller, realised shapers),
* exact fractional factors :math:`K (s + a)^q` evaluated on the principal branch,
* a dead time :math:`e^{-sL}`.

:class:`fotools.Loop` (:mod:`fotools.loops`) holds such a product and evaluates it exactly at
:math:`s = j\omega`. Its phase is *continuous* in :math:`\omega` (built from
pole, zero and factor angles, not unwrapped from samples), and its logarithmic
derivative :math:`d \ln L / d \ln \omega` is analytic, so the phase slope used
by the iso-damping metrics needs no finite differences.
"""

from __future__ import annotations

import numbers

import control as ct
import numpy as np

from . import _validate as _v
from .loops import FractionalFactor, Loop, as_loop

__all__ = ["fractional_response", "exact_loop", "exact_frd"]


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
        If q, a or K is not finite, a < 0, K = 0, any omega <= 0, or the response
        overflows a float (a large abs(q) far from 1 rad/s).

    See Also
    --------
    fotools.loops.FractionalFactor : the same factor as an object.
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
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is refused below
        H = FractionalFactor(q, a=a, K=K).response(omega)
    if not np.all(np.isfinite(H)):
        w = np.atleast_1d(np.asarray(omega, dtype=float))[~np.isfinite(H)][0]
        raise ValueError(f"K (j omega + a)^q overflows a float at q={float(q)!r}, "
                         f"omega={float(w)!r} rad/s (a={float(a)!r}, K={float(K)!r}): "
                         "|K| |j omega + a|^q must stay below 1.8e308")
    return H


def exact_loop(*parts, delay=0.0) -> Loop:
    """Multiply rational parts, factors and loops into one :class:`~fotools.Loop`.

    Parameters
    ----------
    *parts : TransferFunction, StateSpace, DeadTimePlant, Loop, a factor or float
        Factors of the loop, in any order (a factor: :class:`~fotools.FractionalFactor`,
        :class:`~fotools.OffsetFactor`, :class:`~fotools.ZpkFactor` or
        :class:`~fotools.FopidFactor`).
    delay : float, optional
        Extra dead time in seconds, >= 0.

    Returns
    -------
    Loop

    Raises
    ------
    TypeError
        If a part is of another type.

    See Also
    --------
    fotools.loops.Loop : what it returns.
    fotools.realisation.realise : a rational realisation of it.

    Examples
    --------
    >>> import control as ct
    >>> L = exact_loop(ct.tf([5], [1.5, 1]), FractionalFactor(-0.66, a=1.0), delay=1.0)
    >>> L.delay, len(L.factors)
    (1.0, 1)
    """
    loop = Loop(delay=delay)
    for i, part in enumerate(parts):
        if isinstance(part, numbers.Real) and not isinstance(part, bool):
            part = _v.nonzero(part, f"parts[{i}]")
        elif isinstance(part, ct.TransferFunction | ct.StateSpace) or hasattr(part, "delay"):
            part = as_loop(part, f"parts[{i}]")  # SISO, continuous time, not zero: by name
        prod = loop.__mul__(part)
        if prod is NotImplemented:
            raise TypeError(
                f"parts[{i}] must be a TransferFunction, StateSpace, DeadTimePlant, Loop, "
                f"factor or number, got {type(part).__name__}"
            )
        loop = prod
    return loop


def exact_frd(*parts, omega, delay=0.0) -> ct.FrequencyResponseData:
    """Exact response of a product of parts as :class:`control.FrequencyResponseData`.

    ``ct.bode_plot`` and ``ct.stability_margins`` then work on the exact loop,
    fractional factors and dead time included.

    Parameters
    ----------
    *parts : TransferFunction, Loop, a factor or float
        As in :func:`exact_loop`.
    omega : array_like
        Frequencies in rad/s, all > 0.
    delay : float, optional
        Dead time in seconds, >= 0.

    See Also
    --------
    exact_loop : the same product as a :class:`~fotools.Loop`.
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


def __getattr__(name):  # ExactLoop lived here before the one-loop model
    if name != "ExactLoop":
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from . import _retired

    return _retired.lookup(__name__, name)
