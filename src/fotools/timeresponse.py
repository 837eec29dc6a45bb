r"""Exact closed-loop step responses of fractional-order loops, by two independent methods.

The loop is a :class:`~fotools.Loop`, for example

.. math:: L(s) = R(s) \prod_k K_k (s + a_k)^{q_k} e^{-s\tau}

under unity feedback with gain :math:`K`. Its unit-step response is the inverse
Laplace transform of :math:`Y(s) = K L/(s(1 + K L))`; no factor is replaced by
a rational approximation.

**Method 1, numerical inverse Laplace ("talbot").** Fixed Talbot contour
(Abate and Valko 2004), :math:`s(\theta) = \sigma + \lambda\theta(\cot\theta + i)`,
with :math:`\lambda = 2M/(5t)`, in double precision, run at two node counts
:math:`M`; their difference is the error estimate.

* Without delay :math:`Y(s)` is inverted directly. The contour must enclose
  every singularity: the branch cuts :math:`(-\infty, -a_k]` always lie inside
  it, and the zeros of :math:`1 + KL` are *checked*: the argument principle on
  the contour (winding of :math:`1 + KL` plus the poles of :math:`R` outside
  it) counts the closed-loop poles it would miss. If there is one (an unstable
  or very lightly damped loop), the method refuses (``method="talbot"``
  raises, ``method="auto"`` falls back to method 2).
* With a delay the Talbot contour cannot be used on :math:`Y(s)` (the factor
  :math:`e^{-s\tau}` grows along the contour's tails). The delay is expanded
  instead, :math:`KLe^{-s\tau}/(1 + KLe^{-s\tau}) = \sum_{n\ge1} (-1)^{n+1}
  (KL_0)^n e^{-ns\tau}`, which is a finite sum for :math:`t < N\tau`: each term
  is the shifted step response of :math:`(KL_0)^n`, a transform without delay
  whose singularities (poles of :math:`R`, branch points) are known, so its
  contour is checked a priori. The jumps and kinks at :math:`t = n\tau` are
  carried exactly (each term starts at its own :math:`t - n\tau = 0^+`). The
  terms alternate and can cancel at long horizons; the estimated error adds
  that cancellation (:math:`10^{-13}\sum_n |f_n|`), and ``auto`` falls back to
  method 2 at the points where it exceeds the tolerance.
* A point past 200 delays takes instead the small-delay expansion
  :math:`y_\tau = y_0 - \tau c_1 + \tau^2 c_2/2`: the delay-free response and
  its corrections, the inverse transforms of :math:`\partial^k_\tau Y` at
  :math:`\tau = 0` (:math:`-G/(1 + G)^2` and :math:`sG(1 - G)/(1 + G)^3`, with
  :math:`G = KL_0`), each inverted without delay. Its estimated error is twice
  the next term. Where that exceeds 1e-8, the series is used again, for at most
  50,000 (point, term) pairs in all, earliest times first. So a delay far below
  the time step (1e-12 s, say) is taken in closed form.

**Method 2, product integration ("product-integration").** A Volterra
equation in the time domain: :math:`y = D\,u + g * u` with
:math:`u(t) = e(t - \tau)`, :math:`e = 1 - y`, :math:`D = K L(\infty)` and
:math:`g` the impulse response of :math:`KL_0 - D`. The error is taken
piecewise linear between samples (left and right limits carried at the
jumps), and the convolution is integrated *exactly* against it, with weights
from the open-loop step and ramp responses of :math:`KL_0 - D` (computed by
Talbot on the open loop, whose singularities are all known). The delay is a
shift by exactly :math:`\tau/\Delta t` samples. With the jumps of the
delayed error known (:math:`(-D)^j` at :math:`t = j\tau`), the scheme is one
lower-triangular Toeplitz system. It is solved online in
:math:`O(N \log^2 N)` operations: the first half of a block is solved, its
effect on the second half is added by one FFT convolution, and blocks of 128
steps are solved directly (Hairer, Lubich and Schlichte). Each value still
comes from earlier values only, as in forward substitution. A grid may have
at most 65,536 steps up to :math:`t_{max}`. The delay must be a whole number
of steps, so this method refuses a delay shorter than :math:`t_{max}/65536`
(a ``ValueError`` that names the delay). The method is second order in
:math:`\Delta t` where the response is smooth (first order in a small
neighbourhood of the points :math:`t = n\tau` where it has a fractional power
singularity); it is run at :math:`\Delta t` and :math:`\Delta t/2`, and the
difference is its error estimate. It works for unstable loops too (the
response grows).

The two methods share no step beyond the evaluation of :math:`L(s)`: one
inverts the closed loop, the other solves the feedback equation in time.

References
----------
J. Abate, P. P. Valko, "Multi-precision Laplace transform inversion",
Int. J. Numer. Meth. Eng. 60, 2004, 979-993 (fixed Talbot).
A. Talbot, "The accurate numerical inversion of Laplace transforms",
IMA J. Appl. Math. 23, 1979, 97-120.
C. Lubich, "Discretized fractional calculus", SIAM J. Math. Anal. 17(3),
1986, 704-719 (product integration / convolution quadrature for
fractional kernels).
E. Hairer, C. Lubich, M. Schlichte, "Fast numerical solution of nonlinear
Volterra convolution equations", SIAM J. Sci. Stat. Comput. 6(3), 1985,
532-541 (the online FFT splitting).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import control as ct
import numpy as np
from scipy.ndimage import maximum_filter1d

from . import _validate as _v
from ._angles import wrap
from .loops import FractionalFactor, Loop, as_loop

__all__ = ["FractionalStep", "fractional_step", "rhp_zero_count", "loop_at"]

#: Talbot node counts: the result uses the larger, the difference is the error estimate.
_M_PAIR = (24, 32)
_ROUNDOFF = 4e-15
_METHODS = ("auto", "talbot", "product-integration")


class FractionalStep(NamedTuple):
    """Closed-loop unit-step response of an exact fractional loop."""

    t: np.ndarray
    y: np.ndarray
    error: np.ndarray
    method: str
    methods: np.ndarray
    error_max: float


FractionalStep.t.__doc__ = "Times in s (numpy.ndarray), as given."
FractionalStep.y.__doc__ = "Output (right limits at jumps) (numpy.ndarray)."
FractionalStep.error.__doc__ = "Estimated absolute error per point (numpy.ndarray)."
FractionalStep.method.__doc__ = (
    'Method that produced the result: "talbot", "product-integration", or '
    '"talbot+product-integration" when auto mode mixed them (str).'
)
FractionalStep.methods.__doc__ = "Method used at each point (numpy.ndarray of str)."
FractionalStep.error_max.__doc__ = "Largest estimated error (float)."


def fractional_step(loop: Loop | FractionalFactor | ct.TransferFunction, *, K=1.0, t,
                    method="auto", tol=1e-6, dt=None) -> FractionalStep:
    r"""Unit-step response of :math:`KL/(1 + KL)` for an exact fractional loop.

    Parameters
    ----------
    loop : Loop, FractionalFactor or control.TransferFunction
        Open loop (anything :func:`~fotools.as_loop` takes: a :class:`~fotools.Loop`, a
        factor, a rational system, a plant with dead time); fractional factors and the
        delay are kept exact. Its offset factors must have orders in (-1, 1). It must be
        proper: relative degree :math:`\deg D - \deg N - \sum_k q_k \ge 0`.
    K : float, optional
        Loop gain, not 0.
    t : array_like
        Times in s, >= 0, 1-D, increasing, at most 1e6 s; at most 50,000 points.
    method : {"auto", "talbot", "product-integration"}, optional
        ``"talbot"``: numerical inverse Laplace transform (raises where its
        contour or its error control fails). ``"product-integration"``: the
        time-domain solver. ``"auto"`` (default): Talbot, and product
        integration at the points where Talbot is refused or its estimated
        error exceeds ``tol``.
    tol : float, optional
        Error above which ``auto`` falls back, > 0.
    dt : float, optional
        Step of the product-integration solver (the finer run uses
        ``dt/2``). Default: about ``t_max/4000``, adjusted so that the delay is
        a whole number of steps. At most 65,536 steps up to ``t_max``.

    Returns
    -------
    FractionalStep
        ``t``, ``y``, ``error`` (estimated, per point), ``method``,
        ``methods`` (per point) and ``error_max``.

    Raises
    ------
    ValueError
        For a bad ``t``, ``K``, ``tol``, ``dt`` or ``method``, an improper loop,
        or an ill-posed one (:math:`1 + KL(\infty) = 0`); with
        ``method="talbot"``, when the contour would miss closed-loop poles, or when
        ``t`` needs more than 50,000 (point, term) pairs of the delay series; with
        ``method="product-integration"``, when ``dt`` or the delay needs more
        than 65,536 steps.

    See Also
    --------
    fotools.bodeideal.ideal_step : the closed form for Bode's ideal loop.
    fotools.simulate.closed_loop_step : the step of a rational loop with exact delay.
    rhp_zero_count : the stability count it checks first.

    Notes
    -----
    The two methods are described in the module docstring. On the book's
    loops (both case studies, with and without the exact shapers) they agree
    within 1e-4 at the default step, and within the sum of their error
    estimates; Talbot agrees with mpmath's 30-digit inversions to 1e-6 away
    from the jumps (``tests/test_timeresponse.py``). Talbot's estimate is
    typically 1e-10 to 1e-8; product integration's 1e-7 to 1e-4, largest just
    after :math:`t = n\tau`, where the response has a fractional power singularity.

    A delay far below the time step, such as 1e-12 s, is treated in closed form:
    Talbot's method takes the delay-free response plus its first- and
    second-order corrections in the delay (module docstring), with an error
    estimate. Product integration refuses such a delay by name (``ValueError``),
    because its step must divide the delay.

    Examples
    --------
    Bode's ideal loop :math:`1/s^{1.5}`: the step response is
    :math:`1 - E_{1.5}(-t^{1.5})` (peak 1.3002 at t = 2.9534).

    >>> import numpy as np
    >>> from fotools import FractionalFactor, Loop
    >>> L = Loop(factors=(FractionalFactor(-1.5),))
    >>> res = fractional_step(L, t=[1.0, 2.9534])
    >>> res.method, [round(float(v), 4) for v in res.y]
    ('talbot', [0.6034, 1.3002])
    >>> bool(res.error_max < 1e-8)
    True
    """
    loop = _as_loop(loop)
    K = _v.nonzero(K, "K")
    tol = _v.positive(tol, "tol")
    dt = None if dt is None else _v.positive(dt, "dt")  # checked even if Talbot needs none
    if not isinstance(method, str) or method not in _METHODS:
        raise ValueError(f"method must be one of {_METHODS}, got {method!r}")
    t = _times(t)
    D = K * loop.high_frequency_gain()
    if np.isclose(1.0 + D, 0.0):
        raise ValueError(f"loop is ill-posed: 1 + K*L(inf) = 0 for K*L(inf) = {D}")
    n = t.size
    y = np.full(n, np.nan)
    err = np.full(n, np.inf)
    used = np.full(n, "", dtype=object)
    if method in ("auto", "talbot"):
        try:
            y_a, err_a = _inverse_laplace(loop, K, D, t, strict=method == "talbot")
        except _Refused as why:
            if method == "talbot":
                raise ValueError(f"Talbot inversion refused at K = {_v.show(K)}: {why}") from None
        else:
            ok = err_a <= tol if method == "auto" else np.ones(n, bool)
            y[ok], err[ok], used[ok] = y_a[ok], err_a[ok], "talbot"
    todo = used == ""
    if np.any(todo):
        y_b, err_b = _product_integration(loop, K, D, t, dt)
        y[todo], err[todo], used[todo] = y_b[todo], err_b[todo], "product-integration"
    if not np.all(np.isfinite(y)):
        raise ValueError(
            f"no finite response at K = {_v.show(K)} up to t = {_v.show(float(t[-1]))} s: the "
            "gain or the horizon is beyond what either method resolves (at most "
            f"{_T_MAX_S:g} s)")
    kinds = sorted(set(used.tolist()), key=["talbot", "product-integration"].index)
    return FractionalStep(t, y, err, "+".join(kinds), used.astype(str), float(np.max(err)))


def loop_at(loop: Loop | FractionalFactor | ct.TransferFunction, s) -> np.ndarray:
    r"""Evaluate an exact loop at complex points ``s`` (principal branch of each factor).

    Parameters
    ----------
    loop : Loop, FractionalFactor or control.TransferFunction
        As in :func:`fractional_step`.
    s : array_like of complex

    Returns
    -------
    numpy.ndarray
        :math:`L(s)`, same shape as ``s``; the factors :math:`(s + a)^q` have
        their cut on :math:`(-\infty, -a]`. At a pole or a branch point of
        :math:`L` the value is not finite (NaN).

    See Also
    --------
    fractional_step : the step response inverted from these values.
    rhp_zero_count : the right-half-plane zeros of 1 + K L(s).

    Examples
    --------
    >>> import numpy as np
    >>> from fotools import FractionalFactor, Loop
    >>> L = Loop(factors=(FractionalFactor(0.5),))
    >>> complex(np.round(loop_at(L, -4 + 0j), 12))    # principal branch: (-4)^0.5 = 2j
    2j
    """
    loop = _as_loop(loop)
    s = _v.complex_points(s, "s")
    if not np.all(np.isfinite(s)):
        raise ValueError(f"s must be finite complex numbers, got {s!r}")
    return _eval(loop, s, with_delay=True)


def rhp_zero_count(loop: Loop | FractionalFactor | ct.TransferFunction, *, K=1.0) -> int:
    r"""Number of zeros of :math:`1 + KL(s)` with :math:`\operatorname{Re}s > 0`.

    The argument principle on the boundary of the right half-plane, evaluated
    on the exact response (fractional factors on their principal branch,
    delay exact): up the imaginary axis, around the origin on a small
    half-circle to its right (integrators and :math:`s^q` factors), and back
    on a large half-circle where :math:`1 + KL` has settled (near 1 for a
    strictly proper loop or a delay loop, near :math:`1 + KL(\infty)` for a
    biproper loop without delay). Then
    :math:`Z = P - W`, with :math:`P` the right-half-plane poles of the rational
    part and :math:`W` the counter-clockwise winding of :math:`1 + KL`. The loop
    is stable when ``rhp_zero_count(loop, K=K) == 0`` (and no zero lies on the
    axis). The branch cuts :math:`(-\infty, -a]` lie in the closed left
    half-plane, so :math:`1 + KL` is analytic inside the contour.

    Parameters
    ----------
    loop : Loop, FractionalFactor or control.TransferFunction
        As in :func:`fractional_step`.
    K : float, optional
        Loop gain, not 0.

    Returns
    -------
    int

    Raises
    ------
    ValueError
        If the rational part has poles on the imaginary axis other than
        :math:`s = 0`, if the loop is improper, if :math:`|KL|` does not
        fall below 1 at high frequency (a neutral delay loop with
        :math:`|KL(\infty)| \ge 1`), or if :math:`1 + KL(\infty) = 0`
        without a delay (an improper closed loop).

    See Also
    --------
    loop_at : the loop at complex points.
    fotools.matignon.loop_stable : the stability verdict from these counts.

    Examples
    --------
    >>> import control as ct
    >>> L = Loop(ct.tf([1], [1, 0]), delay=1.0)            # e^{-s}/s: stable for K < pi/2
    >>> rhp_zero_count(L, K=1.5), rhp_zero_count(L, K=1.6)
    (0, 2)

    A biproper loop: :math:`1 + (s - 2)/(s + 1) = (2s - 1)/(s + 1)` has its zero at 0.5.

    >>> rhp_zero_count(ct.tf([1, -2], [1, 1]))
    1
    """
    loop = _as_loop(loop)
    K = _v.nonzero(K, "K")
    D = K * loop.high_frequency_gain()
    poles = np.asarray(loop.poles(), dtype=complex)
    on_axis = poles[(np.abs(poles.real) < 1e-12 * max(1, np.abs(poles).max(initial=0)))
                    & (np.abs(poles) > 1e-12)]
    if on_axis.size:
        raise ValueError(f"loop has poles on the imaginary axis away from 0: {on_axis}")
    if loop.delay and abs(D) >= 1:
        raise ValueError(f"a delay loop with |K L(inf)| >= 1 is neutral-unstable, got {abs(D)}")
    P = int(np.sum(poles.real > 1e-12))

    def f(s):
        return 1.0 + K * _eval(loop, s, with_delay=True)

    if not loop.delay and np.isclose(1.0 + D, 0.0):
        raise ValueError(f"K = {_v.show(K)} makes 1 + K L(inf) = 0 (K L(inf) = {_v.show(D)}): "
                         "the closed loop K L/(1 + K L) is improper, with a pole at infinity")
    # The large half-circle must lie where 1 + KL has settled: without a delay, at 10x the
    # highest frequency where |KL - K L(inf)| >= 0.9 |1 + K L(inf)| (a biproper loop settles
    # at 1 + K L(inf), not at 1); with a delay (|K L(inf)| < 1), where |KL| >= 0.9.
    wgrid = np.logspace(-8, 9, 3401)
    KL0 = K * _eval(loop, 1j * wgrid, with_delay=False)
    if loop.delay:
        mag = np.abs(KL0)
        thr = max(0.9, 0.5 * (1.0 + abs(D)))  # above |K L(inf)|, below 1
        settled = 1.0
    else:
        mag = np.abs(KL0 - D)
        thr = 0.9 * abs(1.0 + D)
        settled = 1.0 + D
    big = np.nonzero(mag >= thr)[0]
    w_hi = 10.0 * wgrid[big[-1]] if big.size else 1.0
    # |KL| is large near a right-half-plane pole, which the axis does not see: the
    # half-circle passes well outside them (L = -1/(s - 0.8) peaks at 0.64 on the axis)
    w_hi = max(w_hi, 1.0, 10.0 * float(np.max(np.abs(poles[poles.real > 1e-12]), initial=0.0)))
    eps = 1e-6 * min(1.0, w_hi)
    pts = np.logspace(np.log10(eps), np.log10(w_hi), 20001)
    if loop.delay:
        if w_hi * loop.delay / 0.02 > 4e6:
            raise ValueError(f"|KL| stays near 1 up to {w_hi:.3g} rad/s at K = {_v.show(K)}: "
                             "the delay's phase cannot be sampled densely enough to count "
                             "encirclements")
        pts = np.union1d(pts, np.arange(eps, w_hi, 0.02 / loop.delay))
    half_circle = eps * np.exp(1j * np.linspace(-np.pi / 2, np.pi / 2, 2001))
    arc = w_hi * np.exp(1j * np.linspace(np.pi / 2, -np.pi / 2, 4001))
    path = np.concatenate([-1j * pts[::-1], half_circle, 1j * pts, arc])
    vals = f(path)
    if np.any(np.abs(vals[-arc.size:] - settled) >= 0.95 * abs(settled)):
        raise ValueError(f"could not close the contour at K = {_v.show(K)}: 1 + KL has not "
                         f"settled near {_v.show(complex(settled))} on the large half-circle")
    dphi = np.diff(np.unwrap(np.angle(vals)))
    if np.max(np.abs(dphi)) > 1.0:
        raise ValueError(f"the Nyquist contour passes too close to a zero of 1 + KL at "
                         f"K = {_v.show(K)}")
    W = int(round((np.sum(dphi) + wrap(np.angle(vals[0]) - np.angle(vals[-1]))) / (2 * np.pi)))
    return P - W


# -- private helpers ---------------------------------------------------------


class _Refused(Exception):
    """The inverse Laplace transform cannot be trusted here."""


def _as_loop(loop) -> Loop:
    """The loop, checked to be evaluable off the imaginary axis (:meth:`Loop.off_axis`)."""
    return as_loop(loop, "loop").off_axis("loop")


_T_MAX_S = 1e6  # the longest horizon fractional_step accepts


_T_MAX_POINTS = 50_000  # the most time points fractional_step accepts


def _times(t) -> np.ndarray:
    t = np.atleast_1d(_v.real_array(t, "t", what="times in s"))
    if t.ndim != 1 or t.size == 0:
        raise ValueError(f"t must be a non-empty 1-D array of times, got shape {t.shape}")
    if t.size > _T_MAX_POINTS:
        raise ValueError(f"t must hold at most {_T_MAX_POINTS} times (each costs 56 evaluations "
                         f"of the loop), got {t.size}")
    if np.any(~np.isfinite(t)) or np.any(t < 0):
        bad = float(t[~np.isfinite(t) | (t < 0)][0])
        raise ValueError(f"t must be finite and >= 0 s, got {bad!r}")
    if np.any(np.diff(t) <= 0):
        raise ValueError("t must be strictly increasing")
    if t[-1] > _T_MAX_S:
        raise ValueError(f"t must be at most {_T_MAX_S:g} s, got {_v.show(float(t[-1]))}")
    return t


def _eval(loop: Loop, s, *, with_delay) -> np.ndarray:
    return loop(s, with_delay=with_delay)


def _talbot_nodes(M):
    theta = np.arange(M) * np.pi / M
    c = np.ones(M, dtype=complex)
    sig = np.zeros(M)
    th = theta[1:]
    cot = 1.0 / np.tan(th)
    c[1:] = th * cot + 1j * th
    sig[1:] = th + (th * cot - 1.0) * cot
    w = np.ones(M)
    w[0] = 0.5
    return c, sig, w


def _inside(p, lam, shift=0.0, margin=0.15):
    """Is the point p strictly inside (left of) the Talbot contour shift + lam*c(theta)?"""
    z = (p - shift) / lam
    th = abs(z.imag)
    if th >= np.pi * (1 - margin):
        return False
    bound = 1.0 if th < 1e-12 else th / math.tan(th)
    return z.real < bound - margin


def _lambda_for(poles, M, t):
    """Contour scale per time: 2M/(5t), enlarged until every pole is inside."""
    return np.maximum(2.0 * M / (5.0 * t), _pole_scale(tuple(complex(p) for p in poles)))


_POLE_SCALES: dict = {}  # poles -> their scale bound: one bisection per pole and loop


def _pole_scale(poles):
    """The smallest contour scale that puts every pole strictly inside (0 if none needs it)."""
    if poles in _POLE_SCALES:
        return _POLE_SCALES[poles]
    lam = 0.0
    for p in poles:
        lo, hi = 1e-12, 1e12
        if _inside(p, lo):
            continue
        for _ in range(200):  # bisection on log(lambda); insideness is monotone
            mid = math.sqrt(lo * hi)
            if _inside(p, mid):
                hi = mid
            else:
                lo = mid
        lam = max(lam, hi)
    if len(_POLE_SCALES) > 256:
        _POLE_SCALES.clear()
    _POLE_SCALES[poles] = lam
    return lam


def _talbot(F, t, lam, M):
    """f(t) by fixed Talbot with scale lam (per t); returns values and the roundoff bound."""
    c, sig, w = _talbot_nodes(M)
    s = lam[:, None] * c[None, :]
    terms = w * np.exp(t[:, None] * s) * F(s) * (1.0 + 1j * sig)
    scale = lam / M
    val = scale * np.real(terms).sum(axis=1)
    size = scale * np.abs(terms).sum(axis=1)
    return val, size


def _open_loop_poles(loop):
    return loop.poles() + [0.0]


#: The delay series costs one inversion per time point and term (t/tau terms at t). It is
#: used where it is short (at most _SERIES_TERMS terms), and where the small-delay
#: expansion's estimated error exceeds _EXPANSION_TOL, up to _SERIES_MAX_WORK (point,
#: term) pairs in all, earliest times first.
_SERIES_TERMS = 200
_SERIES_MAX_WORK = 50_000
_EXPANSION_TOL = 1e-8


def _inverse_laplace(loop, K, D, t, *, strict=False):
    """Method 1 (see the module docstring): values and estimated errors.

    Points past the series' work limit are left NaN for ``auto`` to fill; ``strict``
    (``method="talbot"``) refuses them instead, naming ``t``, the limit and the work."""
    if not loop.delay:
        return _no_delay(loop, K, D, t)
    tau = loop.delay
    terms = np.floor(t / tau + 1e-12)
    y = np.full(t.size, np.nan)
    err = np.full(t.size, np.inf)
    long = terms > _SERIES_TERMS
    refused = None
    if np.any(long):
        try:
            y[long], err[long] = _small_delay(loop, K, D, t[long], tau)
        except _Refused as why:
            refused = why
    want = ~long | ~(err <= _EXPANSION_TOL)
    work = np.cumsum(np.where(want, terms, 0.0))
    series = want & (work <= _SERIES_MAX_WORK)
    if refused is not None and np.any(long & ~series):
        raise refused
    if strict and np.any(want & ~series):
        first = float(t[want & ~series][0])
        raise _Refused(
            f"t needs {int(work[-1]):,} (point, term) pairs of the delay series (about "
            f"t/delay terms at each time, delay {_v.show(tau)} s), above the limit of "
            f"{_SERIES_MAX_WORK:,}; the times from t = {_v.show(first)} s on do not fit. Give "
            f"fewer times before {_SERIES_TERMS} delays ({_v.show(_SERIES_TERMS * tau)} s), "
            "or use method='auto' or 'product-integration'")
    if np.any(series):
        y[series], err[series] = _delay_series(loop, K, D, t[series], tau)
    return y, err


def _no_delay(loop, K, D, t):
    """Y(s) = G/(s(1 + G)) inverted directly, closed-loop poles outside the contour removed."""
    y = np.zeros(t.size)
    err = np.zeros(t.size)
    pos = t > 0
    tp = t[pos]
    y[~pos] = D / (1.0 + D)
    if tp.size == 0:
        return y, err
    z_out = _closed_loop_zeros_outside(loop, K, tp.max())
    zeros = _locate_zeros(loop, K, tp.max(), z_out) if z_out else np.zeros(0, complex)
    g_of = _g_and_derivative(loop, K)
    res = np.array([-1.0 / (p * g_of(np.array([p]))[1][0]) for p in zeros], dtype=complex)

    def F(s):
        G = K * _eval(loop, s, with_delay=False)
        out = G / (s * (1.0 + G))
        for p, r in zip(zeros, res, strict=True):  # remove the located poles
            out = out - r / (s - p)
        return out

    pole_part = np.zeros(tp.size)
    for p, r in zip(zeros, res, strict=True):
        pole_part += np.real(r * np.exp(p * tp))
    vals, sizes = [], []
    for M in _M_PAIR:
        lam = 2.0 * M / (5.0 * tp)
        v, sz = _talbot(F, tp, lam, M)
        vals.append(v)
        sizes.append(sz)
    y[pos] = vals[1] + pole_part
    err[pos] = np.abs(vals[1] - vals[0]) + _ROUNDOFF * sizes[1]
    return y, err


def _delay_series(loop, K, D, t, tau):
    """The finite alternating series of shifted open-loop terms (module docstring), all
    (point, term) pairs inverted together."""
    y = np.zeros(t.size)
    err = np.zeros(t.size)
    absum = np.zeros(t.size)
    terms = np.floor(t / tau + 1e-12).astype(np.int64)
    point = np.repeat(np.arange(t.size), terms)  # pairs in the order (point, n = 1, 2, ...)
    n = np.arange(point.size) - np.repeat(np.cumsum(terms) - terms, terms) + 1
    tn = t[point] - n * tau
    sign = np.where(n % 2 == 1, 1.0, -1.0)
    at_jump = np.isclose(tn, 0.0, atol=1e-12 * max(1.0, tau))
    if np.any(at_jump):  # right limit f_n(0+) = D^n
        jump = at_jump.nonzero()[0]
        y += np.bincount(point[jump], sign[jump] * float(D) ** n[jump], minlength=t.size)
        absum += np.bincount(point[jump], abs(D) ** n[jump], minlength=t.size)
    live = (tn > 0) & ~at_jump
    point, n, tn, sign = point[live], n[live], tn[live], sign[live]
    if point.size:
        poles = _open_loop_poles(loop)
        vals = []
        # (KL_0)^n can overflow on the contour at long horizons: the value is then not
        # finite, and auto mode takes product integration there
        with np.errstate(over="ignore", invalid="ignore"):
            for M in _M_PAIR:
                lam = _lambda_for(poles, M, tn)
                vals.append(_talbot_of_loop(
                    loop, K, lambda s, G, rows: (G ** n[rows, None] / s,), tn, lam, M)[0])
        (v_lo, _), (v, size) = vals
        y += np.bincount(point, sign * v, minlength=t.size)
        err += np.bincount(point, np.abs(v - v_lo) + _ROUNDOFF * size, minlength=t.size)
        absum += np.bincount(point, np.abs(v), minlength=t.size)
    err += _ROUNDOFF * absum
    return y, err


def _small_delay(loop, K, D, t, tau):
    r"""The small-delay expansion :math:`y_\tau = y_0 - \tau c_1 + \tau^2 c_2/2 + O(\tau^3)`
    at :math:`t \gg \tau`.

    With :math:`G = KL_0` and :math:`X = Ge^{-s\tau}`, :math:`Y = X/(s(1 + X))` has, at
    :math:`\tau = 0`, the derivatives :math:`\partial_\tau Y = -G/(1 + G)^2`,
    :math:`\partial^2_\tau Y = sG(1 - G)/(1 + G)^3` and
    :math:`\partial^3_\tau Y = -s^2 G(G^2 - 4G + 1)/(1 + G)^4`; :math:`c_k` are their
    inverse transforms, without their polynomial parts at infinity (impulses at t = 0).
    The error estimate adds :math:`\tau^3|c_3|/3` (twice the next term) and
    :math:`|D|^{t/\tau}/(1 - |D|)`, the size of the jumps at :math:`n\tau` left out.
    Refused for :math:`|D| \ge 1` (a neutral loop, whose jumps grow) and when the
    delay-free closed loop has poles outside the contour.
    """
    if abs(D) >= 1.0:
        raise _Refused(f"a delay loop with |K L(inf)| = {abs(D):.6g} >= 1 is neutral: its "
                       f"response has growing jumps at multiples of the delay {tau:.6g} s")
    if _closed_loop_zeros_outside(loop, K, t.max()):
        raise _Refused(
            f"the delay {tau:.6g} s takes {t.max() / tau:.3g} terms of the delay series, and its "
            "small-delay expansion needs the delay-free closed loop's poles inside the contour")
    S_inf = 1.0 / (1.0 + D)
    c1_inf = D * S_inf**2
    c2_inf = D * (1.0 - D) * S_inf**3
    c3_inf = D * (D * D - 4.0 * D + 1.0) * S_inf**4

    def parts(s, G, rows):
        S = 1.0 / (1.0 + G)
        return (G * S / s, G * S * S - c1_inf, s * (G * (1.0 - G) * S**3 - c2_inf),
                -s * s * (G * (G * G - 4.0 * G + 1.0) * S**4 - c3_inf))

    lo, hi = (_talbot_of_loop(loop, K, parts, t, 2.0 * M / (5.0 * t), M) for M in _M_PAIR)
    coef = (1.0, -tau, 0.5 * tau**2)
    y = sum(c * v for c, (v, _) in zip(coef, hi[:3], strict=True))
    err = sum(abs(c) * (np.abs(v - v_lo) + _ROUNDOFF * size)
              for c, (v, size), (v_lo, _) in zip(coef, hi[:3], lo[:3], strict=True))
    # the next term, twice: tau^3 c_3/6, or (should c_3 cross zero) the ratio of the last two
    t1, t2, t3 = tau * np.abs(hi[1][0]), 0.5 * tau**2 * np.abs(hi[2][0]), tau**3 / 6.0 * np.abs(
        hi[3][0])
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(t2 > 0, t2 * t2 / t1, 0.0)
    err += 2.0 * np.maximum(t3, ratio) + abs(D) ** np.floor(t / tau) / (1.0 - abs(D))
    return y, err


def _talbot_of_loop(loop, K, parts, t, lam, M):
    """Fixed Talbot of the transforms ``parts(s, G, rows)`` of G = K L_0 (values and
    roundoff sizes), one evaluation of G, in batches (``rows``) of :data:`_CHUNK` times."""
    c, sig, w = _talbot_nodes(M)
    out = None
    for lo in range(0, t.size, _CHUNK):
        part = slice(lo, lo + _CHUNK)
        s = lam[part, None] * c[None, :]
        G = K * _eval(loop, s, with_delay=False)
        kernel = w * np.exp(t[part, None] * s) * (1.0 + 1j * sig)
        scale = lam[part] / M
        values = parts(s, G, part)
        if out is None:
            out = [(np.empty(t.size), np.empty(t.size)) for _ in values]
        for (val, size), F in zip(out, values, strict=True):
            terms = kernel * F
            val[part] = scale * np.real(terms).sum(axis=1)
            size[part] = scale * np.abs(terms).sum(axis=1)
    return out


def _closed_loop_zeros_outside(loop, K, t_max):
    """Number of zeros of 1 + KL outside the Talbot contour of the largest time.

    The inside of the contour grows with lambda = 2M/(5t), so the smallest lambda
    (largest t) is the binding case. Zeros outside = P_out - W (clockwise contour).
    """
    counts = set()
    for M in _M_PAIR:
        lam = 2.0 * M / (5.0 * t_max)
        s = lam * _contour(np.pi * np.tanh(np.linspace(-6.0, 6.0, 20001)))
        g = 1.0 + K * _eval(loop, s, with_delay=False)
        ends = g[[0, -1]]
        g_inf = 1.0 + K * loop.high_frequency_gain()
        if np.any(np.abs(ends - g_inf) > 0.5 * abs(g_inf)):
            raise _Refused("1 + KL has not settled at the ends of the contour")
        dphi = np.diff(np.unwrap(np.angle(g)))
        if np.max(np.abs(dphi)) > 1.0:
            raise _Refused("the contour passes too close to a closed-loop pole")
        W = int(round(np.sum(dphi) / (2 * np.pi)))
        P_out = sum(1 for p in loop.poles() if not _inside(p, lam, margin=0.0))
        counts.add(P_out - W)
    return max(counts)


def _contour(theta):
    theta = theta[np.abs(theta) < np.pi * (1 - 1e-9)]
    th = np.where(theta == 0, 1.0, theta)
    return np.where(theta == 0, 1.0, th / np.tan(th)) + 1j * theta


def _g_and_derivative(loop, K):
    """1 + KL(s) and its derivative K L(s) d ln L/ds (no delay)."""
    def g(s):
        s = np.asarray(s, dtype=complex)
        G = K * _eval(loop, s, with_delay=False)
        return 1.0 + G, G * loop.dlog_ds(s)

    return g


def _locate_zeros(loop, K, t_max, z_out):
    """Zeros of 1 + KL (closed-loop poles) by Newton from a grid; refuse unless all are found."""
    g = _g_and_derivative(loop, K)
    lam = 2.0 * _M_PAIR[0] / (5.0 * t_max)
    im = np.concatenate([[0.0], np.logspace(np.log10(lam * 0.05), 4, 30)])
    mag = np.logspace(-3, 4, 16)
    re = np.concatenate([-mag, mag])
    S = (re[:, None] + 1j * im[None, :]).ravel()
    with np.errstate(all="ignore"):
        active = np.ones(S.size, dtype=bool)
        for _ in range(60):
            val, d = g(S[active])
            step = val / d
            S[active] = np.where(np.isfinite(step), S[active] - step, 0.5 + 0.5j)
            done = np.abs(step) < 1e-13 * np.maximum(1.0, np.abs(S[active]))
            active[np.nonzero(active)[0][done]] = False
            if not active.any():
                break
        val, _ = g(S)
    ok = (np.abs(val) < 1e-10) & (S.imag >= -1e-9)
    found = []
    for p in S[ok]:
        p = complex(p.real, 0.0) if abs(p.imag) < 1e-7 * max(1.0, abs(p)) else p
        if all(abs(p - q) > 1e-6 * max(1.0, abs(p)) for q in found):
            found.append(p)
    zeros = []
    for p in found:
        zeros.append(p)
        if p.imag != 0:
            zeros.append(p.conjugate())
    zeros = np.array(zeros, dtype=complex)
    n_out = sum(1 for p in zeros if not _inside(p, lam, margin=0.0))
    if n_out < z_out:
        raise _Refused(
            f"{z_out} closed-loop pole(s) lie outside the Talbot contour for t = {t_max} s "
            f"and only {n_out} were located"
        )
    return zeros


#: Product integration refuses grids of more steps than this (the finer run has twice as
#: many): its weights cost 32 evaluations of the loop per step of the finer grid.
_PI_MAX_STEPS = 2**16
_LEAF = 128  # block of the Volterra solver solved directly (a dense triangular matrix)
_DIRECT = 512  # blocks up to this size are convolved directly, larger ones by FFT
_CHUNK = 4096  # time points per batch of Talbot nodes (bounds the memory)


def _grid(t_max, delay, dt):
    """Step and delay in steps of the coarse grid; refuses grids of more than
    :data:`_PI_MAX_STEPS` steps (a delay must be a whole number of steps)."""
    if dt is None:
        target = t_max / 4000.0
        m = max(int(round(delay / target)), 1) if delay else 0
        h = delay / m if delay else target
    else:
        dt = _v.positive(dt, "dt")
        m = 0
        h = dt
        if delay:
            ratio = delay / dt
            m = int(round(ratio))
            if m < 1 or abs(ratio - m) > 1e-9 * max(1.0, ratio):
                raise ValueError(f"delay/dt must be a positive integer, got delay/dt = {ratio!r}")
            h = delay / m
    steps = t_max / h
    if steps > _PI_MAX_STEPS:
        if dt is None:  # the delay forced the step
            raise ValueError(
                f"the loop's delay = {_v.show(delay)} s is too short for product integration "
                f"up to t = {_v.show(t_max)} s: the step must divide the delay, which takes "
                f"{_v.show(steps)} steps, above the limit {_PI_MAX_STEPS}; delays from "
                f"t_max/{_PI_MAX_STEPS} = {_v.show(t_max / _PI_MAX_STEPS)} s up are resolved "
                "(method='talbot' takes a shorter delay by its small-delay expansion)")
        raise ValueError(f"dt = {_v.show(dt)} s gives {_v.show(steps)} steps up to "
                         f"t = {_v.show(t_max)} s, above the limit {_PI_MAX_STEPS}; raise dt "
                         "or shorten t")
    return h, m


def _product_integration(loop, K, D, t, dt):
    """Method 2 (see the module docstring): run at dt and dt/2, interpolate to t."""
    t_max = max(float(t.max()), 1e-9)
    h, m = _grid(t_max, loop.delay, dt)
    n = int(math.ceil(t_max / h - 1e-9)) + 1  # coarse steps; the fine grid has 2n
    # step and ramp responses of K L_0 - D on the fine grid; the coarse grid is every other
    s1, s2 = _step_and_ramp(loop, K, D, np.arange(1, 2 * n + 3) * (h / 2))
    S1 = np.concatenate([[0.0], s1])
    S2 = np.concatenate([[0.0], s2])
    coarse = np.arange(n + 1) * h, _pi_solve(*_pi_weights(S1[::2], S2[::2], h), D, m, n)
    fine = (np.arange(2 * n + 1) * (h / 2),
            _pi_solve(*_pi_weights(S1, S2, h / 2), D, 2 * m, 2 * n))
    yc = np.interp(t, *coarse)
    yf = np.interp(t, *fine)
    # the step-halving difference on the coarse grid, widened by a running maximum over
    # +-20 samples (it crosses zero where the error changes sign), plus the difference of
    # the two interpolations at t (the interpolation error)
    tg, y_coarse = coarse
    diff = maximum_filter1d(np.abs(np.interp(tg, *fine) - y_coarse), size=41, mode="nearest")
    return yf, np.interp(t, tg, diff) + np.abs(yf - yc)


def _step_and_ramp(loop, K, D, tk):
    """Step and ramp responses of :math:`KL_0 - D` at the times tk > 0 (fixed Talbot, one
    evaluation of the loop for both), in batches of :data:`_CHUNK` times."""
    M = _M_PAIR[1]
    c, sig, w = _talbot_nodes(M)
    lam = _lambda_for(_open_loop_poles(loop), M, tk)
    step, ramp = np.empty(tk.size), np.empty(tk.size)
    for lo in range(0, tk.size, _CHUNK):
        part = slice(lo, lo + _CHUNK)
        s = lam[part, None] * c[None, :]
        G = K * _eval(loop, s, with_delay=False) - D
        terms = w * np.exp(tk[part, None] * s) * (G / s) * (1.0 + 1j * sig)
        scale = lam[part] / M
        step[part] = scale * np.real(terms).sum(axis=1)
        ramp[part] = scale * np.real(terms / s).sum(axis=1)
    return step, ramp


def _pi_weights(S1, S2, h):
    """Weights of the interval k steps back, B[k] on its right end and A[k] on its left end
    (index 0 unused), from the step (S1) and ramp (S2) responses at the grid points."""
    B = np.zeros(S1.size)
    A = np.zeros(S1.size)
    B[1:] = (S2[1:] - S2[:-1]) / h - S1[:-1]
    A[1:] = S1[1:] - S1[:-1] - B[1:]
    return A, B


def _pi_solve(A, B, D, m, N):
    r"""Right limits y(t_n+), n = 0..N, of the product-integration scheme with delay m steps.

    The error e = 1 - y is piecewise linear; its right and left limits differ only at the
    jumps t = jm\,h, where e(t+) - e(t-) = (-D)^j (all at t = 0 when m = 0, adding up
    to 1/(1 + D)). With these jumps known, the scheme is one lower-triangular Toeplitz
    system for the right limits,

    .. math:: \sum_{i \le n} k_{n-i} e_i = 1 + \sum_{i \le n} b_{n-i} d_i,

    with :math:`k = \delta_0 + z^m C`, :math:`C_0 = D + B_1`, :math:`C_j = A_j + B_{j+1}`,
    :math:`b = z^m \hat B`, :math:`\hat B_j = B_{j+1}` and d the jumps.
    """
    C = np.empty(N + 1)
    C[0] = D + B[1]
    C[1:] = A[1:N + 1] + B[2:N + 2]
    k = np.zeros(N + 1)
    b = np.zeros(N + 1)
    d = np.zeros(N + 1)
    k[0] = 1.0
    k[m:] += C[:N + 1 - m]
    b[m:] = B[1:N + 2 - m]
    with np.errstate(over="ignore", invalid="ignore"):
        if m == 0:
            d[0] = 1.0 / (1.0 + D)
        else:
            jumps = np.arange(0, N + 1, m)
            d[jumps] = (-D) ** np.arange(jumps.size)
        return 1.0 - _toeplitz_volterra(k, b, d)


def _toeplitz_volterra(k, b, d):
    r"""Solve :math:`\sum_{i \le n} k_{n-i} e_i = 1 + \sum_{i \le n} b_{n-i} d_i` for e.

    Online (Hairer-Lubich-Schlichte) splitting: the first half of a block is solved, its
    contribution to the second half is added by one FFT convolution, then the second half
    is solved; blocks of :data:`_LEAF` points are solved directly. Each value is computed
    from earlier values only, as in forward substitution, in O(N log^2 N) operations.
    """
    n = k.size
    size = _LEAF
    while size < n:
        size *= 2
    leaf = min(_LEAF, size)
    kp, bp, dp = (np.concatenate([x, np.zeros(size - n)]) for x in (k, b, d))
    # the leaf's matrices: the inverse of the triangular Toeplitz matrix of k is the
    # Toeplitz matrix of the reciprocal power series of k (forward recursion, once)
    inv = np.zeros(leaf)
    inv[0] = 1.0 / kp[0]
    for j in range(1, leaf):
        inv[j] = -(kp[1:j + 1] @ inv[j - 1::-1]) / kp[0]
    lag = np.subtract.outer(np.arange(leaf), np.arange(leaf))
    lower = lag >= 0
    k_inv = np.where(lower, inv[np.maximum(lag, 0)], 0.0)
    b_leaf = np.where(lower, bp[:leaf][np.maximum(lag, 0)], 0.0)
    spectra = {}
    e = np.zeros(size)
    acc = np.zeros(size)  # sum_{i < block start} (k_{n-i} e_i - b_{n-i} d_i)

    def solve(lo, width):
        if width <= leaf:
            sl = slice(lo, lo + width)
            e[sl] = k_inv @ (1.0 - acc[sl] + b_leaf @ dp[sl])
            return
        half = width // 2
        solve(lo, half)
        first = slice(lo, lo + half)
        if width <= _DIRECT:
            add = (np.convolve(e[first], kp[:width])[half:width]
                   - np.convolve(dp[first], bp[:width])[half:width])
        else:
            if width not in spectra:
                spectra[width] = (np.fft.rfft(kp[:width]), np.fft.rfft(bp[:width]))
            kf, bf = spectra[width]
            add = np.fft.irfft(np.fft.rfft(e[first], width) * kf
                               - np.fft.rfft(dp[first], width) * bf, width)[half:]
        acc[lo + half:lo + width] += add
        solve(lo + half, half)

    solve(0, size)
    return e[:n]
