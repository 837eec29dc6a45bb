r"""Rational realisations of fractional loops, and the error they make.

A fractional factor :math:`K(s + a)^q` has no finite state-space model. This
module builds the rational models that stand in for it, always in zero-pole
form (realised as cascades of first- and second-order sections, so that orders
of several tens stay accurate), and measures the error they make:

* :func:`realise` -- every fractional factor of an exact :class:`~fotools.Loop`
  replaced by an approximant of :math:`s^q` of any method of
  :mod:`fotools.approximations` (Carlson's by default, in zero-pole form:
  :func:`fotools.approximations.carlson_zpk`), as a cascade of first- and
  second-order sections, with the largest gain and phase error against the exact
  loop over a stated band (:class:`Realisation`): the one realisation of the
  package;
* :func:`carlson_offset_zpk`, :func:`carlson_offset_inverse` -- the inverse
  offset shaper :math:`1/(s^q + a)` (eq. 9 inverted, the paper's eq. 24) with
  :math:`s^q` replaced by Carlson's approximant;
* :func:`model_error` -- the largest gain and phase error of any model loop
  against the loop it stands for, over a band, as the package's one error record
  (:class:`fotools.approximations.ApproximationError`).

The iso-damping metrics that simulate these models are in
:mod:`fotools.isodamping`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import control as ct
import numpy as np

from . import _validate as _v
from ._carlson import CARLSON_MAX_ORDER, carlson_order, carlson_polynomials, carlson_zpk
from ._ratio import ratio_error
from ._statespace import series, tf_ss, zpk_ss
from .approximations import (
    APPROXIMATION_METHODS,
    ApproximationError,
    approximant,
    approximation_zpk,
)
from .loops import Loop, as_loop

__all__ = [
    "Realisation",
    "realise",
    "carlson_offset_zpk",
    "carlson_offset_inverse",
    "model_error",
]


@dataclass(frozen=True)
class Realisation:
    """A rational realisation of an exact loop, with its error.

    Attributes
    ----------
    system : control.StateSpace
        The realised rational part (factored cascade, well conditioned).
    delay : float
        Dead time in s, kept exact (not realised).
    n : int
        The method's order used for every fractional factor (Carlson's iterations n,
        Oustaloup's N, ...: the table of :mod:`fotools.approximations`).
    factor_orders : tuple of int
        Number of poles of each realised factor.
    order : int
        Number of states of ``system`` (the degree of the rational model, not the
        method's order ``n``).
    band : tuple of float
        (w_low, w_high) in rad/s over which the error is measured.
    max_gain_error_db : float
        Largest :math:`|20\\log_{10}|L_r/L||` over the band.
    max_phase_error_deg : float
        Largest phase difference over the band in degrees.
    method : str
        The approximation of :math:`s^q` used, one of
        :data:`fotools.APPROXIMATION_METHODS`.
    loop : Loop
        The realised loop as a :class:`~fotools.Loop`: the exact rational part and delay
        times the realised factors in zero-pole form, ready for :func:`fotools.measure`
        and :func:`fotools.step`.
    """

    system: ct.StateSpace
    delay: float
    n: int
    factor_orders: tuple
    order: int
    band: tuple
    max_gain_error_db: float
    max_phase_error_deg: float
    method: str = "carlson"
    loop: Loop | None = None

    @property
    def error(self) -> ApproximationError:
        """The largest gain and phase error over ``band``, as the package's one error
        record."""
        return ApproximationError(gain_db=self.max_gain_error_db,
                                  phase_deg=self.max_phase_error_deg)


def realise(L: Loop | ct.TransferFunction | ct.StateSpace, order, *, band, method="carlson",
            about=None) -> Realisation:
    r"""Replace each fractional factor of an exact loop by a rational approximant of :math:`s^q`.

    The one realisation of the package: every route from a fractional loop to a
    python-control model (the book's cases, the robustness study, the designs) goes through
    it, with the approximant named by ``method`` and its order limits stated once, in the
    table of :mod:`fotools.approximations`.

    Parameters
    ----------
    L : Loop, control.TransferFunction, control.StateSpace or DeadTimePlant
        Exact loop (anything :func:`fotools.as_loop` takes) whose factors are
        :class:`~fotools.FractionalFactor` or rational. Rational inputs are passed
        through (order of the rational part, zero error).
    order : int
        The method's order (its limits: the table of :mod:`fotools.approximations`).
        For Carlson, the iterations per factor, 1 to 4, such that the approximant of
        :math:`s^{1/p}` (q read as the nearest m/p, p <= 10) has order
        :math:`((p+1)^n - 1)/p \le 40` (p = 2 up to n = 4, p <= 4 up to n = 3,
        any p at n = 2): its roots are found in 50-digit arithmetic, which
        bounds the cost to seconds. Larger orders are refused up front.
    band : (float, float)
        Frequency band in rad/s over which the realisation error is measured
        (normally a few decades around the gain crossover). The methods fitted over
        a band (Oustaloup, refined Oustaloup, Matsuda) fit each approximant over a band
        of the same width in decades, centred on its own operating point, so their
        error is largest at the band's edges: pass a wider band than the one that
        matters.
    method : str, optional
        One of :data:`fotools.APPROXIMATION_METHODS` (default ``"carlson"``, the paper's).
    about : float, optional
        Centre frequency in rad/s. Default: the geometric centre of
        ``band``. The factor :math:`(s+a)^q` is realised as :math:`H(s+a)`,
        with :math:`H` the approximant of :math:`s^q` centred at
        :math:`|j\,\mathrm{about} + a|`.

    Returns
    -------
    Realisation

    Raises
    ------
    ValueError
        If order is out of range for the method, the method is not one of
        :data:`fotools.APPROXIMATION_METHODS`, or the band is not an increasing positive
        pair.

    See Also
    --------
    fotools.approximations.carlson_zpk : the approximant Carlson's method uses.
    fotools.approximation_zpk : the approximant of every other method.
    fotools.isodamping.overshoot_spread : step responses of the realised loop.

    Notes
    -----
    :math:`q` is rounded to the nearest fraction ``m/p`` with ``p <= 10``
    (e.g. 0.33 -> 1/3, 0.66 -> 2/3, -0.8 -> -4/5, -0.99 -> -1, realised
    exactly); the rounding error is part of the reported error. Carlson's
    iteration for :math:`H^p = G = s` (Newton step :math:`H \leftarrow
    H\frac{(p-1)H^p + (p+1)G}{(p+1)H^p + (p-1)G}`, :math:`H_0 = 1`, eq. 3
    with its exponent corrected) is run in exact rational arithmetic and the
    result raised to the m-th power; zeros and poles are found with
    50-digit precision and the realisation is a cascade of first- and
    second-order sections, so orders of several tens stay accurate. The
    order after ``n`` steps is :math:`m((p+1)^n - 1)/p` per factor
    (1, 4, 13 for q = 1/2).

    Examples
    --------
    >>> import fotools as fo
    >>> L = fo.fractional.exact_loop(fo.FractionalFactor(0.5))
    >>> r = realise(L, 2, band=(0.1, 10.0))
    >>> r.factor_orders, round(r.max_phase_error_deg, 2)
    ((4,), 2.0)
    >>> r = realise(L, 3, band=(0.1, 10.0), method="oustaloup")   # 2N + 1 = 7 poles
    >>> r.factor_orders, round(r.error.phase_deg, 1)   # fitted over the band: worst at its edges
    ((7,), 22.8)
    """
    if not isinstance(method, str) or method not in APPROXIMATION_METHODS:
        raise ValueError(f"method must be one of {APPROXIMATION_METHODS}, got {method!r}")
    lo, hi = _v.w_range(band, "band")
    centre = math.sqrt(lo) * math.sqrt(hi) if about is None else _v.positive(about, "about")
    L = as_loop(L, "L")
    if method == "carlson":
        n = _v.integer(order, "order", minimum=1, maximum=4)
        power = functools.partial(_carlson_power, n=n)
    else:
        approximation_zpk(0.5, method=method, band=(lo, hi), order=order)  # order checked
        n = int(order)
        power = approximant(method, order=n, decades=math.log10(hi / lo) / 2)
    sections = [tf_ss(L.rational)]
    orders = []
    realised = L.approximated(power, centre=centre)
    for f in realised.factors:  # each factor its own cascade, as realise has always built it
        orders.append(len(f.poles()))
        sections.append(f.system)
    system = series(sections)
    w = np.logspace(math.log10(lo), math.log10(hi), 400)
    gain_db, phase_deg = _errors(system, L, w)
    return Realisation(system, L.delay, n, tuple(orders), system.nstates, (lo, hi),
                       gain_db, phase_deg, method, realised)


def _carlson_power(q, centre, *, n):
    """Carlson's approximant of s^q at ``centre``: the approximant realise passes."""
    return carlson_zpk(q, n, about=centre)


def carlson_offset_zpk(q, a, n, *, about=1.0) -> tuple[np.ndarray, np.ndarray, float]:
    r"""Zeros, poles and gain of :math:`1/(H(s) + a)`, H Carlson's approximant of :math:`s^q`.

    Parameters
    ----------
    q : float or fractions.Fraction
        Order, a small fraction m/p (see :func:`fotools.carlson_polynomials`);
        pass ``Fraction(2, 3)`` for the paper's 0.66.
    a : float
        Offset, >= 0.
    n : int
        Carlson iterations, >= 1, with an approximant of order at most
        :data:`fotools.approximations.CARLSON_MAX_ORDER` (50).
    about : float, optional
        Centre frequency of the approximant :math:`H(s) = \text{about}^q
        H_1(s/\text{about})`, rad/s, > 0, with ``order * |log10(about)| <= 250``.

    Returns
    -------
    zeros, poles : numpy.ndarray
        The roots of :math:`D` and of :math:`N + aD` for :math:`H = N/D`, in rad/s
        (real roots exactly real, complex ones in exact conjugate pairs).
    gain : float
        The ratio of their leading coefficients.

    Raises
    ------
    ValueError
        If ``a`` is negative or so large that :math:`N + aD` overflows, the order
        exceeds 50, or ``about`` is out of range.

    See Also
    --------
    carlson_offset_inverse : the same model as a state-space cascade.
    fotools.approximations.carlson_zpk : Carlson's approximant of :math:`s^q` alone.

    Notes
    -----
    The integer coefficients are exact; the roots come from the float companion
    matrix. Checked against 50-digit roots (mpmath) for n = 3 (order 42): the
    response agrees to 5e-12 relative, because the product form is insensitive to
    the splitting of the double roots of D (D is a square for q = 2/3).

    Examples
    --------
    >>> from fractions import Fraction
    >>> z, p, k = carlson_offset_zpk(Fraction(1, 2), 1.0, 1)   # (s + 3)/(4 s + 4): H = (3s+1)/(s+3)
    >>> z.tolist(), p.tolist(), k
    ([(-3+0j)], [(-1+0j)], 0.25)
    """
    a = _v.nonnegative(a, "a")
    about = _v.positive(about, "about")
    order = carlson_order(q, n)
    _v.at_most(order, "q and n", CARLSON_MAX_ORDER, " (the order of the approximant; its "
               "expanded coefficients leave floating point above it)")
    if order * abs(math.log10(about)) > 250:
        raise ValueError(f"about must keep about**order within floating point: order {order} "
                         f"with about = {_v.show(about)}; use about in "
                         f"[1e{-250 / order:.3g}, 1e{250 / order:.3g}] rad/s")
    poly = carlson_polynomials(q, n)
    deg = len(poly.den) - 1
    scale = about ** -np.arange(deg, -1, -1.0)  # s -> s/about, highest power first
    num = np.array([float(c) for c in poly.num]) * scale * about ** float(poly.q)
    den = np.array([float(c) for c in poly.den]) * scale
    with np.errstate(over="ignore"):  # refused just below, by name
        char = num + a * den
    if not np.all(np.isfinite(char)):
        raise ValueError(f"a = {_v.show(a)} makes the coefficients of N + aD overflow; "
                         "use a smaller offset")
    return _clean(np.roots(den)), _clean(np.roots(char)), float(den[0] / char[0])


def carlson_offset_inverse(q, a, n, *, about=1.0) -> ct.StateSpace:
    r"""Rational model of :math:`1/(s^q + a)` with :math:`s^q` replaced by Carlson's approximant.

    Parameters
    ----------
    q, a, n, about
        As in :func:`carlson_offset_zpk` (order, offset >= 0, Carlson iterations, centre
        frequency in rad/s); pass ``q = Fraction(2, 3)`` for the paper's 0.66.

    Returns
    -------
    control.StateSpace
        :math:`D/(N + aD)` for :math:`H = N/D`, as a cascade of first- and
        second-order sections (:func:`carlson_offset_zpk`), so orders of several
        tens stay accurate.

    See Also
    --------
    carlson_offset_zpk : the same model in zero-pole form.

    Examples
    --------
    >>> from fractions import Fraction
    >>> H = carlson_offset_inverse(Fraction(2, 3), 1.0, 2)
    >>> H.nstates, round(abs(complex(H(1j))), 4)    # exact |1/(j^(2/3) + 1)| = 0.5774
    (10, 0.577)
    """
    return zpk_ss(*carlson_offset_zpk(q, a, n, about=about))


def model_error(model: Loop | ct.TransferFunction | ct.StateSpace,
                exact: Loop | ct.TransferFunction | ct.StateSpace, *, band,
                points=400) -> ApproximationError:
    r"""Largest gain (dB) and phase (deg) error of a model loop against the exact one over a band.

    Parameters
    ----------
    model, exact : Loop, control.TransferFunction or control.StateSpace
        The rational (or any) model and the loop it stands for (any
        :class:`fotools.Loop`; a rational system is read as the loop it is).
    band : (float, float)
        ``(w_low, w_high)`` in rad/s, ``0 < w_low < w_high``, at most 30 decades.
    points : int, optional
        Frequencies, log-spaced over the band including both ends, 2 to 10**5.

    Returns
    -------
    ApproximationError
        ``(gain_db, phase_deg)``: :math:`\max |20\log_{10}|M/L||` and
        :math:`\max |\angle(M/L)|` over the grid, for :math:`M` the model and :math:`L`
        the exact loop (the phase of the ratio in (-180, 180] degrees).

    See Also
    --------
    realise : reports the same two errors for the realisation it builds.

    Examples
    --------
    >>> import control as ct
    >>> exact = ct.tf([1], [1, 0])                        # 1/s
    >>> model = ct.tf([1], [1, 0]) * ct.tf([1], [0.1, 1])  # with a lag at 10 rad/s
    >>> gain_db, phase_deg = model_error(model, exact, band=(0.01, 10.0))
    >>> round(gain_db, 4), round(phase_deg, 4)            # 10 log10(2), atan(1): at 10 rad/s
    (3.0103, 45.0)
    """
    model, exact = as_loop(model, "model"), as_loop(exact, "exact")
    lo, hi = _v.w_range(band, "band")
    points = _v.integer(points, "points", minimum=2, maximum=10**5)
    w = np.logspace(math.log10(lo), math.log10(hi), points)
    gain_db, phase_deg = ratio_error(model.response(w) / exact.response(w))
    return ApproximationError(gain_db=gain_db, phase_deg=phase_deg)


# -- private helpers ---------------------------------------------------------


def _ss_response(sys: ct.StateSpace, w):
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    n = A.shape[0]
    out = np.empty(w.size, dtype=complex)
    for i, wi in enumerate(w):
        out[i] = D[0, 0] + (C @ np.linalg.solve(1j * wi * np.eye(n) - A, B))[0, 0] if n else D[0, 0]
    return out


def _errors(system, loop: Loop, w):
    exact = loop.response(w) * np.exp(1j * w * loop.delay)  # compare the rational parts
    return ratio_error(_ss_response(system, w) / exact)


def _clean(roots):
    r = np.asarray(roots, dtype=complex)
    real = np.abs(r.imag) <= 1e-12 * np.maximum(1.0, np.abs(r))
    r = np.where(real, r.real + 0j, r)
    # keep exact conjugate pairs (np.roots returns them up to rounding)
    upper = r[r.imag > 0]
    return np.concatenate([r[r.imag == 0], upper, upper.conj()])
