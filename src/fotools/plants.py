r"""The two plants of the paper's case studies, built from their parameters.

* :func:`dc_motor` -- armature-controlled DC motor, speed over voltage
  (Section III-A, eq. 17), from the physical parameters of the CTMS
  example.
* :func:`foptd` -- first order plus dead time :math:`K e^{-Ls}/(Ts + 1)`
  (Section III-B, eq. 22), returned as a rational part plus an *exact* dead
  time, never a Pade approximation.
"""

from __future__ import annotations

import numbers
from typing import NamedTuple

import control as ct
import numpy as np

from . import _validate as _v
from .loops import as_loop

__all__ = ["dc_motor", "foptd", "DeadTimePlant"]


def dc_motor(*, J=0.01, b=0.1, K=0.01, R=1.0, L=0.5) -> ct.TransferFunction:
    r"""Speed/voltage transfer function of an armature-controlled DC motor.

    .. math::

        G_p(s) = \frac{\Omega(s)}{V(s)} = \frac{K}{(Js + b)(Ls + R) + K^2}

    Parameters
    ----------
    J : float, optional
        Rotor moment of inertia in kg m^2, > 0.
    b : float, optional
        Viscous friction constant in N m s, >= 0.
    K : float, optional
        Motor constant in N m/A (= back-emf constant in V s/rad), > 0.
    R : float, optional
        Armature resistance in ohm, >= 0.
    L : float, optional
        Armature inductance in H, > 0.

    Returns
    -------
    control.TransferFunction
        Second-order plant, speed (rad/s) over armature voltage (V).

    Raises
    ------
    ValueError
        If a parameter is not finite or outside its range.

    See Also
    --------
    foptd : the paper's other plant.
    fotools.controllers.pid : the controller of its loop (eq. 18).

    Notes
    -----
    With the default parameters of Section III-A this is eq. 17 of the paper,
    :math:`0.01/(0.005 s^2 + 0.06 s + 0.1001)`. The paper calls ``b`` a
    "damping ratio"; it is the viscous friction constant of the CTMS model.

    Examples
    --------
    >>> G = dc_motor()
    >>> [round(float(c), 6) for c in G.den[0][0]]
    [0.005, 0.06, 0.1001]
    >>> [round(float(c), 6) for c in G.num[0][0]]
    [0.01]
    """
    J = _v.positive(J, "J")
    b = _v.nonnegative(b, "b")
    K = _v.positive(K, "K")
    R = _v.nonnegative(R, "R")
    L = _v.positive(L, "L")
    return ct.tf([K], [J * L, J * R + b * L, b * R + K * K])


class DeadTimePlant(NamedTuple):
    """A rational plant followed by an exact dead time."""

    rational: ct.TransferFunction
    delay: float

    @property
    def loop(self):
        """The plant as a :class:`~fotools.Loop` (exact dead time)."""
        return as_loop(self)

    #: numpy scalars defer to ``__rmul__`` instead of broadcasting over the tuple's fields
    __array_ufunc__ = None

    def __mul__(self, other):
        """``P * C``: the plant in series with a SISO continuous-time python-control system
        or a real number, as a DeadTimePlant (the product is the rational part, the dead
        time is kept).

        Examples
        --------
        >>> import control as ct
        >>> L = foptd() * ct.tf([1.0, 1.0], [1.0, 0.0])       # PI controller, same delay
        >>> L.delay, L.rational.num[0][0].tolist(), L.rational.den[0][0].tolist()
        (1.0, [5.0, 5.0], [1.5, 1.0, 0.0])
        >>> (2 * foptd()).rational.num[0][0].tolist()
        [10.0]
        """
        return _series(self, other, self, other)

    def __rmul__(self, other):
        """``C * P``, as :meth:`__mul__` (SISO: the order does not matter)."""
        return _series(self, other, other, self)


DeadTimePlant.rational.__doc__ = 'The delay-free part (control.TransferFunction).'
DeadTimePlant.delay.__doc__ = 'Dead time in seconds (float).'


def _series(plant, other, left, right) -> DeadTimePlant:
    """``left * right``, one of them ``plant``: a DeadTimePlant with the product as its
    rational part, or a TypeError naming both operand types."""
    name = f"the {type(other).__name__} multiplying the DeadTimePlant"
    if isinstance(other, ct.TransferFunction | ct.StateSpace):
        factor = _v.siso_tf(other, name)  # SISO, continuous time, finite real coefficients
        rational = factor * plant.rational if left is other else plant.rational * factor
    elif isinstance(other, numbers.Real | np.floating | np.integer) and not isinstance(
            other, bool | np.bool_):
        rational = plant.rational * _v.nonzero(other, name)
    else:
        hint = (" (for two plants in series, DeadTimePlant(P1.rational * P2.rational, "
                "P1.delay + P2.delay))" if isinstance(other, DeadTimePlant) else "")
        raise TypeError(f"unsupported operand types for *: {type(left).__name__!r} and "
                        f"{type(right).__name__!r}; a DeadTimePlant multiplies a "
                        "control.TransferFunction, a control.StateSpace or a real number"
                        f"{hint}")
    return DeadTimePlant(rational, plant.delay)


def foptd(*, K=5.0, T=1.5, delay=1.0) -> DeadTimePlant:
    r"""First order plus dead time plant :math:`K e^{-s\,\mathrm{delay}}/(Ts + 1)`.

    Parameters
    ----------
    K : float, optional
        Static gain, not 0.
    T : float, optional
        Time constant in s, > 0.
    delay : float, optional
        Dead time in s, >= 0 (called ``delay`` everywhere in fotools).

    Returns
    -------
    DeadTimePlant
        ``.rational`` is :math:`K/(Ts+1)`, ``.delay`` is ``delay`` in seconds and
        ``.loop`` the exact plant as a :class:`~fotools.Loop`.

    Raises
    ------
    ValueError
        If K = 0, T <= 0, delay < 0 or a value is not finite.

    See Also
    --------
    dc_motor : the paper's other plant.
    DeadTimePlant : what it returns.
    fotools.fractional.exact_loop : the plant in an exact loop, dead time kept.

    Notes
    -----
    The defaults give eq. 22 of the paper, :math:`5 e^{-s}/(1.5 s + 1)`, a
    "balanced" plant (its dead time close to T).

    Examples
    --------
    >>> import numpy as np
    >>> P = foptd()
    >>> P.delay
    1.0
    >>> H = P.loop.response(1.0)[0]          # exact: 5 e^{-j}/(1.5 j + 1)
    >>> bool(np.isclose(H, 5 * np.exp(-1j) / (1.5j + 1)))
    True
    """
    K = _v.nonzero(K, "K")
    T = _v.positive(T, "T")
    delay = _v.nonnegative(delay, "delay")
    return DeadTimePlant(ct.tf([K], [T, 1.0]), delay)
