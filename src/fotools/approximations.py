r"""Five rational approximations of the fractional operator :math:`s^q`, side by side.

:func:`approximate` builds any of them over a band :math:`[\omega_b, \omega_h]`
(rad/s) with centre :math:`\omega_c = \sqrt{\omega_b\omega_h}`;
:func:`approximation_zpk` gives their zeros, poles and gain, and
:func:`approximation_error` their largest phase and gain error against the
exact :math:`(j\omega)^q` over a band. The meaning of ``order`` is each
method's own:

=======================  ===================  ==========================================
method                   ``order``            degree (zeros = poles)
=======================  ===================  ==========================================
``"carlson"``            iterations n         :math:`m((p+1)^n-1)/p` for :math:`q = m/p`
``"oustaloup"``          N                    :math:`2N + 1`
``"refined-oustaloup"``  N                    :math:`N + 2`
``"matsuda"``            N (2N+1 points)      :math:`N`
``"cfe"``                n (Pade [n/n])       :math:`n`
=======================  ===================  ==========================================

* **Carlson** -- Newton's iteration for the p-th root (:func:`fotools.carlson`),
  centred at :math:`\omega_c`; only the centre of ``band`` is used.
* **Oustaloup** -- recursive distribution of :math:`2N+1` real zero-pole pairs
  over the band (:func:`fotools.oustaloup`).
* **Refined Oustaloup** (Xue, Zhao and Chen) -- :math:`N` pairs
  :math:`\omega'_k = \omega_b\omega_u^{(2k-1-q)/N}`,
  :math:`\omega_k = \omega_b\omega_u^{(2k-1+q)/N}`, :math:`\omega_u =
  \sqrt{\omega_h/\omega_b}`, times :math:`(d\omega_h/b)^q (ds^2 +
  b\omega_h s)/(d(1-q)s^2 + b\omega_h s + dq)` with :math:`b = 10`,
  :math:`d = 9`, which improves the fit near the band edges. This is the
  formula of Xue's FOTF ``new_fod`` and of FOMCON's ``oustapp(..., 'ref')``
  (whose :math:`2M+1` pairs are this ``order`` :math:`N = 2M+1`; the two agree
  to 1e-15 for a band centred at 1 rad/s, ``tests/test_approximations.py``).
  The published correcting factor is not invariant under a change of
  frequency scale: its constant term :math:`dq` carries no frequency, which
  holds only for :math:`\omega_b\omega_h = 1`. FOMCON and FOTF use it as
  printed on any band; on :math:`[\omega_c/100, 100\omega_c]` with
  :math:`\omega_c = 0.265` rad/s it puts a pole inside the band and errs by
  21 degrees at :math:`\omega_c/10` for :math:`q = 0.33`, :math:`N = 5`.
  Here the formula is applied in the normalised frequency
  :math:`s/\omega_c` and scaled back by :math:`\omega_c^q`, so the filter is
  the same on every band of the same width. As published, its gain is
  :math:`(d/b)^q` below :math:`|s^q|` in mid-band (-0.46 dB for
  :math:`q = 1/2`): the Oustaloup product contributes
  :math:`(\omega/\omega_h)^q` there and the printed gain is
  :math:`(d\omega_h/b)^q`, not :math:`\omega_h^q`. Kept as published. For
  :math:`0 < q < 1` it has a zero *at the origin* (the filter
  differentiates at very low frequency); for :math:`q < 0` it is the
  reciprocal of the filter for :math:`|q|`, so it has a pole at the origin.
  Both are on the imaginary axis, not in the right half-plane.
* **Matsuda** (Matsuda and Fujii) -- continued-fraction interpolation of
  :math:`s^q` at :math:`2N+1` real points spaced geometrically over the band
  (Thiele's inverse differences).
* **CFE** -- the continued-fraction expansion of :math:`(1 + x)^q`,
  :math:`x = s/\omega_c - 1` (Khovanskii; Vinagre et al.), whose convergents
  are the Pade approximants :math:`[n/n]`; :math:`n = 1` is Carlson's
  first-order form. Only the centre of ``band`` is used.

All five are stable with zeros in the closed left half-plane for
:math:`0 < |q| < 1` (``tests/test_approximations.py`` checks every method over
a grid of q and order). High orders come as a well-conditioned state-space
cascade (degree above 10), lower ones as a transfer function.

References
----------
G. E. Carlson, C. A. Halijak, "Approximation of fractional capacitors
(1/s)^(1/n) by a regular Newton process", IEEE Trans. Circuit Theory 11(2),
1964, 210-213.
A. Oustaloup, F. Levron, B. Mathieu, F. M. Nanot, "Frequency-band complex
noninteger differentiator: characterization and synthesis", IEEE Trans.
Circuits Syst. I 47(1), 2000, 25-39.
D. Xue, C. Zhao, Y. Q. Chen, "A modified approximation method of fractional
order system", Proc. IEEE ICMA, 2006, 1043-1048.
K. Matsuda, H. Fujii, "H-infinity optimized wave-absorbing control:
analytical and experimental results", J. Guid. Control Dyn. 16(6), 1993,
1146-1153.
B. M. Vinagre, I. Podlubny, A. Hernandez, V. Feliu, "Some approximations of
fractional order operators used in control theory and applications", Fract.
Calc. Appl. Anal. 3(3), 2000, 231-248.
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import NamedTuple

import control as ct
import mpmath
import numpy as np

from . import _validate as _v
from ._oustaloup import oustaloup_zpk
from ._ratio import ratio_error
from ._statespace import zpk_ss
from .realisation import carlson_zpk

__all__ = [
    "APPROXIMATION_METHODS",
    "ApproximationZpk",
    "ApproximationError",
    "approximate",
    "approximation_zpk",
    "approximation_error",
]

#: The five method names :func:`approximate` accepts.
APPROXIMATION_METHODS = ("carlson", "oustaloup", "refined-oustaloup", "matsuda", "cfe")

_TF_MAX_DEGREE = 10
_MAX_ORDER = {"carlson": 4, "oustaloup": 30, "refined-oustaloup": 40, "matsuda": 12, "cfe": 12}


class ApproximationZpk(NamedTuple):
    """Zeros, poles and gain of a rational approximation of s^q."""

    zeros: np.ndarray
    poles: np.ndarray
    gain: float
    method: str
    order: int

    @property
    def degree(self) -> int:
        """Number of poles."""
        return int(self.poles.size)

    def response(self, omega) -> np.ndarray:
        """Complex response at ``omega`` (rad/s), from the factored form."""
        w = _v.omega(omega)
        jw = 1j * w[:, None]
        return self.gain * np.prod(jw - self.zeros, axis=1) / np.prod(jw - self.poles, axis=1)


class ApproximationError(NamedTuple):
    """Largest error of an approximation of s^q over a band."""

    phase_deg: float
    gain_db: float


ApproximationError.phase_deg.__doc__ = "``max |phase - 90 q|`` over the band, degrees (float)."
ApproximationError.gain_db.__doc__ = (
    "``max |20 log10(|H| / omega^q)|`` over the band, dB (float)."
)


def approximation_zpk(q, *, method, band, order) -> ApproximationZpk:
    r"""Zeros, poles and gain of an approximation of :math:`s^q` (see the module docstring).

    Parameters
    ----------
    q : float or fractions.Fraction
        Order in (-1, 1), not 0. Carlson needs a fraction m/p with p <= 10
        (a float must equal one to 1e-9).
    method : {"carlson", "oustaloup", "refined-oustaloup", "matsuda", "cfe"}
    band : tuple of float
        ``(w_low, w_high)`` in rad/s, ``0 < w_low < w_high``.
    order : int
        The method's order (module docstring), from 1 to its maximum (Carlson
        4, Oustaloup 30, refined Oustaloup 40, Matsuda and CFE 12).

    Returns
    -------
    ApproximationZpk

    Raises
    ------
    ValueError
        For an unknown method, q outside (-1, 1) or 0, a bad band, an order out
        of range, or a q Carlson cannot take.

    See Also
    --------
    approximation_error : its largest phase and gain error against s^q.
    fotools.robustness.realise_loop : the approximation put into a loop.

    Examples
    --------
    >>> import numpy as np
    >>> H = approximation_zpk(0.5, method="cfe", band=(0.1, 10.0), order=4)
    >>> H.degree, round(float(np.degrees(np.angle(H.response(1.0)[0]))), 6)   # 45 at the centre
    (4, 45.0)
    """
    if not isinstance(method, str) or method not in APPROXIMATION_METHODS:
        raise ValueError(f"method must be one of {APPROXIMATION_METHODS}, got {method!r}")
    q_in = q
    q = _v.order_q(q)
    lo, hi = _band(band)
    order = _v.integer(order, "order", minimum=1, maximum=_MAX_ORDER[method])
    wc = math.sqrt(lo * hi)
    if method == "carlson":
        frac = Fraction(q_in).limit_denominator(10)
        if abs(float(frac) - q) > 1e-9 * abs(q):
            raise ValueError(f"carlson needs q = m/p with p <= 10, got q={q_in!r}")
        z, p, k = carlson_zpk(float(frac), order, about=wc)
    elif method == "oustaloup":
        h = oustaloup_zpk(q, w_low=lo, w_high=hi, order=order)
        z, p, k = h.zeros, h.poles, h.gain
    elif method == "refined-oustaloup":
        z, p, k = _refined_oustaloup(abs(q), lo, hi, order)
        if q < 0:
            z, p, k = p, z, 1.0 / k
    elif method == "matsuda":
        z, p, k = _matsuda(q, lo, hi, order)
    else:
        z, p, k = _cfe(q, wc, order)
    z = np.asarray(z, dtype=complex)
    p = np.asarray(p, dtype=complex)
    return ApproximationZpk(_clean(z), _clean(p), float(np.real(k)), method, order)


def approximate(q, *, method, band, order):
    r"""A rational approximation of :math:`s^q` as a python-control system.

    Parameters
    ----------
    q, method, band, order
        As in :func:`approximation_zpk`.

    Returns
    -------
    control.TransferFunction or control.StateSpace
        A transfer function up to degree 10; above, a cascade of first- and
        second-order sections (expanded polynomials of higher degree lose
        accuracy in floating point).

    See Also
    --------
    approximation_zpk : its zeros, poles and gain.
    approximation_error : its largest error against s^q on a band.
    fotools.robustness.verdict_robustness : the book's verdicts re-run on each method.

    Examples
    --------
    >>> import numpy as np
    >>> H = approximate(0.5, method="oustaloup", band=(1e-2, 1e2), order=2)
    >>> type(H).__name__, round(float(np.degrees(np.angle(H(1j)))), 1)
    ('TransferFunction', 45.0)
    >>> approximate(0.5, method="oustaloup", band=(1e-2, 1e2), order=6).nstates
    13
    """
    h = approximation_zpk(q, method=method, band=band, order=order)
    if h.degree <= _TF_MAX_DEGREE:
        num = h.gain * np.real(np.poly(h.zeros)) if h.zeros.size else np.array([h.gain])
        den = np.real(np.poly(h.poles)) if h.poles.size else np.array([1.0])
        return ct.tf(num, den)
    return zpk_ss(h.zeros, h.poles, h.gain)


def approximation_error(q, approximation, *, band, points=801) -> ApproximationError:
    r"""Largest phase and gain error of an approximation against :math:`(j\omega)^q`.

    Parameters
    ----------
    q : float
        The order it approximates.
    approximation : ApproximationZpk, control.TransferFunction or control.StateSpace
    band : tuple of float
        ``(w_low, w_high)`` in rad/s.
    points : int, optional
        Log-spaced frequencies, >= 2.

    Returns
    -------
    ApproximationError

    See Also
    --------
    approximate : the approximant it measures.

    Examples
    --------
    >>> H = approximation_zpk(0.5, method="oustaloup", band=(1e-3, 1e3), order=4)
    >>> e = approximation_error(0.5, H, band=(1e-1, 1e1))
    >>> bool(e.phase_deg < 0.6), bool(e.gain_db < 0.1)
    (True, True)
    """
    q = _v.order_q(q)
    lo, hi = _band(band)
    n = _v.integer(points, "points", minimum=2, maximum=10**6)
    w = np.geomspace(lo, hi, n)
    if isinstance(approximation, ApproximationZpk):
        H = approximation.response(w)
    elif isinstance(approximation, ct.TransferFunction | ct.StateSpace):
        H = np.asarray(approximation(1j * w)).reshape(-1)
    else:
        raise TypeError(
            "approximation must be an ApproximationZpk, TransferFunction or StateSpace, got "
            f"{type(approximation).__name__}"
        )
    ratio = H / np.exp(q * np.log(1j * w))
    gain_db, phase_deg = ratio_error(ratio)
    return ApproximationError(phase_deg, gain_db)


# -- private helpers ---------------------------------------------------------


def _band(band):
    try:
        lo, hi = band
    except (TypeError, ValueError) as err:
        raise ValueError(f"band must be a pair (w_low, w_high) in rad/s, got {band!r}") from err
    lo = _v.positive(lo, "band[0]")
    hi = _v.positive(hi, "band[1]")
    if lo >= hi:
        raise ValueError(f"band must have w_low < w_high, got {band!r}")
    return lo, hi


def _clean(r):
    r = np.asarray(r, dtype=complex)
    return np.where(np.abs(r.imag) < 1e-10 * np.maximum(1.0, np.abs(r)), r.real + 0j, r)


def _refined_oustaloup(q, lo, hi, N, b=10.0, d=9.0):
    # The published formula is written for a band centred at 1 rad/s (its constant
    # term d q carries no frequency); build it in s/wc and scale back, s^q = wc^q (s/wc)^q.
    wc = math.sqrt(lo * hi)
    lo, hi = lo / wc, hi / wc
    k = np.arange(1, N + 1)
    wu = math.sqrt(hi / lo)
    wkp = lo * wu ** ((2 * k - 1 - q) / N)
    wk = lo * wu ** ((2 * k - 1 + q) / N)
    # (d s^2 + b wh s)/(d (1-q) s^2 + b wh s + d q): zeros 0 and -b wh/d
    z = np.concatenate([-wkp, [0.0, -b * hi / d]])
    p = np.concatenate([-wk, np.roots([d * (1 - q), b * hi, d * q])])
    gain = (d * hi / b) ** q * d / (d * (1 - q))
    return z * wc, p * wc, gain * wc**q


def _matsuda(q, lo, hi, N):
    """Thiele continued fraction through s_k^q at 2N+1 geometric points, in s/wc."""
    wc = math.sqrt(lo * hi)
    x = np.geomspace(lo, hi, 2 * N + 1) / wc
    v = x**q
    a = np.empty(x.size)
    for i in range(x.size):
        a[i] = v[i]
        v[i + 1:] = (x[i + 1:] - x[i]) / (v[i + 1:] - v[i])
    P_prev, P = np.array([1.0]), np.array([a[0]])
    Q_prev, Q = np.array([0.0]), np.array([1.0])
    for i in range(1, x.size):
        lin = np.array([1.0, -x[i - 1]])
        P_prev, P = P, np.polyadd(a[i] * P, np.polymul(lin, P_prev))
        Q_prev, Q = Q, np.polyadd(a[i] * Q, np.polymul(lin, Q_prev))
    return _scaled_roots(P, Q, wc, q)


def _cfe(q, wc, n):
    """Pade [n/n] of (1 + x)^q at x = 0 (40-digit arithmetic), with x = s/wc - 1."""
    with mpmath.workdps(40):
        qm = mpmath.mpf(q)
        taylor = [mpmath.binomial(qm, j) for j in range(2 * n + 1)]
        p_asc, r_asc = mpmath.pade(taylor, n, n)
        shift = np.poly1d([1.0, -1.0])  # x = s' - 1
        p = np.poly1d([float(c) for c in reversed(p_asc)])(shift)
        r = np.poly1d([float(c) for c in reversed(r_asc)])(shift)
    return _scaled_roots(p.coeffs, r.coeffs, wc, q)


def _scaled_roots(num, den, wc, q):
    """Zeros, poles, gain of num(s/wc)/den(s/wc) * wc^q."""
    num = np.trim_zeros(np.asarray(num, dtype=float), "f")
    den = np.trim_zeros(np.asarray(den, dtype=float), "f")
    z = np.roots(num) * wc
    p = np.roots(den) * wc
    gain = num[0] / den[0] * wc ** (q - z.size + p.size)
    return z, p, gain
