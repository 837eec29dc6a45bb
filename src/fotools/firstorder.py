r"""First-order Carlson form of a fractional differ-integrator (eq. 4-8).

One Newton step of Carlson's iteration (eq. 3 with :math:`n = 1`) turns
:math:`s^q` into the bilinear compensator

.. math:: s^q \approx \frac{s + \alpha}{\alpha s + 1},
          \qquad \alpha = \frac{1 - q}{1 + q},
          \qquad q = \frac{1 - \alpha}{1 + \alpha}.

This one formula unifies eq. 6 and eq. 8 of the paper: with the sign
convention of :mod:`fotools` (q > 0 differentiates, q < 0 integrates),
:math:`\alpha < 1` is a differentiator and :math:`\alpha > 1` an integrator.
The paper's eq. 4-5 call :math:`(s+\alpha)/(\alpha s+1)` with
:math:`\alpha = (p+m)/(p-m) > 1` "s^-q"; that is right, because there q = m/p
is the *magnitude* of the integrator's order: eq. 6, :math:`q = (\alpha - 1) /
(\alpha + 1)`, is eq. 8 with the sign of q flipped. Numerically, the phase at
1 rad/s is :math:`2\arctan q` (positive for :math:`\alpha < 1`, negative for
:math:`\alpha > 1`).

The phase contribution is confined to the band between the zero at
:math:`-\alpha` and the pole at :math:`-1/\alpha` (Section II-B):
:func:`valid_band`.
"""

from __future__ import annotations

from typing import NamedTuple

import control as ct

from . import _validate as _v

__all__ = ["Band", "alpha_from_q", "q_from_alpha", "carlson_first_order", "valid_band"]


class Band(NamedTuple):
    """A frequency interval in rad/s."""

    w_low: float
    w_high: float


def alpha_from_q(q) -> float:
    r"""First-order parameter :math:`\alpha = (1 - q)/(1 + q)` of :math:`s^q`.

    Parameters
    ----------
    q : float or fractions.Fraction
        Fractional order in (-1, 1), not 0; q > 0 differentiates.

    Returns
    -------
    float
        :math:`\alpha > 0`; :math:`\alpha < 1` for a differentiator,
        :math:`\alpha > 1` for an integrator.

    Raises
    ------
    ValueError
        If q is not finite, outside (-1, 1) or 0.

    See Also
    --------
    q_from_alpha : the inverse map.

    Notes
    -----
    Inverse of eq. 8 (differentiator); for q < 0 it is the inverse of eq. 6
    with the paper's integrator order :math:`|q|`, i.e. eq. 4's
    :math:`\alpha = (p+m)/(p-m)` for :math:`q = -m/p`.

    Examples
    --------
    >>> round(alpha_from_q(1 / 3), 12)  # paper, eq. 20: alpha = 0.5 is s^(1/3)
    0.5
    >>> alpha_from_q(-0.5)  # eq. 4 with m/p = 1/2: (2+1)/(2-1)
    3.0
    """
    qv = _v.order_q(q, "q")
    return (1.0 - qv) / (1.0 + qv)


def q_from_alpha(alpha) -> float:
    r"""Order :math:`q = (1 - \alpha)/(1 + \alpha)` of the first-order form.

    Parameters
    ----------
    alpha : float
        First-order parameter, > 0 and not 1 (alpha = 1 is the identity).

    Returns
    -------
    float
        q in (-1, 1); q > 0 (differentiator) for alpha < 1.

    Raises
    ------
    ValueError
        If alpha is not finite, <= 0, equal to 1, or so far from 1 (beyond
        about 1e16 or below 1e-16) that q rounds to -1 or 1.

    See Also
    --------
    alpha_from_q : the inverse map.

    Notes
    -----
    Eq. 8 for alpha < 1; for alpha > 1 it returns minus eq. 6.

    Examples
    --------
    >>> round(q_from_alpha(0.5), 6)  # eq. 20 of the paper: s^0.33
    0.333333
    >>> q_from_alpha(3.0)  # eq. 6 gives 1/2 for the integrator s^-(1/2)
    -0.5
    """
    a = _v.positive(alpha, "alpha")
    if a == 1.0:
        raise ValueError("alpha must be > 0 and not 1 (alpha = 1 is q = 0), got 1.0")
    q = (1.0 - a) / (1.0 + a)
    if not abs(q) < 1.0:  # alpha beyond about 1e16 (or below 1e-16) rounds q to -1 (or 1)
        raise ValueError(f"alpha must lie in [1e-15, 1e15] so that q stays inside (-1, 1) in "
                         f"floating point, got {_v.show(alpha)} (q rounds to {q:+.0f})")
    return q


def carlson_first_order(q) -> ct.TransferFunction:
    r"""First-order Carlson approximation :math:`(s + \alpha)/(\alpha s + 1)` of :math:`s^q`.

    Parameters
    ----------
    q : float or fractions.Fraction
        Fractional order in (-1, 1), not 0.

    Returns
    -------
    control.TransferFunction
        :math:`(s + \alpha)/(\alpha s + 1)` with :math:`\alpha` from
        :func:`alpha_from_q`. Unit gain at 1 rad/s, phase there
        :math:`2\arctan q` (the exact value is :math:`q\pi/2`).

    Raises
    ------
    ValueError
        If q is not finite, outside (-1, 1) or 0.

    See Also
    --------
    alpha_from_q : its :math:`\alpha`.
    valid_band : where it follows :math:`s^q`.
    fotools.shapers.shifted_shaper : the same form for :math:`(s + a)^q`.

    Notes
    -----
    Eq. 5 and 7 of the paper; it is eq. 3 after one step from
    :math:`H_0 = 1`.

    Examples
    --------
    >>> import numpy as np
    >>> H = carlson_first_order(0.5)
    >>> H.num[0][0], H.den[0][0]
    (array([1.        , 0.33333333]), array([0.33333333, 1.        ]))
    >>> phase_deg = float(np.degrees(np.angle(H(1j))))
    >>> round(phase_deg, 4), round(float(np.degrees(2 * np.arctan(0.5))), 4)
    (53.1301, 53.1301)
    """
    alpha = alpha_from_q(q)
    return ct.tf([1.0, alpha], [alpha, 1.0])


def valid_band(q) -> Band:
    r"""Band :math:`[\min(\alpha, 1/\alpha), \max(\alpha, 1/\alpha)]` of the first-order form.

    Parameters
    ----------
    q : float or fractions.Fraction
        Fractional order in (-1, 1), not 0.

    Returns
    -------
    Band
        ``(w_low, w_high)`` in rad/s: the corner frequencies of the zero
        and the pole of :func:`carlson_first_order`, symmetric about 1 rad/s
        on a log scale.

    Raises
    ------
    ValueError
        If q is not finite, outside (-1, 1) or 0.

    See Also
    --------
    carlson_first_order : the approximation it bounds.
    alpha_from_q : the :math:`\alpha` of the band's corners.

    Notes
    -----
    Section II-B of the paper: :math:`[\alpha, 1/\alpha]` for a
    differentiator, :math:`[1/\alpha, \alpha]` for an integrator.

    Examples
    --------
    >>> valid_band(0.5)
    Band(w_low=0.333..., w_high=3.0)
    >>> valid_band(-0.5) == valid_band(0.5)
    True
    """
    alpha = alpha_from_q(q)
    return Band(min(alpha, 1.0 / alpha), max(alpha, 1.0 / alpha))
