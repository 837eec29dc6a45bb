r"""Carlson's Newton iteration for rational approximants of :math:`s^q` (eq. 1-3).

Carlson and Halijak's method (1964) finds the p-th root :math:`H = G^{1/p}` of
:math:`G(s) = s` by Newton's iteration, started from :math:`H_0 = 1`:

.. math:: H_i = H_{i-1}\,
          \frac{(p-1)H_{i-1}^p + (p+1)G}{(p+1)H_{i-1}^p + (p-1)G}.

Each step keeps :math:`H_i` rational, stable and minimum phase, and the
fixed point is :math:`H^p = G`.

**Order.** If :math:`H_{i-1}` has order :math:`d`, the step multiplies it by
a ratio of two polynomials of degree :math:`pd + 1`, so
:math:`d_i = (p+1)d_{i-1} + 1` and, after :math:`n` steps,

.. math:: d_n = \frac{(p+1)^n - 1}{p} \qquad (1, 4, 13, 40 \text{ for } p = 2).

**From 1/p to m/p.** For :math:`q = m/p` (in lowest terms) the 1/p
approximant is raised to the m-th power, which multiplies the order by
:math:`m`: the order of :func:`carlson` is :math:`m\,d_n`. A negative
:math:`q` is the reciprocal of the approximant of :math:`|q|`, same order.

**Floats.** A float q is read as the nearest fraction with denominator at
most ``max_denominator`` (10 by default, ``Fraction(q).limit_denominator``):
0.5, 0.25 and ``1/3`` are read exactly, 0.66 as 2/3 and 0.33 as 1/3. This is
the one rule every Carlson route of the package follows (:func:`fotools.realise`,
:func:`fotools.approximation_zpk`, the explorers); a realisation's reported error
includes the rounding. A Fraction is used as it is: ``Fraction(33, 50)`` means
0.66 exactly, at the price of a large order.

**Exact arithmetic.** The polynomials are built from integer coefficients
(Python integers, no floating point and no symbolic cancellation), and
only converted to floats at the end. The coefficients span more than
:math:`10^{20}` by order 40, and a single expanded polynomial of high order
overflows or loses accuracy in floating point. :func:`carlson` therefore
refuses approximants of order above :data:`CARLSON_MAX_ORDER` (50) with a
:class:`ValueError`; for any order, :func:`carlson_response` evaluates the
iteration itself at each frequency (accurate to rounding), and
:func:`carlson_polynomials` gives the exact integer coefficients.

**Eq. 3 as printed.** The paper's eq. 3 replaces :math:`H^p` by
:math:`H^2` and :math:`p \mp 1` by :math:`p \mp m`. Its first step from
:math:`H_0 = 1` is the right first-order form (eq. 4-8), but its fixed point
is :math:`(p-m)H^2 + (p+m)G = (p+m)H^2 + (p-m)G`, i.e. :math:`H^2 = G`:
iterated further it tends to :math:`\sqrt{s}` whatever q is.
:func:`carlson_eq3` implements it exactly as printed to show this.
"""

from __future__ import annotations

import functools
import math
from fractions import Fraction
from typing import NamedTuple

import control as ct
import mpmath
import numpy as np

from . import _validate as _v

__all__ = [
    "CARLSON_MAX_ORDER",
    "carlson_band",
    "carlson_zpk",
    "CarlsonPolynomials",
    "order_fraction",
    "carlson_order",
    "carlson_polynomials",
    "carlson",
    "carlson_response",
    "carlson_eq3",
    "carlson_eq3_response",
]

#: Largest order :func:`carlson` returns as a ``TransferFunction``.
CARLSON_MAX_ORDER = 50

#: Largest order :func:`carlson_polynomials` builds in exact arithmetic.
_EXACT_MAX_ORDER = 5000

_MAX_DENOMINATOR = 10**6

#: Largest number of Newton steps accepted (the iteration has converged to double
#: precision long before: the phase error falls like (1/3)^((p+1)^n) near the centre).
_MAX_STEPS = 100
_STEPS_WHY = (" (Carlson's iteration converges quadratically; more steps only raise the "
              "order)")


class CarlsonPolynomials(NamedTuple):
    """Exact integer numerator and denominator of a Carlson approximant at 1 rad/s.

    Coefficients are Python integers, highest power of s first, with no common
    integer factor.
    """

    num: tuple[int, ...]
    den: tuple[int, ...]
    q: Fraction


def order_fraction(q, *, max_denominator=10) -> Fraction:
    """Read a fractional order as an exact ratio m/p.

    Parameters
    ----------
    q : float or fractions.Fraction
        Order in (-1, 1), not 0. A Fraction is used as it is (denominator at
        most 10**6).
    max_denominator : int, optional
        Largest p tried for a float q (default 10, at most 10**6).

    Returns
    -------
    fractions.Fraction
        m/p in lowest terms, with the sign of q.

    Raises
    ------
    ValueError
        If q is outside (-1, 1), 0 or not finite, or if a float q rounds to 0 (abs(q) below
        1/(2 max_denominator)).

    See Also
    --------
    carlson_order : the order of the Carlson model for this ratio.
    carlson_polynomials : the exact polynomials of the iteration.

    Examples
    --------
    >>> order_fraction(0.5), order_fraction(-1 / 3), order_fraction(Fraction(33, 50))
    (Fraction(1, 2), Fraction(-1, 3), Fraction(33, 50))
    >>> order_fraction(0.66), order_fraction(0.66, max_denominator=50)  # the nearest m/p
    (Fraction(2, 3), Fraction(33, 50))
    """
    value = _v.order_q(q, "q")
    maxden = _v.integer(max_denominator, "max_denominator", minimum=2,
                        maximum=_MAX_DENOMINATOR)  # checked even when q is a Fraction
    if isinstance(q, Fraction):
        _v.integer(q.denominator, "the denominator of q", maximum=_MAX_DENOMINATOR,
                   why=" (the order grows with it)")
        return q
    f = Fraction(value).limit_denominator(maxden)
    if f == 0:
        raise ValueError(f"q = {q!r} rounds to 0 as m/p with p <= {maxden}: |q| must be at "
                         f"least 1/{2 * maxden} (or raise max_denominator)")
    return f


def carlson_order(q, n, *, max_denominator=10) -> int:
    r"""Order :math:`m((p+1)^n - 1)/p` of the n-step Carlson approximant of :math:`s^{m/p}`.

    Parameters
    ----------
    q : float or fractions.Fraction
        Order in (-1, 1), not 0 (see :func:`order_fraction`).
    n : int
        Number of Newton steps, an integer from 1 to 100.
    max_denominator : int, optional
        As in :func:`order_fraction`.

    Returns
    -------
    int

    See Also
    --------
    carlson_polynomials : the polynomials of that order.

    Examples
    --------
    >>> [carlson_order(0.5, n) for n in (1, 2, 3, 4)]
    [1, 4, 13, 40]
    >>> carlson_order(Fraction(-2, 3), 2)  # (3+1)^2 - 1 = 15, /3 = 5, x2
    10
    """
    f = order_fraction(q, max_denominator=max_denominator)
    n = _steps(n)
    return _order(abs(f.numerator), f.denominator, n)


def carlson_polynomials(q, n, *, max_denominator=10) -> CarlsonPolynomials:
    r"""Exact integer coefficients of the n-step Carlson approximant of :math:`s^q` at 1 rad/s.

    Parameters
    ----------
    q : float or fractions.Fraction
        Order in (-1, 1), not 0 (see :func:`order_fraction`).
    n : int
        Number of Newton steps, an integer from 1 to 100.
    max_denominator : int, optional
        As in :func:`order_fraction`.

    Returns
    -------
    CarlsonPolynomials
        ``(num, den, q)``: integer coefficients, highest power first.

    Raises
    ------
    ValueError
        On bad q or n, or if the order exceeds 5000.

    See Also
    --------
    carlson : the approximant as a transfer function.
    carlson_order : its order, without building it.

    Notes
    -----
    Eq. 1-2 with the corrected iteration of the module docstring; centred
    at 1 rad/s, where num is den reversed (:math:`H(1/s) = 1/H(s)`).

    Examples
    --------
    >>> carlson_polynomials(0.5, 2)
    CarlsonPolynomials(num=(9, 84, 126, 36, 1), den=(1, 36, 126, 84, 9), q=Fraction(1, 2))
    """
    f = order_fraction(q, max_denominator=max_denominator)
    n = _steps(n)
    m, p = abs(f.numerator), f.denominator
    order = _order(m, p, n)
    if order > _EXACT_MAX_ORDER:
        raise ValueError(
            f"n = {n} gives order {order} for q = {f}; exact polynomials are built up to "
            f"order {_EXACT_MAX_ORDER}: lower n, or use carlson_response"
        )
    num, den = _iterate_polynomials(n, p, p - 1, p + 1)
    num, den = _pow(num, m), _pow(den, m)
    if f < 0:
        num, den = den, num
    num, den = _reduce(num, den)
    return CarlsonPolynomials(tuple(reversed(num)), tuple(reversed(den)), f)


def carlson(q, n, *, about=1.0, max_denominator=10) -> ct.TransferFunction:
    r"""Carlson's rational approximant of :math:`s^q` after n Newton steps, centred at ``about``.

    Parameters
    ----------
    q : float or fractions.Fraction
        Order in (-1, 1), not 0; a float is read as the nearest m/p with
        p <= ``max_denominator`` (0.66 as 2/3; see :func:`order_fraction`).
    n : int
        Number of Newton steps, an integer from 1 to 100.
    about : float, optional
        Centre frequency in rad/s, > 0: the approximant of :math:`s^q` at 1
        rad/s with :math:`s \to s/\text{about}`, so its phase is symmetric about
        ``about`` on a log scale and its gain there is 1 (the exact
        :math:`s^q` has gain :math:`\text{about}^q`; multiply by it if needed).
    max_denominator : int, optional
        Largest p tried for a float q (default 10).

    Returns
    -------
    control.TransferFunction
        Biproper, stable and minimum phase, of order :math:`m((p+1)^n - 1)/p`
        for :math:`|q| = m/p`.

    Raises
    ------
    ValueError
        If q is outside (-1, 1), 0 or not finite; if n < 1;
        if about is not finite, <= 0, or so far from 1 that its powers leave
        floating point (``order * abs(log10(about)) > 250``); if the order exceeds
        :data:`CARLSON_MAX_ORDER` (use :func:`carlson_response` instead). Both
        are checked before any polynomial is built.

    See Also
    --------
    carlson_response : the same approximant evaluated pointwise, at any order.
    carlson_polynomials : its exact integer coefficients.
    fotools.approximations.oustaloup : a recursive-distribution approximant of the same s^q.
    fotools.approximations.approximate : five approximation methods behind one call.

    Notes
    -----
    Eq. 1-2 of the paper with the corrected iteration (eq. 3 as printed is
    :func:`carlson_eq3`). The 1/p root is iterated, then raised to the m-th
    power; q < 0 is the reciprocal. Coefficients are exact integers until
    the final conversion.

    Examples
    --------
    >>> import numpy as np
    >>> H = carlson(0.5, 3)
    >>> H.ninputs, len(H.den[0][0]) - 1  # order 13
    (1, 13)
    >>> round(float(np.degrees(np.angle(H(1j)))), 6)  # exact: 45 degrees
    45.0
    >>> H10 = carlson(-0.5, 2, about=10.0)
    >>> round(float(np.degrees(np.angle(H10(10j)))), 3)
    -44.959
    """
    f = order_fraction(q, max_denominator=max_denominator)
    order = carlson_order(f, n)
    w0 = _v.positive(about, "about")
    if order > CARLSON_MAX_ORDER:  # refused before any polynomial is built
        raise ValueError(
            f"n = {n} gives order {order} for q = {f}, above CARLSON_MAX_ORDER = "
            f"{CARLSON_MAX_ORDER}: an expanded polynomial of that order is not accurate in "
            "floating point; lower n, or use carlson_response for the frequency response"
        )
    if order * abs(math.log10(w0)) > 250:
        raise ValueError(
            f"about must keep about**order within floating point: order {order} with "
            f"about = {_v.show(about)} gives coefficients near 1e{order * math.log10(w0):+.0f}; "
            f"use about in [1e{-250 / order:.3g}, 1e{250 / order:.3g}] rad/s, or scale "
            "frequencies instead")
    poly = carlson_polynomials(f, n)
    return _to_tf(poly.num, poly.den, w0)


def carlson_response(q, n, omega, *, about=1.0, max_denominator=10) -> np.ndarray:
    r"""Frequency response of :func:`carlson`, evaluated by running the iteration at each frequency.

    Well conditioned at any order (no expanded polynomial is formed), so it
    also serves orders above :data:`CARLSON_MAX_ORDER`.

    Parameters
    ----------
    q : float or fractions.Fraction
        Order in (-1, 1), not 0 (see :func:`order_fraction`).
    n : int
        Number of Newton steps, an integer from 1 to 100.
    omega : float or array_like
        Frequencies in rad/s, all > 0.
    about : float, optional
        Centre frequency in rad/s, > 0.
    max_denominator : int, optional
        As in :func:`order_fraction`.

    Returns
    -------
    numpy.ndarray
        Complex response :math:`H_n(j\omega)`, 1-D.

    See Also
    --------
    carlson : the approximant as a transfer function.

    Examples
    --------
    >>> import numpy as np
    >>> H = carlson_response(Fraction(9, 10), 4, [0.01, 1.0, 100.0])  # order 13176
    >>> np.round(np.degrees(np.angle(H)), 4)
    array([80.9984, 81.    , 80.9984])
    """
    f = order_fraction(q, max_denominator=max_denominator)
    n = _steps(n)
    w = _v.omega(omega)
    w0 = _v.positive(about, "about")
    m, p = abs(f.numerator), f.denominator
    H = _iterate_response(1j * w / w0, n, p, p - 1, p + 1) ** m
    return 1.0 / H if f < 0 else H


def carlson_eq3(m, p, n) -> ct.TransferFunction:
    r"""The paper's eq. 3 exactly as printed, iterated n times from :math:`H_0 = 1` with G = s.

    .. math:: H_i = H_{i-1}\,\frac{(p-m)H_{i-1}^2 + (p+m)G}{(p+m)H_{i-1}^2 + (p-m)G}

    Parameters
    ----------
    m, p : int
        Order q = m/p with 1 <= m < p.
    n : int
        Number of steps, 1 <= n <= 4 (order :math:`(3^n - 1)/2 \le 40`).

    Returns
    -------
    control.TransferFunction

    Raises
    ------
    ValueError
        If m, p or n is out of range.

    See Also
    --------
    carlson : Carlson's corrected iteration (eq. 1-2).

    Notes
    -----
    For n = 1 this is the first-order form :math:`(s+\alpha)/(\alpha s+1)`,
    :math:`\alpha = (p-m)/(p+m)` (eq. 4-8), which is right. The fixed point
    of eq. 3 is :math:`H^2 = G`, so for n >= 2 the phase heads for 45 degrees
    whatever m/p is. The correct iteration is :func:`carlson`.

    Examples
    --------
    >>> import numpy as np
    >>> [round(float(np.degrees(np.angle(carlson_eq3(1, 3, n)(1j)))), 2) for n in (1, 2, 3, 4)]
    [36.87, 42.32, 44.11, 44.7]
    """
    m, p = _eq3_mp(m, p)
    n = _v.integer(n, "n", minimum=1, maximum=4)
    num, den = _iterate_polynomials(n, 2, p - m, p + m)
    return _to_tf(tuple(reversed(num)), tuple(reversed(den)), 1.0)


def carlson_eq3_response(m, p, n, omega) -> np.ndarray:
    r"""Frequency response of eq. 3 as printed after n steps, for any n.

    Evaluates the recurrence of :func:`carlson_eq3` at each frequency, so n
    is not limited by the order. At the fixed point :math:`H^2 = G` the
    derivative of the step map is :math:`1 - 2m/p`, so the phase reaches
    45 degrees geometrically, at the rate :math:`|1 - 2q|` per step
    (quadratically only for q = 1/2, where eq. 3 is Carlson's square root).

    Parameters
    ----------
    m, p : int
        Order q = m/p with 1 <= m < p.
    n : int
        Number of steps, >= 1, any size: a frequency stops iterating once a step
        no longer moves its response (to rounding) next to the fixed point
        :math:`\sqrt{s}`. Where it has not converged after 100,000 steps (or
        :math:`5 \cdot 10^7` frequency-steps in all), a larger n is refused:
        :math:`|1 - 2m/p|` then lies within about 1e-4 of 1.
    omega : float or array_like
        Frequencies in rad/s, all > 0 and at most 1e200.

    Returns
    -------
    numpy.ndarray
        Complex response, 1-D.

    Raises
    ------
    ValueError
        For m, p or omega out of range, or an n beyond the steps above that the
        iteration has not converged in.

    See Also
    --------
    carlson_eq3 : the same recurrence as a transfer function.
    carlson_response : the response of the corrected iteration.

    Examples
    --------
    >>> import numpy as np
    >>> H = carlson_eq3_response(1, 10, 60, [0.1, 1.0, 10.0])  # meant to be s^0.1
    >>> np.round(np.degrees(np.angle(H)), 3)
    array([45., 45., 45.])
    >>> H = carlson_eq3_response(1, 3, 10**400, [1.0, 4.0])     # converged: sqrt(s)
    >>> bool(np.allclose(H, np.sqrt([1j, 4j]), rtol=1e-14))
    True
    """
    m, p = _eq3_mp(m, p)
    n = _v.integer(n, "n", minimum=1)
    w = _v.omega(omega)
    if w.max() > 1e200:  # H (r H^2 + G) ~ |G|^1.5 must stay in floating point
        raise ValueError(f"omega must be at most 1e200 rad/s (eq. 3's products of H^3 leave "
                         f"floating point above it), got {_v.show(float(w.max()))}")
    return _eq3_response(1j * w, n, m, p)


# -- private helpers: integer polynomials, lowest power first ---------------------


def _steps(n) -> int:
    return _v.integer(n, "n", minimum=1, maximum=_MAX_STEPS, why=_STEPS_WHY)


def _order(m: int, p: int, n: int) -> int:
    return m * ((p + 1) ** n - 1) // p


def _eq3_mp(m, p) -> tuple[int, int]:
    m = _v.integer(m, "m", minimum=1)
    p = _v.integer(p, "p", minimum=2)
    if m >= p:
        raise ValueError(f"m must be < p (q = m/p in (0, 1)), got m = {m}, p = {p}")
    return m, p


def _iterate_polynomials(n: int, k: int, c_lo: int, c_hi: int) -> tuple[list[int], list[int]]:
    """n steps of H <- H (c_lo H^k + c_hi s)/(c_hi H^k + c_lo s) from H = 1, in integers.

    With H = N/D the step is N <- N (c_lo N^k + c_hi s D^k), D <- D (c_hi N^k + c_lo s D^k).
    Carlson's 1/p root: k = p, c_lo = p - 1, c_hi = p + 1. Eq. 3: k = 2, p - m, p + m.
    """
    num, den = [1], [1]
    for _ in range(n):
        num_k, s_den_k = _pow(num, k), [0, *_pow(den, k)]
        num, den = (
            _mul(num, _add(_scale(c_lo, num_k), _scale(c_hi, s_den_k))),
            _mul(den, _add(_scale(c_hi, num_k), _scale(c_lo, s_den_k))),
        )
        num, den = _reduce(num, den)
    return num, den


def _iterate_response(G: np.ndarray, n: int, k: int, c_lo: int, c_hi: int) -> np.ndarray:
    """The same n steps evaluated pointwise at the complex values G."""
    H = np.ones_like(G)
    for _ in range(n):
        Hk = H**k
        H = H * (c_lo * Hk + c_hi * G) / (c_hi * Hk + c_lo * G)
    return H


#: eq. 3 run pointwise: without convergence, refused past this many steps, or
#: frequency-steps in all (about 1 s of work either way).
_EQ3_MAX_STEPS = 100_000
_EQ3_MAX_WORK = 50_000_000


def _eq3_response(G: np.ndarray, n: int, m: int, p: int) -> np.ndarray:
    """n steps of eq. 3 at the complex values G, as H <- H (r H^2 + G)/(H^2 + r G) with
    r = (p - m)/(p + m) (a float however large p is).

    Near its fixed point sqrt(G) the step contracts by rho = |1 - 2m/p|, and rounding
    keeps the iterate within about 32 eps/(1 - rho) of it: a value stops once it is that
    close (and within 1e-8), as further steps only add rounding. Refused (naming n) when
    the values still moving would need more than _EQ3_MAX_STEPS steps or _EQ3_MAX_WORK in
    all.
    """
    r = float(Fraction(p - m, p + m))
    gap = float(1 - abs(1 - 2 * Fraction(m, p)))  # 1 - rho, exactly rounded
    close = min(32 * np.finfo(float).eps / gap, 1e-8) if gap > 0 else 1e-8

    def refuse(step, moving):
        raise ValueError(
            f"n must be at most {step} here unless eq. 3 converges first, got {_v.show(n)}: "
            f"for m/p = {_v.show(m)}/{_v.show(p)} it contracts by |1 - 2m/p| = {1 - gap:.6g} "
            f"per step and {moving} of {G.size} frequencies have not converged")

    if n > _EQ3_MAX_STEPS and gap * _EQ3_MAX_STEPS < math.log(1e8):  # cannot get within 1e-8
        refuse(_EQ3_MAX_STEPS, G.size)
    root = np.sqrt(G)
    H = np.ones_like(G)
    active = np.arange(G.size)
    work = 0
    step = 0
    while step < n and active.size:
        if step >= _EQ3_MAX_STEPS or work + active.size > _EQ3_MAX_WORK:
            refuse(step, active.size)
        Ha, Ga = H[active], G[active]
        H2 = Ha * Ha
        new = Ha * (r * H2 + Ga) / (H2 + r * Ga)
        H[active] = new
        work += active.size
        step += 1
        done = np.abs(new - root[active]) <= close * np.abs(root[active])
        active = active[~done]
    return H


def _mul(a: list[int], b: list[int]) -> list[int]:
    out = [0] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        if x:
            for j, y in enumerate(b):
                out[i + j] += x * y
    return out


def _pow(a: list[int], k: int) -> list[int]:
    out, base = [1], a
    while k:  # binary powering
        if k & 1:
            out = _mul(out, base)
        k >>= 1
        if k:
            base = _mul(base, base)
    return out


def _add(a: list[int], b: list[int]) -> list[int]:
    if len(a) < len(b):
        a, b = b, a
    return [x + (b[i] if i < len(b) else 0) for i, x in enumerate(a)]


def _scale(c: int, a: list[int]) -> list[int]:
    return [c * x for x in a]


def _reduce(num: list[int], den: list[int]) -> tuple[list[int], list[int]]:
    """Divide out the common integer content of num and den."""
    g = 0
    for c in (*num, *den):
        g = math.gcd(g, c)
    return [c // g for c in num], [c // g for c in den]


def _to_tf(num: tuple[int, ...], den: tuple[int, ...], about: float) -> ct.TransferFunction:
    """Float transfer function of exact coefficients (highest power first), s -> s/about."""
    big = max(abs(c) for c in den)
    d = len(den) - 1
    # coefficient of s^k is c / (big * about^k); exact ratio first, then one rounding
    num_f = [float(Fraction(c, big)) / about ** (len(num) - 1 - i) for i, c in enumerate(num)]
    den_f = [float(Fraction(c, big)) / about ** (d - i) for i, c in enumerate(den)]
    return ct.tf(num_f, den_f)



def carlson_band(q, n, *, tol_deg=1.0, omega=(1e-6, 1e6), max_denominator=10):
    r"""The band around 1 rad/s where the n-step approximant's phase stays within ``tol_deg``.

    The band the Carlson explorer shades: each edge is the first frequency, walking out from
    1 rad/s in 200 geometric steps to the end of ``omega``, where
    :math:`|\angle H(j\omega) - q\,90^\circ|` reaches ``tol_deg``, refined by a root search
    (Brent's method on the iteration's own response, :func:`carlson_response`).

    Parameters
    ----------
    q : float or fractions.Fraction
        Order in (-1, 1), not 0 (read as in :func:`order_fraction`).
    n : int
        Number of Newton steps, an integer from 1 to 100.
    tol_deg : float, optional
        Phase tolerance in degrees, > 0.
    omega : (float, float), optional
        ``(w_low, w_high)`` in rad/s, ``w_low < 1 < w_high``: the search range; an edge
        that never reaches the tolerance is the end of the range.
    max_denominator : int, optional
        Largest p tried for a float q (default 10).

    Returns
    -------
    (float, float)
        ``(w_low, w_high)`` in rad/s; ``(nan, nan)`` if even 1 rad/s misses the tolerance.

    See Also
    --------
    carlson_response : the response whose phase is measured.

    Examples
    --------
    >>> lo, hi = carlson_band(0.5, 2)               # one degree, two steps
    >>> round(lo, 3), round(hi, 2)
    (0.149, 6.71)
    >>> carlson_band(0.5, 1, tol_deg=1e-3)           # even 1 rad/s misses 0.001 degree
    (nan, nan)
    """
    from scipy.optimize import brentq

    f = order_fraction(q, max_denominator=max_denominator)
    n = _v.integer(n, "n", minimum=1, maximum=_MAX_STEPS)
    tol = math.radians(_v.positive(tol_deg, "tol_deg"))
    w_lo, w_hi = _v.w_range(omega, "omega")
    if not w_lo < 1.0 < w_hi:
        raise ValueError(f"omega must contain 1 rad/s (w_low < 1 < w_high), got {omega!r}")

    def excess(x):  # x = ln omega
        H = carlson_response(f, n, np.exp(x), max_denominator=max_denominator)
        return np.abs(np.angle(H) - math.pi * float(f) / 2) - tol

    if excess(0.0)[0] > 0:
        return math.nan, math.nan

    def edge(w_end: float) -> float:
        xs = np.linspace(0.0, math.log(w_end), 201)
        out = np.flatnonzero(excess(xs[1:]) > 0)
        if not out.size:
            return w_end
        a, b = xs[out[0]], xs[out[0] + 1]
        return math.exp(brentq(lambda x: float(excess(x)[0]), min(a, b), max(a, b),
                               xtol=1e-14, rtol=1e-14))

    return edge(w_lo), edge(w_hi)

# -- Carlson's approximant in zero-pole form (what fotools.realise cascades) ----------


def carlson_zpk(q, n, *, about=1.0) -> tuple[np.ndarray, np.ndarray, float]:
    r"""Zeros, poles and gain of Carlson's n-step approximant of :math:`s^q`, centred at ``about``.

    The factored form that :func:`fotools.realise` cascades and
    :func:`fotools.approximation_zpk` returns for ``method="carlson"``.

    Parameters
    ----------
    q : float or fractions.Fraction
        Order in [-10, 10]; rounded to the nearest fraction ``m/p`` with
        ``p <= 10`` (0.33 -> 1/3, 0.66 -> 2/3); an integer order is exact.
    n : int
        Carlson iterations, 1 to 4, such that the approximant of :math:`s^{1/p}`
        has order :math:`((p+1)^n - 1)/p \le 40` (its roots are found in
        50-digit arithmetic).
    about : float, optional
        Centre frequency in rad/s, in [1e-100, 1e100]: the approximant is
        :math:`\text{about}^q H_1(s/\text{about})`, so its gain at ``about``
        is :math:`\text{about}^q`.

    Returns
    -------
    zeros, poles : numpy.ndarray
        Complex, in rad/s; ``m`` times the roots of the 1/p approximant (swapped for q < 0).
    gain : float
        The leading coefficient ratio.

    Raises
    ------
    ValueError
        If ``q``, ``n`` or ``about`` is out of range, or ``n`` gives an order above 40.

    See Also
    --------
    fotools.carlson : the same approximant as an expanded transfer function.
    carlson_offset_zpk : Carlson's approximant inside :math:`1/(s^q + a)`.

    Examples
    --------
    >>> z, p, k = carlson_zpk(0.5, 1)          # (3 s + 1)/(s + 3): real roots
    >>> z.real.tolist(), p.real.tolist(), k
    ([-0.3333333333333333], [-3.0], 3.0)
    >>> z, p, k = carlson_zpk(-0.5, 2, about=4.0)
    >>> len(z), len(p), round(float(abs(k * np.prod(4j - z) / np.prod(4j - p))), 12)  # 4^-0.5
    (4, 4, 0.5)
    """
    q = _v.in_range(q, "q", -_MAX_ABS_Q, _MAX_ABS_Q, why=" (the order is |m| times that of 1/p)")
    n = _v.integer(n, "n", minimum=1, maximum=4)
    about = _v.in_range(_v.positive(about, "about"), "about", _MIN_ABOUT, 1.0 / _MIN_ABOUT,
                        why=" rad/s, so that the scaled roots stay within floating point")
    return _carlson_zpk(q, n, about)


def _carlson_zpk(q: float, n: int, about: float):
    """Zeros, poles, gain of Carlson's approximant of s^q centred at ``about`` rad/s.

    q is rounded to m/p (p <= 10); the approximant of s^(1/p) is raised to the m-th power.
    """
    frac = Fraction(q).limit_denominator(10)
    if frac == 0:
        return np.zeros(0), np.zeros(0), 1.0
    m, p = abs(frac.numerator), frac.denominator
    if p == 1:  # integer order: exact
        z, po = np.zeros(0), np.zeros(0)
        gain = 1.0
    else:
        z, po, gain = _carlson_roots(p, n)
    z, po = np.tile(z, m), np.tile(po, m)
    if p == 1:
        z = np.zeros(m)
    gain = gain ** m
    if frac < 0:
        z, po, gain = po, z, 1.0 / gain
    # H(s/about) * about^q: roots scale by about, gain by about^(q - deg num + deg den)
    gain = gain * about ** (float(frac) - len(z) + len(po))
    return z * about, po * about, gain


#: Largest |q| that :func:`carlson_zpk` takes (the approximant of q = m/p has |m| times the
#: order of that of 1/p), and the smallest centre (the largest is its inverse).
_MAX_ABS_Q = 10.0
_MIN_ABOUT = 1e-100

#: Largest order of the 1/p approximant that :func:`realise` factors (its roots are found
#: in 50-digit arithmetic, some seconds at order 40: p = 2 with n = 4, p = 3 with n = 3).
_REALISE_MAX_ORDER = 40


@functools.lru_cache(maxsize=64)
def _carlson_roots(p: int, n: int):
    """Zeros, poles and gain of the n-step approximant of s^(1/p) at 1 rad/s (cached)."""
    order = ((p + 1) ** n - 1) // p
    if order > _REALISE_MAX_ORDER:
        raise ValueError(
            f"n = {n} gives a Carlson approximant of s^(1/{p}) of order {order}, above the "
            f"{_REALISE_MAX_ORDER} that realise factors in bounded time (its roots are found in "
            "50-digit arithmetic); lower n (or use a q with a smaller denominator)")
    # Carlson's iteration for H^p = s, exact (fotools.carlson_polynomials): ascending coefficients
    num, den = (tuple(reversed(c)) for c in carlson_polynomials(Fraction(1, p), n)[:2])
    po, pk = _roots(den)
    ratio = Fraction(num[-1], den[0])
    if all(a == ratio * b for a, b in zip(num, reversed(den), strict=True)):
        # centred at 1 rad/s the numerator is the denominator reversed: zeros = 1/poles
        return 1.0 / po, po, float(num[-1]) / pk
    z, zk = _roots(num)
    return z, po, zk / pk


def _roots(coeffs_ascending):
    """Roots (50-digit precision) and leading coefficient of an exact polynomial."""
    c = list(coeffs_ascending)
    while len(c) > 1 and c[-1] == 0:
        c.pop()
    lead = float(c[-1])
    if len(c) == 1:
        return np.zeros(0, dtype=complex), lead
    with mpmath.workdps(50):
        desc = [mpmath.mpf(x.numerator) / x.denominator for x in reversed(c)]
        r = mpmath.polyroots(desc, maxsteps=400, extraprec=400)
    r = np.array([complex(v) for v in r])
    return np.where(np.abs(r.imag) < 1e-12 * np.maximum(1.0, np.abs(r)), r.real, r), lead
