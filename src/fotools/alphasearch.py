r"""The alpha search of eq. 16-20: marginal gain of the shaped loop as a function of alpha.

Eq. 16 puts the first-order shaper :math:`(s+\alpha)/(\alpha s+1)` and a
factor :math:`1/\alpha` in front of the PID loop,

.. math:: 1 + K \frac{1}{\alpha}\,\frac{s+\alpha}{\alpha s+1}\,G_c(s)\,G_p(s) = 0,

and the paper then picks the :math:`\alpha` that maximises the marginal gain
:math:`K_m` (eq. 19-20). The Routh table the paper prints for the DC motor
leaves the :math:`1/\alpha` out; both versions are supported here
(``include_inverse_alpha``). Since the factor only rescales the gain,
:math:`K_m` with it is :math:`\alpha` times :math:`K_m` without it.

:func:`alpha_search` returns :math:`K_m(\alpha)` on a grid,
:func:`shaped_loop` the loop of eq. 16 without K, and
:func:`characteristic_polynomial` the closed-loop polynomial with symbolic
K and alpha, whose Routh array (:func:`fotools.routh_array`) is the table of
Section III-A.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import control as ct
import numpy as np
import sympy as sp

from . import _validate as _v
from .stability import marginal_gain

__all__ = [
    "AlphaSearch",
    "alpha_search",
    "characteristic_polynomial",
    "paper_routh_rows",
    "shaped_loop",
]


@dataclass(frozen=True)
class AlphaSearch:
    """Result of :func:`alpha_search`: the marginal gain on a grid of alpha."""

    alphas: np.ndarray
    """The alpha grid (> 0)."""
    K_m: np.ndarray
    """Marginal gain at each alpha (inf where no K > 0 destabilises)."""
    w_pc: np.ndarray
    """Oscillation frequency at K_m in rad/s (nan where K_m is inf)."""
    include_inverse_alpha: bool
    """Whether the 1/alpha factor of eq. 16 is in the loop."""

    @property
    def unbounded(self) -> np.ndarray:
        """Mask of the alphas for which the loop is stable for every K > 0."""
        return np.isinf(self.K_m)

    @property
    def alpha_max(self) -> float:
        """The alpha with the largest K_m on the grid, or nan if that maximum is not unique.

        The maximum is not unique when K_m is infinite at more than one alpha.
        """
        if int(np.sum(self.unbounded)) > 1:
            return math.nan
        finite = np.where(np.isnan(self.K_m), -np.inf, self.K_m)
        return float(self.alphas[int(np.argmax(finite))])


def shaped_loop(plant, controller, alpha, *, include_inverse_alpha=True) -> ct.TransferFunction:
    r"""The open loop of eq. 16 without K: :math:`\alpha^{-1}\frac{s+\alpha}{\alpha s+1} G_c G_p`.

    Parameters
    ----------
    plant, controller : control.TransferFunction
        :math:`G_p` and :math:`G_c`.
    alpha : float
        Shaper parameter, > 0 (< 1 differentiates, > 1 integrates).
    include_inverse_alpha : bool, optional
        Keep the :math:`1/\alpha` of eq. 16 (default) or leave it out, as the
        paper's Routh table does.

    Returns
    -------
    control.TransferFunction

    Raises
    ------
    ValueError
        If alpha <= 0.
    TypeError
        If plant or controller is not a transfer function, or
        ``include_inverse_alpha`` is not True or False.

    See Also
    --------
    alpha_search : :math:`K_m` of this loop over a grid of alphas.
    fotools.firstorder.carlson_first_order : the factor :math:`(s + \alpha)/(\alpha s + 1)`.

    Examples
    --------
    >>> import control as ct
    >>> L = shaped_loop(ct.tf([1], [1, 1]), ct.tf([1], [1]), 0.5)
    >>> L.num[0][0], L.den[0][0]
    (array([2., 1.]), array([0.5, 1.5, 1. ]))
    """
    include_inverse_alpha = _v.flag(include_inverse_alpha, "include_inverse_alpha")
    plant = _v.nonzero_tf(plant, "plant")
    controller = _v.nonzero_tf(controller, "controller")
    a = _v.positive(alpha, "alpha")
    shaper = ct.tf([1.0, a], [a, 1.0])
    gain = 1.0 / a if include_inverse_alpha else 1.0
    return gain * shaper * controller * plant


def alpha_search(plant, controller, alphas, *, include_inverse_alpha=True) -> AlphaSearch:
    r"""Marginal gain :math:`K_m(\alpha)` of the loop of eq. 16 on a grid of alphas.

    Parameters
    ----------
    plant, controller : control.TransferFunction
        :math:`G_p` and :math:`G_c`; the product must be proper.
    alphas : array_like
        Shaper parameters, all > 0 and finite.
    include_inverse_alpha : bool, optional
        Keep the :math:`1/\alpha` of eq. 16 (default) or leave it out.

    Returns
    -------
    AlphaSearch

    Raises
    ------
    ValueError
        If an alpha is <= 0 or not finite, or the loop is improper.
    TypeError
        If ``include_inverse_alpha`` is not True or False.

    See Also
    --------
    shaped_loop : the loop at one alpha.
    characteristic_polynomial : its closed-loop polynomial in K and alpha.
    fotools.stability.marginal_gain : :math:`K_m` of one loop.

    Notes
    -----
    Eq. 16-20: the paper maximises :math:`K_m` over alpha and reports
    :math:`\alpha = 0.5` for the DC motor. Where the loop is stable for every
    K > 0, :math:`K_m = \infty` and the criterion cannot single out an alpha.

    Examples
    --------
    >>> import control as ct
    >>> s = ct.tf("s")
    >>> r = alpha_search(1 / ((s + 1) * (s + 2)), 1 / s, [0.5, 1.0, 2.0])
    >>> [round(float(k), 4) for k in r.K_m]
    [6.3029, 6.0, 3.0]
    """
    include_inverse_alpha = _v.flag(include_inverse_alpha, "include_inverse_alpha")
    a = _v.omega(alphas, "alphas")
    out_k, out_w = np.empty(a.size), np.empty(a.size)
    for i, ai in enumerate(a):
        m = marginal_gain(shaped_loop(plant, controller, ai,
                                      include_inverse_alpha=include_inverse_alpha))
        out_k[i], out_w[i] = m.K_m, m.w_pc
    return AlphaSearch(alphas=a, K_m=out_k, w_pc=out_w,
                       include_inverse_alpha=bool(include_inverse_alpha))


def characteristic_polynomial(plant, controller, *, include_inverse_alpha=True,
                              K=None, alpha=None, s=None) -> sp.Poly:
    r"""Closed-loop polynomial of eq. 16 with symbolic K and alpha.

    The numerator of :math:`1 + K\alpha^{-1}\frac{s+\alpha}{\alpha s+1}G_cG_p`,
    cleared of denominators (multiplied by :math:`\alpha` when the factor is
    kept), so the leading coefficient is the one of the paper's table.
    Float coefficients are read as decimals rounded to 12 significant digits, so
    a plant computed from physical parameters (0.005000000000000001) gives the
    paper's exact decimals.

    Parameters
    ----------
    plant, controller : control.TransferFunction
        :math:`G_p` and :math:`G_c`.
    include_inverse_alpha : bool, optional
        Keep the :math:`1/\alpha` of eq. 16 (default) or leave it out.
    K, alpha, s : sympy.Symbol, optional
        Symbols to use (default ``K``, ``alpha``, ``s``). ``K`` and ``alpha``
        may also be finite real numbers (or real sympy expressions); ``s``
        must be a Symbol.

    Returns
    -------
    sympy.Poly
        In ``s``, coefficients polynomial in ``K`` and ``alpha``.

    See Also
    --------
    fotools.routh.routh_array : its Routh array.
    fotools.routh.routh_conditions : its stability conditions in K.
    paper_routh_rows : the rows the paper prints, to compare.

    Examples
    --------
    >>> import control as ct
    >>> p = characteristic_polynomial(ct.tf([1], [1, 1]), ct.tf([1], [1, 0]),
    ...                               include_inverse_alpha=False)
    >>> p.all_coeffs()
    [alpha, alpha + 1, K + 1, K*alpha]
    """
    include_inverse_alpha = _v.flag(include_inverse_alpha, "include_inverse_alpha")
    plant = _v.nonzero_tf(plant, "plant")
    controller = _v.nonzero_tf(controller, "controller")
    K = sp.Symbol("K") if K is None else _symbol_or_real(K, "K")
    alpha = sp.Symbol("alpha") if alpha is None else _symbol_or_real(alpha, "alpha")
    s = sp.Symbol("s") if s is None else s
    if not isinstance(s, sp.Symbol):
        raise TypeError(f"s must be a sympy.Symbol, got {s!r} of type {type(s).__name__}")
    num = _sym_poly(plant.num[0][0], s) * _sym_poly(controller.num[0][0], s)
    den = _sym_poly(plant.den[0][0], s) * _sym_poly(controller.den[0][0], s)
    if include_inverse_alpha:
        expr = alpha * (alpha * s + 1) * den + K * (s + alpha) * num
    else:
        expr = (alpha * s + 1) * den + K * (s + alpha) * num
    return sp.Poly(sp.expand(expr), s)


def _symbol_or_real(x, name):
    """A sympy Symbol or expression, or a finite real number (as a sympy number)."""
    if isinstance(x, sp.Basic):
        if x.is_number and not x.is_real:
            raise ValueError(f"{name} must be real, got {x}")
        return x
    value = _v.real_scalar(x, name)
    return sp.Rational(x) if isinstance(x, int | Fraction) else sp.Float(value)


def paper_routh_rows(K=None, alpha=None) -> dict:
    r"""The :math:`s^4` and :math:`s^3` rows of the Routh table printed in Section III-A.

    Transcribed from the paper for the DC motor (eq. 17) with the PI of
    eq. 18, so they can be compared with :func:`fotools.routh_array` of
    :func:`characteristic_polynomial` (``include_inverse_alpha=False``).

    Parameters
    ----------
    K, alpha : sympy.Symbol, optional
        The loop gain and the shaper's alpha (default: the symbols ``K`` and
        ``alpha``); either may also be a finite real number or a real sympy
        expression, as in :func:`characteristic_polynomial`.

    Returns
    -------
    dict
        ``{4: (3 entries), 3: (3 entries)}`` as sympy expressions.

    See Also
    --------
    characteristic_polynomial : the polynomial the rows belong to.
    fotools.routh.routh_array : the same rows, computed.

    Examples
    --------
    >>> paper_routh_rows()[3]
    (3*alpha/50 + 1/200, 41*K*alpha/2500 + 33*K/1250 + 1001/10000, 0)
    """
    K = sp.Symbol("K") if K is None else _symbol_or_real(K, "K")
    alpha = sp.Symbol("alpha") if alpha is None else _symbol_or_real(alpha, "alpha")
    r = sp.Rational
    return {
        4: (r("0.005") * alpha, r("0.1001") * alpha + r("0.06") + r("0.0164") * K,
            r("0.0264") * alpha * K),
        3: (r("0.06") * alpha + r("0.005"), r("0.1001") + r("0.0264") * K
            + r("0.0164") * alpha * K, sp.Integer(0)),
    }


def _sym_poly(coeffs, s):
    # 12 significant digits: drops the binary round-off of computed coefficients
    cs = [sp.Rational(f"{float(c):.12g}") for c in np.atleast_1d(coeffs)]
    n = len(cs) - 1
    return sum((c * s ** (n - i) for i, c in enumerate(cs)), sp.Integer(0))
