r"""Exact closed-loop step responses of fractional-order loops, by two independent methods.

The loop is an :class:`~fotools.fractional.ExactLoop`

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

**Method 2, product integration ("product-integration").** A Volterra
equation in the time domain: :math:`y = D\,u + g * u` with
:math:`u(t) = e(t - \tau)`, :math:`e = 1 - y`, :math:`D = K L(\infty)` and
:math:`g` the impulse response of :math:`KL_0 - D`. The error is taken
piecewise linear between samples (left and right limits carried at the
jumps), and the convolution is integrated *exactly* against it, with weights
from the open-loop step and ramp responses of :math:`KL_0 - D` (computed by
Talbot on the open loop, whose singularities are all known). The delay is a
shift by exactly :math:`\tau/\Delta t` samples. The method is second order in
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
"""

from __future__ import annotations

import math
from typing import NamedTuple

import control as ct
import numpy as np
from scipy.ndimage import maximum_filter1d

from . import _validate as _v
from ._angles import wrap
from ._laplace import LaplaceParts, high_frequency_gain, parts_of
from .fractional import ExactLoop, FractionalFactor
from .loops import Loop, as_loop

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
        Open loop: an :class:`~fotools.fractional.ExactLoop` or an
        :class:`~fotools.loops.OffsetShapedLoop`, :class:`~fotools.loops.ZpkShapedLoop`,
        :class:`~fotools.loops.OffsetStagesLoop` or :class:`~fotools.loops.FopidLoop`
        on one (any loop with ``laplace_parts()``); fractional factors and the delay
        are kept exact. It must be
        proper: relative degree :math:`\deg D - \deg N - \sum_k q_k \ge 0`.
    K : float, optional
        Loop gain, not 0.
    t : array_like
        Times in s, >= 0, 1-D, increasing, at most 1e6 s.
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
        a whole number of steps.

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
        ``method="talbot"``, when the contour would miss closed-loop poles.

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

    Examples
    --------
    Bode's ideal loop :math:`1/s^{1.5}`: the step response is
    :math:`1 - E_{1.5}(-t^{1.5})` (peak 1.3002 at t = 2.9534).

    >>> import numpy as np
    >>> from fotools import FractionalFactor, ExactLoop
    >>> L = ExactLoop(factors=(FractionalFactor(-1.5),))
    >>> res = fractional_step(L, t=[1.0, 2.9534])
    >>> res.method, [round(float(v), 4) for v in res.y]
    ('talbot', [0.6034, 1.3002])
    >>> bool(res.error_max < 1e-8)
    True
    """
    loop = _as_loop(loop)
    K = _v.nonzero(K, "K")
    tol = _v.positive(tol, "tol")
    if not isinstance(method, str) or method not in _METHODS:
        raise ValueError(f"method must be one of {_METHODS}, got {method!r}")
    t = _times(t)
    D = K * high_frequency_gain(loop)
    if np.isclose(1.0 + D, 0.0):
        raise ValueError(f"loop is ill-posed: 1 + K*L(inf) = 0 for K*L(inf) = {D}")
    n = t.size
    y = np.full(n, np.nan)
    err = np.full(n, np.inf)
    used = np.full(n, "", dtype=object)
    if method in ("auto", "talbot"):
        try:
            y_a, err_a = _inverse_laplace(loop, K, D, t)
        except _Refused as why:
            if method == "talbot":
                raise ValueError(f"Talbot inversion refused: {why}") from None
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
    >>> from fotools import FractionalFactor, ExactLoop
    >>> L = ExactLoop(factors=(FractionalFactor(0.5),))
    >>> complex(np.round(loop_at(L, -4 + 0j), 12))    # principal branch: (-4)^0.5 = 2j
    2j
    """
    loop = _as_loop(loop)
    try:
        s = np.asarray(s, dtype=complex)
    except (TypeError, ValueError, OverflowError) as err:
        raise TypeError(f"s must be complex numbers, got {s!r}") from err
    if not np.all(np.isfinite(s)):
        raise ValueError(f"s must be finite complex numbers, got {s!r}")
    return _eval(loop, s, with_delay=True)


def rhp_zero_count(loop: Loop | FractionalFactor | ct.TransferFunction, *, K=1.0) -> int:
    r"""Number of zeros of :math:`1 + KL(s)` with :math:`\operatorname{Re}s > 0`.

    The argument principle on the boundary of the right half-plane, evaluated
    on the exact response (fractional factors on their principal branch,
    delay exact): up the imaginary axis, around the origin on a small
    half-circle to its right (integrators and :math:`s^q` factors), and back
    on a large half-circle where :math:`|KL| < 1`. Then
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
        :math:`s = 0`, if the loop is improper, or if :math:`|KL|` does not
        fall below 1 at high frequency (a neutral delay loop with
        :math:`|KL(\infty)| \ge 1`).

    See Also
    --------
    loop_at : the loop at complex points.
    fotools.matignon.loop_stable : the stability verdict from these counts.

    Examples
    --------
    >>> import control as ct
    >>> L = ExactLoop(ct.tf([1], [1, 0]), delay=1.0)       # e^{-s}/s: stable for K < pi/2
    >>> rhp_zero_count(L, K=1.5), rhp_zero_count(L, K=1.6)
    (0, 2)
    """
    loop = _as_loop(loop)
    K = _v.nonzero(K, "K")
    D = K * high_frequency_gain(loop)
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

    # highest frequency where |KL| >= 0.9 (rational and fractional parts only)
    wgrid = np.logspace(-8, 9, 3401)
    mag = np.abs(K * _eval(loop, 1j * wgrid, with_delay=False))
    thr = max(0.9, 0.5 * (1.0 + abs(D)))  # above |K L(inf)|, below 1
    big = np.nonzero(mag >= thr)[0]
    w_hi = 10.0 * wgrid[big[-1]] if big.size else 1.0
    w_hi = max(w_hi, 1.0)
    eps = 1e-6 * min(1.0, w_hi)
    pts = np.logspace(np.log10(eps), np.log10(w_hi), 20001)
    if loop.delay:
        if w_hi * loop.delay / 0.02 > 4e6:
            raise ValueError(f"|KL| stays near 1 up to {w_hi:.3g} rad/s: the delay's phase "
                             "cannot be sampled densely enough to count encirclements")
        pts = np.union1d(pts, np.arange(eps, w_hi, 0.02 / loop.delay))
    half_circle = eps * np.exp(1j * np.linspace(-np.pi / 2, np.pi / 2, 2001))
    arc = w_hi * np.exp(1j * np.linspace(np.pi / 2, -np.pi / 2, 4001))
    path = np.concatenate([-1j * pts[::-1], half_circle, 1j * pts, arc])
    vals = f(path)
    if np.any(np.abs(vals[-arc.size:] - 1.0) >= 0.95):
        raise ValueError("could not close the contour: |KL| >= 1 on the large half-circle")
    dphi = np.diff(np.unwrap(np.angle(vals)))
    if np.max(np.abs(dphi)) > 1.0:
        raise ValueError("the Nyquist contour passes too close to a zero of 1 + KL")
    W = int(round((np.sum(dphi) + wrap(np.angle(vals[0]) - np.angle(vals[-1]))) / (2 * np.pi)))
    return P - W


# -- private helpers ---------------------------------------------------------


class _Refused(Exception):
    """The inverse Laplace transform cannot be trusted here."""


def _as_loop(loop) -> LaplaceParts:
    """The loop as a function of complex s: any :class:`~fotools.loops.Loop` that provides
    ``laplace_parts()`` (a rational system or a fractional factor becomes an exact loop)."""
    if isinstance(loop, LaplaceParts):
        return loop
    if isinstance(loop, FractionalFactor):
        loop = ExactLoop(factors=(loop,))
    return parts_of(as_loop(loop, "loop"))


_T_MAX_S = 1e6  # the longest horizon fractional_step accepts


def _times(t) -> np.ndarray:
    t = np.atleast_1d(_v.real_array(t, "t", what="times in s"))
    if t.ndim != 1 or t.size == 0:
        raise ValueError(f"t must be a non-empty 1-D array of times, got shape {t.shape}")
    if np.any(~np.isfinite(t)) or np.any(t < 0):
        bad = float(t[~np.isfinite(t) | (t < 0)][0])
        raise ValueError(f"t must be finite and >= 0 s, got {bad!r}")
    if np.any(np.diff(t) <= 0):
        raise ValueError("t must be strictly increasing")
    if t[-1] > _T_MAX_S:
        raise ValueError(f"t must be at most {_T_MAX_S:g} s, got {_v.show(float(t[-1]))}")
    return t


def _eval(loop: LaplaceParts, s, *, with_delay) -> np.ndarray:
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
    lam = 2.0 * M / (5.0 * t)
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
        lam = np.maximum(lam, hi)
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


def _inverse_laplace(loop, K, D, t):
    """Method 1 (see the module docstring): values and estimated errors."""
    y = np.zeros(t.size)
    err = np.zeros(t.size)
    pos = t > 0
    tp = t[pos]
    if not loop.delay:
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
    # delay: finite alternating series of shifted open-loop terms
    tau = loop.delay
    poles = _open_loop_poles(loop)
    n_max = int(np.floor(t.max() / tau + 1e-12))
    absum = np.zeros(t.size)
    for n in range(1, n_max + 1):
        tn = t - n * tau
        at_jump = np.isclose(tn, 0.0, atol=1e-12 * max(1.0, tau))
        live = (tn > 0) & ~at_jump
        sign = 1.0 if n % 2 else -1.0
        if np.any(at_jump):  # right limit f_n(0+) = D^n
            y[at_jump] += sign * D**n
            absum[at_jump] += abs(D) ** n
        if not np.any(live):
            continue

        def F(s, n=n):
            return (K * _eval(loop, s, with_delay=False)) ** n / s

        vals = []
        for M in _M_PAIR:
            lam = _lambda_for(poles, M, tn[live])
            v, sz = _talbot(F, tn[live], lam, M)
            vals.append(v)
        y[live] += sign * vals[1]
        err[live] += np.abs(vals[1] - vals[0]) + _ROUNDOFF * sz
        absum[live] += np.abs(vals[1])
    err += _ROUNDOFF * absum
    return y, err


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
        g_inf = 1.0 + K * high_frequency_gain(loop)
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
        return 1.0 + G, G * loop.log_derivative(s)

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


def _grid(t_max, delay, dt):
    if dt is None:
        target = t_max / 4000.0
        if not delay:
            return target, 0
        m = max(int(round(delay / target)), 1)
        return delay / m, m
    dt = _v.positive(dt, "dt")
    if not delay:
        return dt, 0
    ratio = delay / dt
    m = int(round(ratio))
    if m < 1 or abs(ratio - m) > 1e-9 * max(1.0, ratio):
        raise ValueError(f"delay/dt must be a positive integer, got delay/dt = {ratio!r}")
    return delay / m, m


def _product_integration(loop, K, D, t, dt):
    """Method 2 (see the module docstring): run at dt and dt/2, interpolate to t."""
    t_max = max(float(t.max()), 1e-9)
    h, m = _grid(t_max, loop.delay, dt)
    coarse = _pi_solve(loop, K, D, h, m, t_max)
    fine = _pi_solve(loop, K, D, h / 2, 2 * m, t_max)
    yc = np.interp(t, *coarse)
    yf = np.interp(t, *fine)
    # the step-halving difference on the coarse grid, widened by a running maximum over
    # +-20 samples (it crosses zero where the error changes sign), plus the difference of
    # the two interpolations at t (the interpolation error)
    tg, y_coarse = coarse
    diff = maximum_filter1d(np.abs(np.interp(tg, *fine) - y_coarse), size=41, mode="nearest")
    return yf, np.interp(t, tg, diff) + np.abs(yf - yc)


def _pi_solve(loop, K, D, h, m, t_max):
    N = int(math.ceil(t_max / h - 1e-9)) + 1
    tk = np.arange(1, N + 1) * h
    poles = _open_loop_poles(loop)

    def G_sp(s):
        return K * _eval(loop, s, with_delay=False) - D

    S1 = np.zeros(N + 1)
    S2 = np.zeros(N + 1)
    M = _M_PAIR[1]
    lam = _lambda_for(poles, M, tk)
    S1[1:], _ = _talbot(lambda s: G_sp(s) / s, tk, lam, M)
    S2[1:], _ = _talbot(lambda s: G_sp(s) / s**2, tk, lam, M)
    # weights for the interval k steps back: B on its right end, A on its left end
    k = np.arange(1, N + 1)
    B = (S2[k] - S2[k - 1]) / h - S1[k - 1]
    A = S1[k] - S1[k - 1] - B
    A = np.concatenate([[0.0], A])  # A[k], B[k] for k >= 1
    B = np.concatenate([[0.0], B])
    e_p = np.zeros(N + 1)  # right limits of e at t_n
    e_m = np.zeros(N + 1)  # left limits
    y_p = np.zeros(N + 1)

    def u_p(i):  # delayed error, right limit, at t_i (arrays of indices)
        j = i - m
        return np.where(j >= 0, e_p[np.maximum(j, 0)], 0.0)

    def u_m(i):
        j = i - m
        return np.where(j >= 0, e_m[np.maximum(j, 0)], 0.0)

    # u on interval i = [t_i, t_{i+1}] runs linearly from u_p(i) to u_m(i+1)
    up_hist = np.zeros(N + 1)
    um_hist = np.zeros(N + 1)
    for n in range(N + 1):
        if n == 0:
            rest = 0.0
        else:
            ks = np.arange(n, 0, -1)  # interval i = n - k
            # intervals 0..n-2 are fully known; interval n-1 has right end u_m(n)
            rest = A[ks] @ up_hist[:n] + B[ks[:-1]] @ um_hist[1:n]
        if m == 0:
            if n == 0:
                em = 0.0
                ep = 1.0 / (1.0 + D)
            else:
                b1 = B[1]
                em = (1.0 - rest) / (1.0 + D + b1)
                ep = (1.0 - rest - b1 * em) / (1.0 + D)
            e_m[n], e_p[n] = em, ep
            um_hist[n], up_hist[n] = em, ep
            y_p[n] = 1.0 - ep
        else:
            um_hist[n] = e_m[n - m] if n - m >= 0 else 0.0
            up_hist[n] = e_p[n - m] if n - m >= 0 else 0.0
            conv = rest + (B[1] * um_hist[n] if n >= 1 else 0.0)
            y_m = D * um_hist[n] + conv
            y_p[n] = D * up_hist[n] + conv
            e_m[n] = (1.0 - y_m) if n > 0 else 0.0
            e_p[n] = 1.0 - y_p[n]
    del u_p, u_m
    return np.arange(N + 1) * h, y_p
