r"""First-order phase shapers that move the phase peak away from 1 rad/s (eq. 9-13).

The first-order form :math:`(s+\alpha)/(\alpha s+1)` of :math:`s^q`
(:mod:`fotools.firstorder`) has its phase extremum at 1 rad/s. The paper
moves it with two altered shapers, both bilinear:

* offset, eq. 9: :math:`K(s^q + a) \approx K\,\dfrac{(1+a\alpha)s + (a+\alpha)}{\alpha s + 1}`;
* shifted, eq. 11: :math:`K(s+a)^q \approx K\,\dfrac{s + \alpha + a}{\alpha s + 1 + \alpha a}`.

For any bilinear :math:`(b_1 s + b_0)/(a_1 s + a_0)` with positive
coefficients the phase :math:`\arctan(b_1\omega/b_0) - \arctan(a_1\omega/a_0)`
has its single extremum at :math:`\omega^2 = b_0 a_0 / (b_1 a_1)` (the
geometric mean of the zero and pole corners), where it equals
:math:`\arctan\big((x - y)/(2\sqrt{xy})\big)` with :math:`x = b_1/b_0`,
:math:`y = a_1/a_0` (:func:`bilinear_phase_peak`). Applied to eq. 9 this is
eq. 10; applied to eq. 11 it is eq. 13 and eq. 12. All three closed forms of
the paper hold for the first-order realisations.

They describe the realisations only: the exact :math:`K(j\omega^q + a)` and
:math:`K(j\omega + a)^q` have monotone phase, with no interior peak at all
(their phase runs from one asymptote to the other); the peak is a property
of the first-order approximation.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import control as ct

from . import _validate as _v
from .firstorder import Band, alpha_from_q

__all__ = [
    "PhasePeak",
    "offset_shaper",
    "shifted_shaper",
    "bilinear_phase_peak",
    "offset_band",
    "offset_peak_frequency",
    "offset_peak_phase_deg",
    "shifted_peak_frequency",
    "shifted_peak_phase_deg",
    "offset_a_for_peak",
    "shifted_a_for_peak",
]


class PhasePeak(NamedTuple):
    """Where a phase curve has its extremum and how large it is."""

    omega: float
    phase_deg: float


def offset_shaper(q, a, *, K=1.0) -> ct.TransferFunction:
    r"""First-order realisation of :math:`K(s^q + a)` (eq. 9).

    Parameters
    ----------
    q : float or fractions.Fraction
        Order in (-1, 1), not 0.
    a : float
        Offset, >= 0 (a = 0 is the first-order form of :math:`s^q`).
    K : float, optional
        Gain, > 0.

    Returns
    -------
    control.TransferFunction
        :math:`K((1+a\alpha)s + (a+\alpha))/(\alpha s + 1)`,
        :math:`\alpha = (1-q)/(1+q)`.

    Raises
    ------
    ValueError
        If q is outside (-1, 1) or 0, a < 0, K <= 0, or any is not finite.

    See Also
    --------
    offset_peak_frequency : where its phase peaks.
    offset_a_for_peak : the offset that puts the peak at a given frequency.
    shifted_shaper : the shifted form (s + a)^q.

    Notes
    -----
    Eq. 9: :math:`s^q` replaced by :math:`(s+\alpha)/(\alpha s+1)`, then
    :math:`a` added. Phase peak: :func:`offset_peak_frequency` (eq. 10).

    Examples
    --------
    >>> H = offset_shaper(0.5, 1.0, K=2.0)
    >>> H.num[0][0], H.den[0][0]
    (array([2.66666667, 2.66666667]), array([0.33333333, 1.        ]))
    """
    alpha, a, K = _alpha_a_K(q, a, K)
    return ct.tf([K * (1.0 + a * alpha), K * (a + alpha)], [alpha, 1.0])


def shifted_shaper(q, a, *, K=1.0) -> ct.TransferFunction:
    r"""First-order realisation of :math:`K(s + a)^q` (eq. 11).

    Parameters
    ----------
    q : float or fractions.Fraction
        Order in (-1, 1), not 0.
    a : float
        Shift in rad/s, >= 0.
    K : float, optional
        Gain, > 0.

    Returns
    -------
    control.TransferFunction
        :math:`K(s + \alpha + a)/(\alpha s + 1 + \alpha a)`.

    Raises
    ------
    ValueError
        If q is outside (-1, 1) or 0, a < 0, K <= 0, or any is not finite.

    See Also
    --------
    shifted_peak_frequency : where its phase peaks.
    shifted_a_for_peak : the shift that puts the peak at a given frequency.
    offset_shaper : the offset form 1/(s^q + a).

    Notes
    -----
    Eq. 11: :math:`s \to s + a` in :math:`(s+\alpha)/(\alpha s+1)`. Phase
    peak: :func:`shifted_peak_frequency` (eq. 13) and
    :func:`shifted_peak_phase_deg` (eq. 12).

    Examples
    --------
    >>> H = shifted_shaper(-0.8, 5.8)  # G_ph2 of the paper's eq. 21
    >>> H.num[0][0], H.den[0][0]
    (array([ 1. , 14.8]), array([ 9. , 53.2]))
    """
    alpha, a, K = _alpha_a_K(q, a, K)
    return ct.tf([K, K * (alpha + a)], [alpha, 1.0 + alpha * a])


def bilinear_phase_peak(sys) -> PhasePeak:
    r"""Closed-form phase extremum of a bilinear :math:`(b_1 s + b_0)/(a_1 s + a_0)`.

    Parameters
    ----------
    sys : control.TransferFunction
        First order over first order with all four coefficients > 0.

    Returns
    -------
    PhasePeak
        :math:`\omega = \sqrt{b_0 a_0/(b_1 a_1)}` and the phase there,
        :math:`\arctan((x-y)/(2\sqrt{xy}))` with :math:`x = b_1/b_0`,
        :math:`y = a_1/a_0`, in degrees (negative for a lag).

    Raises
    ------
    ValueError
        If sys is not first order over first order with positive coefficients.

    See Also
    --------
    offset_shaper : a bilinear shaper it applies to (eq. 9).
    shifted_shaper : another one (eq. 11).
    offset_peak_frequency : the offset shaper's peak in closed form (eq. 10).
    shifted_peak_frequency : the shifted shaper's peak in closed form (eq. 13).

    Notes
    -----
    Setting the derivative of :math:`\arctan(x\omega) - \arctan(y\omega)` to
    zero gives :math:`x(1 + y^2\omega^2) = y(1 + x^2\omega^2)`, i.e.
    :math:`xy\,\omega^2 = 1`. This is the common source of eq. 10, 12, 13.

    Examples
    --------
    >>> import control as ct
    >>> bilinear_phase_peak(ct.tf([1, 0.5], [0.5, 1]))  # eq. 20: peak 2*atan(1/3) at 1 rad/s
    PhasePeak(omega=1.0, phase_deg=36.869...)
    """
    sys = _v.siso_tf(sys, "sys")
    num = [float(c) for c in sys.num[0][0]]
    den = [float(c) for c in sys.den[0][0]]
    if len(num) != 2 or len(den) != 2 or min(num + den) <= 0:
        raise ValueError(
            "sys must be (b1 s + b0)/(a1 s + a0) with b1, b0, a1, a0 > 0, "
            f"got numerator {num} and denominator {den}"
        )
    (b1, b0), (a1, a0) = num, den
    return _peak(b1 / b0, a1 / a0)


def offset_band(q, a) -> Band:
    r"""Corners :math:`(a+\alpha)/(1+a\alpha)` and :math:`1/\alpha` of the offset shaper.

    Parameters
    ----------
    q : float or fractions.Fraction
        Order in (-1, 1), not 0.
    a : float
        Offset, >= 0.

    Returns
    -------
    Band
        The two corners, low first: the band over which eq. 9 acts
        (Section II-C, written there as :math:`[1/\alpha, (\alpha+a)/(1+\alpha a)]`).

    See Also
    --------
    offset_shaper : the shaper.
    offset_peak_frequency : its phase peak, inside the band.
    fotools.firstorder.valid_band : the band of :math:`s^q`'s first-order form.

    Examples
    --------
    >>> offset_band(0.5, 1.0)
    Band(w_low=1.0, w_high=3.0)
    """
    alpha, a, _ = _alpha_a_K(q, a, 1.0)
    zero, pole = (a + alpha) / (1.0 + a * alpha), 1.0 / alpha
    return Band(min(zero, pole), max(zero, pole))


def offset_peak_frequency(q, a) -> float:
    r"""Eq. 10: the offset shaper's phase peak at :math:`\sqrt{(\alpha+a)/(\alpha(1+\alpha a))}`.

    Parameters
    ----------
    q : float or fractions.Fraction
        Order in (-1, 1), not 0.
    a : float
        Offset, >= 0.

    Returns
    -------
    float
        Frequency in rad/s; it lies between 1 (a = 0) and :math:`1/\alpha`
        (a to infinity).

    See Also
    --------
    offset_peak_phase_deg : the phase at the peak.
    offset_a_for_peak : the inverse, a for a given peak frequency.
    shifted_peak_frequency : the same for the shifted shaper (eq. 13).

    Notes
    -----
    Eq. 10 of the paper, which holds for eq. 9 (:func:`bilinear_phase_peak`).

    Examples
    --------
    >>> round(offset_peak_frequency(0.5, 1.0), 6)  # sqrt(3)
    1.732051
    """
    alpha, a, _ = _alpha_a_K(q, a, 1.0)
    return math.sqrt((alpha + a) / (alpha * (1.0 + alpha * a)))


def offset_peak_phase_deg(q, a) -> float:
    r"""Phase of the offset shaper at its peak, in degrees (not printed in the paper).

    Parameters
    ----------
    q : float or fractions.Fraction
        Order in (-1, 1), not 0.
    a : float
        Offset, >= 0.

    Returns
    -------
    float
        :math:`\arctan((x - \alpha)/(2\sqrt{x\alpha}))`,
        :math:`x = (1+a\alpha)/(a+\alpha)`; :math:`2\arctan q` at a = 0.

    See Also
    --------
    offset_peak_frequency : where the peak is.
    shifted_peak_phase_deg : the same for the shifted shaper (eq. 12).

    Examples
    --------
    >>> round(offset_peak_phase_deg(0.5, 0.0), 4), round(float(2 * math.degrees(math.atan(0.5))), 4)
    (53.1301, 53.1301)
    """
    alpha, a, _ = _alpha_a_K(q, a, 1.0)
    return _peak((1.0 + a * alpha) / (a + alpha), alpha).phase_deg


def shifted_peak_frequency(q, a) -> float:
    r"""Eq. 13: the shifted shaper's phase peak at :math:`\sqrt{(\alpha+a)(1+\alpha a)/\alpha}`.

    Parameters
    ----------
    q : float or fractions.Fraction
        Order in (-1, 1), not 0.
    a : float
        Shift in rad/s, >= 0.

    Returns
    -------
    float
        Frequency in rad/s, >= 1 (grows like a for large a).

    See Also
    --------
    shifted_peak_phase_deg : the phase at the peak (eq. 12).
    shifted_a_for_peak : the inverse, a for a given peak frequency.
    offset_peak_frequency : the same for the offset shaper (eq. 10).

    Notes
    -----
    Eq. 13 of the paper, which holds for eq. 11 (:func:`bilinear_phase_peak`).

    Examples
    --------
    >>> round(shifted_peak_frequency(-0.8, 5.8), 4)
    9.3533
    """
    alpha, a, _ = _alpha_a_K(q, a, 1.0)
    # sqrt((alpha + a)(1 + alpha a)/alpha), written so that a up to 1e308 does not overflow
    return math.sqrt(alpha + a) * math.sqrt(1.0 / alpha + a)


def shifted_peak_phase_deg(q, a) -> float:
    r"""Eq. 12: the shifted shaper's peak phase :math:`\arctan((1-\alpha^2)/(2\alpha\omega_r))`.

    Parameters
    ----------
    q : float or fractions.Fraction
        Order in (-1, 1), not 0.
    a : float
        Shift in rad/s, >= 0.

    Returns
    -------
    float
        Degrees, with :math:`\omega_r` from eq. 13; :math:`2\arctan q` at a = 0,
        and it falls off like :math:`1/a` for large a, whereas the exact
        :math:`(j\omega+a)^q` reaches :math:`q\cdot 90^\circ`.

    See Also
    --------
    shifted_peak_frequency : where the peak is (eq. 13).
    offset_peak_phase_deg : the same for the offset shaper.

    Notes
    -----
    Eq. 12 of the paper. With :math:`x = 1/(a+\alpha)` and
    :math:`y = \alpha/(1+\alpha a)`, :math:`(x-y)/(2\sqrt{xy})` simplifies to
    :math:`(1-\alpha^2)/(2\alpha\omega_r)`, so eq. 12 holds.

    Examples
    --------
    >>> round(shifted_peak_phase_deg(-0.8, 5.8), 3)
    -25.416
    """
    alpha, a, _ = _alpha_a_K(q, a, 1.0)
    w_r = math.sqrt((alpha + a) * (1.0 + alpha * a) / alpha)
    return math.degrees(math.atan((1.0 - alpha**2) / (2.0 * alpha * w_r)))


def offset_a_for_peak(q, omega_r) -> float:
    r"""Offset a that puts the peak of eq. 9 at ``omega_r`` (eq. 10 solved for a).

    Parameters
    ----------
    q : float or fractions.Fraction
        Order in (-1, 1), not 0.
    omega_r : float
        Wanted peak frequency in rad/s, between 1 (included) and
        :math:`1/\alpha` (excluded): the offset shaper cannot move its peak
        further.

    Returns
    -------
    float
        :math:`a = \alpha(1-\omega_r^2)/(\alpha^2\omega_r^2 - 1)`.

    Raises
    ------
    ValueError
        If omega_r is outside that range.

    See Also
    --------
    offset_peak_frequency : the map it inverts (eq. 10).
    shifted_a_for_peak : the same for the shifted shaper.

    Examples
    --------
    >>> round(offset_a_for_peak(0.5, 3 ** 0.5), 6)
    1.0
    """
    alpha = alpha_from_q(q)
    w = _v.positive(omega_r, "omega_r")
    lo, hi = sorted((1.0, 1.0 / alpha))
    if not (w == 1.0 or lo < w < hi):
        raise ValueError(
            f"omega_r must lie between 1 (included) and 1/alpha = {1.0 / alpha:g} (excluded) "
            f"rad/s for q = {q}, got {omega_r!r}"
        )
    return max(0.0, alpha * (1.0 - w**2) / (alpha**2 * w**2 - 1.0))


def shifted_a_for_peak(q, omega_r) -> float:
    r"""Shift a that puts the peak of eq. 11 at ``omega_r`` (eq. 13 solved for a).

    Parameters
    ----------
    q : float or fractions.Fraction
        Order in (-1, 1), not 0.
    omega_r : float
        Wanted peak frequency in rad/s, >= 1.

    Returns
    -------
    float
        The root a >= 0 of :math:`\alpha a^2 + (1+\alpha^2)a + \alpha(1-\omega_r^2) = 0`.

    Raises
    ------
    ValueError
        If omega_r < 1 (the shifted shaper's peak never lies below 1 rad/s).

    See Also
    --------
    shifted_peak_frequency : the map it inverts (eq. 13).
    offset_a_for_peak : the same for the offset shaper.

    Examples
    --------
    >>> round(shifted_a_for_peak(-0.8, shifted_peak_frequency(-0.8, 5.8)), 9)
    5.8
    """
    alpha = alpha_from_q(q)
    w = _v.positive(omega_r, "omega_r")
    if w < 1.0:
        raise ValueError(f"omega_r must be >= 1 rad/s for the shifted shaper, got {omega_r!r}")
    b = 1.0 + alpha**2
    # c = alpha (1 - w^2) <= 0; the stable form (-2c)/(b + sqrt(b^2 - 4 alpha c)) of the
    # root, with r = sqrt(w^2 - 1) kept as sqrt(w - 1) sqrt(w + 1) so that w up to 1e308
    # does not overflow
    r = math.sqrt(w - 1.0) * math.sqrt(w + 1.0)
    return max(0.0, (2.0 * alpha * r) * (r / (b + math.hypot(b, 2.0 * alpha * r))))


# -- private helpers -----------------------------------------------------------------


def _alpha_a_K(q, a, K) -> tuple[float, float, float]:
    return alpha_from_q(q), _v.nonnegative(a, "a"), _v.positive(K, "K")


def _peak(x: float, y: float) -> PhasePeak:
    """Extremum of atan(x w) - atan(y w): at w = 1/sqrt(x y)."""
    r = math.sqrt(x * y)
    return PhasePeak(1.0 / r, math.degrees(math.atan((x - y) / (2.0 * r))))
