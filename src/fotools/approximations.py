r"""Five rational approximations of the fractional operator :math:`s^q`, side by side.

:func:`approximate` builds any of them over a band :math:`[\omega_b, \omega_h]`
(rad/s) with centre :math:`\omega_c = \sqrt{\omega_b\omega_h}`;
:func:`approximation_zpk` gives their zeros, poles and gain, and
:func:`approximation_error` their largest phase and gain error against the
exact :math:`(j\omega)^q` over a band; :func:`fotools.realise` puts them in
place of a loop's fractional factors. The meaning of ``order`` is each
method's own, and this table holds its limits, the same for every function
that takes a method (checked by ``tests/test_approximations.py``):

=======================  =================  ===========  ==========================================
method                   ``order``          limits       degree (zeros = poles)
=======================  =================  ===========  ==========================================
``"carlson"``            iterations n       1 to 4 (*)   :math:`m((p+1)^n-1)/p` for :math:`q = m/p`
``"oustaloup"``          N                  1 to 30      :math:`2N + 1`
``"refined-oustaloup"``  N                  1 to 40      :math:`N + 2`
``"matsuda"``            N (2N+1 points)    1 to 12 (+)  :math:`N`
``"cfe"``                n (Pade [n/n])     1 to 12      :math:`n`
=======================  =================  ===========  ==========================================

(*) and at most degree 40 for the approximant of :math:`s^{1/p}`, whose roots
are found in 50-digit arithmetic; q is read as the nearest m/p with p <= 10
(0.66 as 2/3), the one rule of :func:`order_fraction`.
(+) fewer on a narrow band, where the inverse differences lose their digits
(the error names the largest order the band supports).

* **Carlson** -- Newton's iteration for the p-th root (:func:`fotools.carlson`),
  centred at :math:`\omega_c`; only the centre of ``band`` is used.
* **Oustaloup** -- recursive distribution of :math:`2N+1` real zero-pole pairs
  over the band (:func:`fotools.approximations.oustaloup`).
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

Every approximant :func:`approximation_zpk` returns is stable and minimum
phase: all its poles and zeros lie in the open left half-plane, with one
exception of principle, the refined Oustaloup filter's single root at
:math:`s = 0` (a zero for :math:`q > 0`, a pole for :math:`q < 0`, from the
published formula; see above). A combination of q, band and order for which
that cannot be guaranteed is refused with a ValueError that says why
(``tests/test_approximation_sweep.py`` sweeps q, bands from 0.5 to 12 decades
and every order of every method). Matsuda's inverse differences lose about
:math:`2N(1 + \log_{10}(1/\text{decades}))` digits to cancellation (28 digits
for :math:`N = 12` on half a decade): in double precision they put spurious
pole-zero pairs in the right half-plane from :math:`N \approx 7`, so they are
computed in multiple precision, at two working precisions that must agree.
Bands span at most 30 decades. High orders come as a well-conditioned
state-space cascade (degree above 10, or expanded coefficients beyond floating
point), lower ones as a transfer function.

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

import functools
import math
import warnings
from fractions import Fraction
from typing import NamedTuple

import control as ct
import mpmath
import numpy as np

from . import _validate as _v

# Carlson's iteration (eq. 1-8) and Oustaloup's filter are defined in private modules (their
# names would clash with their functions); this module is the public path to their other names
from ._carlson import (  # noqa: F401
    CARLSON_MAX_ORDER,
    CarlsonPolynomials,
    carlson_band,
    carlson_eq3,
    carlson_eq3_response,
    carlson_order,
    carlson_zpk,
    order_fraction,
)
from ._oustaloup import OUSTALOUP_MAX_TF_ORDER, OustaloupZpk, oustaloup, oustaloup_zpk  # noqa: F401
from ._ratio import ratio_error
from ._statespace import zpk_ss

__all__ = [
    "APPROXIMATION_METHODS",
    "ApproximationError",
    "ApproximationZpk",
    "approximate",
    "approximation_zpk",
    "approximation_error",
    "approximant",
]

#: The five method names :func:`approximate` accepts.
APPROXIMATION_METHODS = ("carlson", "oustaloup", "refined-oustaloup", "matsuda", "cfe")

_TF_MAX_DEGREE = 10
_TF_MAX_LOG10 = 250  # expanded coefficients are products of up to ``degree`` roots
_SYSTEM_RTOL = 1e-3  # largest relative departure of approximate()'s system from the factors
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
        """Complex response at ``omega`` (rad/s), from the factored form.

        Zeros and poles are paired in order of magnitude, so that no partial
        product leaves floating point (61 roots near 1e6 rad/s would overflow a
        product of the zeros alone).
        """
        w = _v.omega(omega)
        jw = 1j * w[:, None]
        z = self.zeros[np.argsort(np.abs(self.zeros), kind="stable")]
        p = self.poles[np.argsort(np.abs(self.poles), kind="stable")]
        n = min(z.size, p.size)
        out = self.gain * np.prod((jw - z[:n]) / (jw - p[:n]), axis=1)
        return out * np.prod(jw - z[n:], axis=1) / np.prod(jw - p[n:], axis=1)




class ApproximationError(NamedTuple):
    """The largest gain and phase error of a rational model against what it stands for, over
    a band: the one error record of the package (:func:`approximation_error` for an
    approximant of :math:`s^q`, :func:`fotools.realisation.model_error` and
    :attr:`fotools.realisation.Realisation.error` for a loop).

    Examples
    --------
    >>> e = ApproximationError(gain_db=0.5, phase_deg=2.0)
    >>> e.gain_db, e.phase_deg
    (0.5, 2.0)
    """

    gain_db: float
    phase_deg: float


ApproximationError.gain_db.__doc__ = (
    "Largest ``|20 log10(|model| / |exact|)|`` over the band, dB (float).")
ApproximationError.phase_deg.__doc__ = (
    "Largest ``|angle(model / exact)|`` over the band, degrees in [0, 180] (float).")


def approximation_zpk(q, *, method, band, order) -> ApproximationZpk:
    r"""Zeros, poles and gain of an approximation of :math:`s^q` (see the module docstring).

    Parameters
    ----------
    q : float or fractions.Fraction
        Order in (-1, 1), with :math:`|q| \ge 10^{-30}`. Carlson needs a fraction m/p
        with p <= 10 (a float must equal one to 1e-9).
    method : {"carlson", "oustaloup", "refined-oustaloup", "matsuda", "cfe"}
    band : tuple of float
        ``(w_low, w_high)`` in rad/s, ``0 < w_low < w_high``.
    order : int
        The method's order (module docstring), from 1 to its maximum (Carlson
        4, Oustaloup 30, refined Oustaloup 40, Matsuda and CFE 12). Carlson's
        approximant of :math:`s^{1/p}` must have degree
        :math:`((p+1)^n - 1)/p \le 40` (its roots are found in 50-digit
        arithmetic): 4 steps for p = 2, 3 for p = 3 or 4, 2 for p = 5 to 10.

    Returns
    -------
    ApproximationZpk
        Poles and zeros in the open left half-plane (the refined Oustaloup
        filter adds one root at s = 0; module docstring).

    Raises
    ------
    ValueError
        For an unknown method, q outside (-1, 1) or 0, a bad band (edges not
        > 0, ``w_low >= w_high``, wider than 30 decades; for Carlson a centre
        outside [1e-100, 1e100] rad/s), an order out of range, or a q Carlson
        cannot take.

    See Also
    --------
    approximation_error : its largest phase and gain error against s^q.
    fotools.paper.robustness.realise_loop : the approximation put into a loop.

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
    if method != "carlson" and abs(q) < _Q_MIN:  # Carlson refuses these with its own reason
        raise ValueError(f"q must have |q| >= {_Q_MIN:g} (s^q is 1 to double precision "
                         f"there), got {_v.show(q)}")
    lo, hi = _band(band)
    order = _v.integer(order, "order", minimum=1, maximum=_MAX_ORDER[method])
    wc = math.sqrt(lo) * math.sqrt(hi)  # not sqrt(lo * hi): that underflows below 1e-154
    if method == "carlson":
        frac = _carlson_fraction(q_in)
        _carlson_checks(frac, order, wc, band)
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
        z, p, k = _scaled_roots(*_cfe(q, order), wc, q)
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
        accuracy in floating point). The cascade too when the band is so far
        from 1 rad/s that the expanded coefficients would leave floating point
        (degree times the largest :math:`|\log_{10}|` of a root above 250).

    Raises
    ------
    ValueError
        As :func:`approximation_zpk`; also if the returned system's response
        departs from the factored form by more than 1e-3 (relative) somewhere
        on the band, which happens for bands of more than about 12 decades
        (refined Oustaloup at high q) to 20 decades (the others), or with an
        edge beyond about 1e14 rad/s.

    See Also
    --------
    approximation_zpk : its zeros, poles and gain.
    approximation_error : its largest error against s^q on a band.
    fotools.paper.robustness.verdict_robustness : the book's verdicts re-run on each method.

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
    roots = np.abs(np.concatenate([h.zeros, h.poles]))
    roots = roots[roots > 0]
    if roots.size and not 1e-150 <= roots.min() <= roots.max() <= 1e150:
        far = float(roots.max() if roots.max() > 1e150 else roots.min())
        raise ValueError(f"band = {band!r} puts a root of the approximant at {_v.show(far)} "
                         "rad/s: a system's sections hold |root|^2, which leaves floating "
                         "point outside [1e-150, 1e150] rad/s; use approximation_zpk (factored) "
                         "or a band nearer 1 rad/s")
    span = h.degree * float(np.max(np.abs(np.log10(roots)), initial=0.0))
    if h.degree <= _TF_MAX_DEGREE and span <= _TF_MAX_LOG10:
        num = h.gain * np.real(np.poly(h.zeros)) if h.zeros.size else np.array([h.gain])
        den = np.real(np.poly(h.poles)) if h.poles.size else np.array([1.0])
        sys = ct.tf(num, den)
    else:
        sys = zpk_ss(h.zeros, h.poles, h.gain)
    # the system is evaluated by python-control, not from the factors: check it on the band
    w = np.geomspace(*_band(band), 41)
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        got = np.asarray(sys(1j * w), dtype=complex).reshape(-1)
    dev = np.abs(got / h.response(w) - 1.0)
    if not np.all(np.isfinite(dev)) or np.max(dev) > _SYSTEM_RTOL:
        worst = float(np.max(np.where(np.isfinite(dev), dev, np.inf)))
        raise ValueError(f"band = {band!r}: the {type(sys).__name__} of this approximant "
                         f"(degree {h.degree}) departs from its factored form by "
                         f"{_v.show(worst)} (relative) on the band, above {_SYSTEM_RTOL:g}: "
                         "a band this wide or this far from 1 rad/s is beyond floating point "
                         "for an expanded system; use approximation_zpk (factored) or a "
                         "narrower band")
    return sys


def approximation_error(q, approximation, *, band, points=801) -> ApproximationError:
    r"""Largest phase and gain error of an approximation against :math:`(j\omega)^q`.

    Parameters
    ----------
    q : float
        The order it approximates.
    approximation : ApproximationZpk, control.TransferFunction or control.StateSpace
        A continuous-time SISO system.
    band : tuple of float
        ``(w_low, w_high)`` in rad/s, at most 30 decades wide.
    points : int, optional
        Log-spaced frequencies, >= 2.

    Returns
    -------
    ApproximationError

    Raises
    ------
    TypeError
        If ``approximation`` is of another type.
    ValueError
        If ``approximation`` is a discrete-time or MIMO system, or ``q``, ``band``
        or ``points`` is out of range.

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
        if not approximation.isctime():
            raise ValueError("approximation must be a continuous-time system (H(s) is "
                             f"compared with s^q), got a discrete-time one with "
                             f"dt={approximation.dt!r}")
        if not approximation.issiso():
            raise ValueError(f"approximation must be SISO, got {approximation.noutputs} "
                             f"output(s) and {approximation.ninputs} input(s)")
        H = np.asarray(approximation(1j * w)).reshape(-1)
    else:
        raise TypeError(
            "approximation must be an ApproximationZpk, TransferFunction or StateSpace, got "
            f"{type(approximation).__name__}"
        )
    ratio = H / np.exp(q * np.log(1j * w))
    gain_db, phase_deg = ratio_error(ratio)
    return ApproximationError(gain_db=gain_db, phase_deg=phase_deg)


# -- private helpers ---------------------------------------------------------


#: The smallest |q| approximated: below it s^q is 1 to double precision on any band, and
#: Matsuda's and the CFE's interpolation matrices are singular.
_Q_MIN = 1e-30


def _band(band):
    try:
        if isinstance(band, str | bytes | ct.LTI) or len(band) != 2:
            raise TypeError("not a pair")
        lo, hi = band
    except (TypeError, ValueError) as err:
        raise ValueError(f"band must be a pair (w_low, w_high) in rad/s, got {band!r}") from err
    lo = _v.positive(lo, "band[0]")
    hi = _v.positive(hi, "band[1]")
    if lo >= hi:
        raise ValueError(f"band must have w_low < w_high, got {band!r}")
    return _v.decade_span(lo, hi, "band")


def _clean(r):
    r = np.asarray(r, dtype=complex)
    return np.where(np.abs(r.imag) < 1e-10 * np.maximum(1.0, np.abs(r)), r.real + 0j, r)


def _refined_oustaloup(q, lo, hi, N, b=10.0, d=9.0):
    # The published formula is written for a band centred at 1 rad/s (its constant
    # term d q carries no frequency); build it in s/wc and scale back, s^q = wc^q (s/wc)^q.
    wc = math.sqrt(lo) * math.sqrt(hi)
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
    """Thiele continued fraction through s_k^q at 2N+1 geometric points, in s/wc.

    The inverse differences cancel about 2N (1 + log10(1/decades)) digits, so they
    and the convergent's coefficients are computed in multiple precision, at two
    working precisions that must agree to double precision; the roots of the
    rounded coefficients are then accurate to about 1e-13 (their true values are
    real and negative).
    """
    decades = math.log10(hi / lo)
    dps = 30 + math.ceil(2 * N * (1.0 + max(0.0, math.log10(1.0 / decades))))
    while True:
        num, den = _thiele(q, hi / lo, N, dps)
        num2, den2 = _thiele(q, hi / lo, N, dps + 20)
        agree = (np.allclose(num, num2, rtol=1e-15, atol=0.0)
                 and np.allclose(den, den2, rtol=1e-15, atol=0.0))
        if agree or dps >= _MATSUDA_MAX_DPS:
            break
        dps = min(2 * dps, _MATSUDA_MAX_DPS)
    wc = math.sqrt(lo) * math.sqrt(hi)
    z, p, k = _scaled_roots(num2, den2, wc, q)
    if not agree or not (np.all(z.real < 0) and np.all(p.real < 0)) or z.size != N \
            or p.size != N:
        raise ValueError(f"matsuda: order {N} on a band of {decades:.3g} decades "
                         f"({_v.show(lo)} to {_v.show(hi)} rad/s) cannot be computed with "
                         f"all its {N} zeros and poles in the left half-plane; the largest "
                         f"order this band supports is {_matsuda_max_order(q, lo, hi, N)}")
    return z, p, k


_MATSUDA_MAX_DPS = 1200


def _matsuda_max_order(q, lo, hi, N):
    for n in range(N - 1, 0, -1):
        try:
            _matsuda(q, lo, hi, n)
        except ValueError:
            continue
        return n
    return 0


@functools.lru_cache(maxsize=512)
def _thiele(q, ratio, N, dps):
    """Coefficients (highest power first, floats) of Matsuda's interpolant of x^q at the
    2N+1 points ratio^(k/2N - 1/2), k = 0..2N, computed with ``dps`` digits."""
    with mpmath.workdps(dps):
        qm = mpmath.mpf(q)
        r = mpmath.mpf(ratio) ** (mpmath.mpf(1) / (2 * N))
        x = [r ** (i - N) for i in range(2 * N + 1)]
        v = [xi**qm for xi in x]
        a = []
        for i in range(len(x)):  # Thiele's inverse differences, in place
            a.append(v[i])
            for j in range(i + 1, len(x)):
                v[j] = (x[j] - x[i]) / (v[j] - v[i])
        # convergents P/Q of a0 + (s - x0)/(a1 + (s - x1)/(a2 + ...)), ascending powers
        P_prev, P = [mpmath.mpf(1)], [a[0]]
        Q_prev, Q = [mpmath.mpf(0)], [mpmath.mpf(1)]
        for i in range(1, len(x)):
            P_prev, P = P, _mp_next(P, P_prev, a[i], x[i - 1])
            Q_prev, Q = Q, _mp_next(Q, Q_prev, a[i], x[i - 1])
        return (tuple(float(c) for c in reversed(P)), tuple(float(c) for c in reversed(Q)))


def _mp_next(cur, prev, a, x):
    """a cur + (s - x) prev, polynomials in ascending powers."""
    out = [a * c for c in cur] + [mpmath.mpf(0)] * max(0, len(prev) + 1 - len(cur))
    for k, c in enumerate(prev):
        out[k] -= x * c
        out[k + 1] += c
    return out


@functools.lru_cache(maxsize=256)
def _cfe(q, n):
    """Pade [n/n] of (1 + x)^q at x = 0 (40-digit arithmetic), with x = s' - 1: the
    coefficients in s' = s/wc, highest power first (cached: they depend on q and n only)."""
    with mpmath.workdps(40):
        qm = mpmath.mpf(q)
        taylor = [mpmath.binomial(qm, j) for j in range(2 * n + 1)]
        p_asc, r_asc = mpmath.pade(taylor, n, n)
        shift = np.poly1d([1.0, -1.0])  # x = s' - 1
        p = np.poly1d([float(c) for c in reversed(p_asc)])(shift)
        r = np.poly1d([float(c) for c in reversed(r_asc)])(shift)
    return tuple(p.coeffs), tuple(r.coeffs)


def _carlson_fraction(q) -> Fraction:
    """q as Carlson's routes read it: the nearest m/p with p <= 10 (the one rule of
    :func:`fotools.approximations.order_fraction`); a Fraction with a larger p is refused,
    since the approximant's degree grows with p."""
    frac = order_fraction(q)
    if frac.denominator > 10:
        raise ValueError(f"q must be m/p with p <= 10 for Carlson's approximant here, got "
                         f"q={q!r}; fotools.carlson takes larger p (at a large order)")
    return frac


def _carlson_checks(frac, order, wc, band):
    """Refuse, naming ``order`` and ``band``, what carlson_zpk would refuse by its own names."""
    p = frac.denominator
    degree = ((p + 1) ** order - 1) // p
    if degree > _CARLSON_MAX_DEGREE:
        largest = max(n for n in range(1, order) if ((p + 1) ** n - 1) // p
                      <= _CARLSON_MAX_DEGREE)
        raise ValueError(f"order = {order} gives Carlson's approximant of s^(1/{p}) degree "
                         f"{degree}, above {_CARLSON_MAX_DEGREE} (its roots are found in "
                         f"50-digit arithmetic); the largest order for q = {frac} is {largest}")
    if not _CARLSON_MIN_CENTRE <= wc <= 1.0 / _CARLSON_MIN_CENTRE:
        raise ValueError(f"band must have its centre sqrt(w_low w_high) in "
                         f"[{_CARLSON_MIN_CENTRE:g}, {1.0 / _CARLSON_MIN_CENTRE:g}] rad/s for "
                         f"carlson, so that the scaled roots stay within floating point, got "
                         f"{_v.show(wc)} rad/s from band = {band!r}")


_CARLSON_MAX_DEGREE = 40  # as fotools.realise (the 1/p approximant's degree)
_CARLSON_MIN_CENTRE = 1e-100


def _scaled_roots(num, den, wc, q):
    """Zeros, poles, gain of num(s/wc)/den(s/wc) * wc^q."""
    num = np.trim_zeros(np.asarray(num, dtype=float), "f")
    den = np.trim_zeros(np.asarray(den, dtype=float), "f")
    z = np.roots(num) * wc
    p = np.roots(den) * wc
    gain = num[0] / den[0] * wc ** (q - z.size + p.size)
    return z, p, gain


def approximant(method, *, order, decades=2.0):
    r"""The approximation of :math:`s^q` that :meth:`fotools.Loop.approximated` applies.

    Parameters
    ----------
    method : str
        One of :data:`APPROXIMATION_METHODS`.
    order : int
        The method's order (:func:`approximation_zpk`).
    decades : float, optional
        Half-width of each approximant's band, in decades, around the point where it
        is centred.

    Returns
    -------
    callable
        ``approximant(q, centre) -> (zeros, poles, gain)``. Carlson reads q as the
        nearest fraction m/p with p <= 10 (0.66 as 2/3, -0.99 as -1), and an integer
        order exactly; the other methods take q as it is.

    Examples
    --------
    >>> z, p, k = approximant("oustaloup", order=2)(0.5, 1.0)
    >>> len(z), len(p), round(float(abs(k * np.prod(1j - z) / np.prod(1j - p))), 6)  # |H(j)| = 1
    (5, 5, 1.0)
    """
    if not isinstance(method, str) or method not in APPROXIMATION_METHODS:
        raise ValueError(f"method must be one of {APPROXIMATION_METHODS}, got {method!r}")
    width = 10.0 ** _v.positive(decades, "decades")

    def approximate_power(q, centre):
        c = _v.positive(centre, "centre")
        if method == "carlson":
            frac = Fraction(q).limit_denominator(10)
            if frac.denominator == 1:  # an integer order is exact
                n = abs(frac.numerator)
                zeros = np.zeros(n if frac > 0 else 0, complex)
                poles = np.zeros(n if frac < 0 else 0, complex)
                return zeros, poles, 1.0
            q = frac
        h = approximation_zpk(q, method=method, band=(c / width, c * width), order=order)
        return np.asarray(h.zeros), np.asarray(h.poles), float(h.gain)

    return approximate_power

