r"""Oustaloup's recursive approximation of :math:`s^q`, the standard alternative to Carlson's.

Over a band :math:`[\omega_b, \omega_h]` Oustaloup's filter places ``2N+1``
real zero-pole pairs in a geometric progression (Oustaloup et al., 2000),

.. math::

   s^q \approx K \prod_{k=-N}^{N} \frac{s + \omega'_k}{s + \omega_k},\qquad
   \omega'_k = \omega_b\, r^{\frac{k + N + (1-q)/2}{2N+1}},\quad
   \omega_k = \omega_b\, r^{\frac{k + N + (1+q)/2}{2N+1}},\quad
   K = \omega_h^{\,q},

with :math:`r = \omega_h/\omega_b`. Unlike Carlson's iteration
(:func:`fotools.carlson`) it works for any real order :math:`q \in (-1, 1)`
with a fixed number of states (``2N+1``), and its zeros and poles are known in
closed form, so no root finding is needed.

Convention: ``order`` is :math:`N`; the filter has :math:`2N + 1` zero-pole
pairs and :math:`2N + 1` states.

Accuracy. Two errors add up: a ripple that falls as ``order`` grows (about
one zero-pole pair per decade of band is needed), and an *edge* error from
the missing pairs outside the band, about :math:`|q|\arctan(10^{-m})` rad
at :math:`m` decades inside the nearer band edge (:math:`|q| \cdot 5.7` degrees
one decade inside, :math:`|q| \cdot 0.57` degrees two decades inside),
whatever the order. So choose the band two decades wider than the frequencies of interest
on each side.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import control as ct
import numpy as np

from . import _validate as _v
from ._statespace import zpk_ss

__all__ = ["OUSTALOUP_MAX_TF_ORDER", "OustaloupZpk", "oustaloup", "oustaloup_zpk"]

#: Largest ``order`` for which :func:`oustaloup` returns an expanded transfer
#: function (2N + 1 = 9 states; expanded polynomials of higher degree lose accuracy).
OUSTALOUP_MAX_TF_ORDER = 4
_MAX_ZPK_ORDER = 30


class OustaloupZpk(NamedTuple):
    """Zeros, poles (rad/s, all real and negative) and gain of Oustaloup's filter.

    ``ss()`` returns it as a well-conditioned state-space cascade of
    first- and second-order sections, for any order.
    """

    zeros: np.ndarray
    poles: np.ndarray
    gain: float

    def response(self, omega) -> np.ndarray:
        """Complex response at ``omega`` (rad/s), from the factored form."""
        w = _v.omega(omega)
        jw = 1j * w[:, None]
        return self.gain * np.prod((jw - self.zeros) / (jw - self.poles), axis=1)

    def ss(self) -> ct.StateSpace:
        """The filter as a cascade of sections (:class:`control.StateSpace`)."""
        return zpk_ss(self.zeros, self.poles, self.gain)


def oustaloup_zpk(q, *, w_low, w_high, order) -> OustaloupZpk:
    r"""Zeros, poles and gain of Oustaloup's approximation of :math:`s^q` over ``[w_low, w_high]``.

    Parameters
    ----------
    q : float
        Order in (-1, 1), not 0 (q > 0 differentiates, q < 0 integrates).
    w_low, w_high : float
        Band in rad/s, ``0 < w_low < w_high``.
    order : int
        :math:`N` in 1..30; the filter has :math:`2N + 1` zero-pole pairs.

    Returns
    -------
    OustaloupZpk

    Raises
    ------
    ValueError
        If q is outside (-1, 1) or 0, a band edge is not > 0, ``w_low >=
        w_high``, or ``order`` is outside 1..30.

    See Also
    --------
    oustaloup : the approximant as a transfer function.

    Notes
    -----
    The formula of the module docstring. The gain
    :math:`\omega_h^q` makes :math:`|H(j\sqrt{\omega_b\omega_h})|` equal
    :math:`(\omega_b\omega_h)^{q/2}` exactly (the zeros and poles are
    symmetric about the centre on a log scale).

    References
    ----------
    A. Oustaloup, F. Levron, B. Mathieu, F. M. Nanot, "Frequency-band
    complex noninteger differentiator: characterization and synthesis",
    IEEE Trans. Circuits Syst. I 47(1), 2000, 25-39.

    Examples
    --------
    >>> H = oustaloup_zpk(0.5, w_low=0.01, w_high=100.0, order=2)
    >>> len(H.zeros), len(H.poles)
    (5, 5)
    >>> round(float(abs(H.response(1.0)[0])), 12)          # |(j 1)^0.5| = 1 at the centre
    1.0
    """
    q = _v.order_q(q)
    lo = _v.positive(w_low, "w_low")
    hi = _v.positive(w_high, "w_high")
    if lo >= hi:
        raise ValueError(f"w_low must be < w_high, got w_low={w_low!r}, w_high={w_high!r}")
    n = _v.integer(order, "order", minimum=1, maximum=_MAX_ZPK_ORDER)
    k = np.arange(-n, n + 1, dtype=float)
    ratio = hi / lo
    w_zero = lo * ratio ** ((k + n + 0.5 * (1.0 - q)) / (2 * n + 1))
    w_pole = lo * ratio ** ((k + n + 0.5 * (1.0 + q)) / (2 * n + 1))
    return OustaloupZpk(-w_zero, -w_pole, float(hi**q))


def oustaloup(q, *, w_low, w_high, order) -> ct.TransferFunction:
    r"""Oustaloup's approximation of :math:`s^q` over ``[w_low, w_high]`` as a transfer function.

    Parameters
    ----------
    q : float
        Order in (-1, 1), not 0.
    w_low, w_high : float
        Band in rad/s, ``0 < w_low < w_high``.
    order : int
        :math:`N` in 1..4 (:data:`OUSTALOUP_MAX_TF_ORDER`); the result has
        :math:`2N + 1` zero-pole pairs. For higher orders use
        :func:`oustaloup_zpk` and its ``ss()`` cascade: expanded polynomials
        of degree above about 10 lose accuracy in floating point.

    Returns
    -------
    control.TransferFunction
        Stable and minimum phase (all zeros and poles real and negative),
        of degree :math:`2N + 1` over :math:`2N + 1`.

    Raises
    ------
    ValueError
        If q is outside (-1, 1) or 0, ``w_low >= w_high``, an edge is not
        > 0, ``order`` is outside 1..4, or the edges are so far from 1 rad/s
        that the expanded coefficients leave floating point
        (:math:`(2N+1)\max|\log_{10}\omega| > 250`).

    See Also
    --------
    oustaloup_zpk : its zeros, poles and gain.
    fotools.carlson : Carlson's Newton-iteration approximant.
    fotools.approximations.approximation_error : its largest gain and phase error on a band.

    Notes
    -----
    See the module docstring for the formula and the error: the phase stays
    within about :math:`|q|(0.57 + \text{ripple})` degrees of :math:`90q`
    from two decades inside the band edges, the ripple falling with the order.

    Examples
    --------
    >>> import numpy as np
    >>> H = oustaloup(0.5, w_low=1e-3, w_high=1e3, order=4)
    >>> phase = np.degrees(np.angle(H(1j * np.logspace(-1, 1, 201))))
    >>> bool(np.all(np.abs(phase - 45.0) < 0.6))
    True
    """
    q = _v.order_q(q)
    n = _v.integer(order, "order", minimum=1, maximum=OUSTALOUP_MAX_TF_ORDER)
    zpk = oustaloup_zpk(q, w_low=w_low, w_high=w_high, order=n)
    span = (2 * n + 1) * max(abs(math.log10(_v.positive(w_low, "w_low"))),
                             abs(math.log10(_v.positive(w_high, "w_high"))))
    if span > 250:  # the expanded coefficients are products of 2N + 1 corner frequencies
        raise ValueError(f"w_low = {_v.show(w_low)} and w_high = {_v.show(w_high)} rad/s with "
                         f"order {n} give polynomial coefficients near 1e{span:.0f}, beyond "
                         "floating point; use oustaloup_zpk (factored), or rescale frequencies")
    num = zpk.gain * np.real(np.poly(zpk.zeros))
    den = np.real(np.poly(zpk.poles))
    return ct.tf(num, den)

