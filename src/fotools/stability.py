r"""Marginal gain, stability ratio and the crossover estimate of eq. 14-15.

For an open loop :math:`L(s)` and a gain :math:`K > 0` the closed loop is
:math:`1 + K L(s) = 0`. :func:`marginal_gain` finds :math:`K_m`, the smallest
gain at which the closed loop *loses* stability, and :math:`\omega_{pc}`, the
frequency at which it then oscillates. :func:`stability_ratio` is eq. 14,
:math:`SR = K_m / K`, and :func:`gain_crossover_estimate` compares eq. 15,
:math:`\omega_{gc} \approx \omega_{pc}\sqrt{K/K_m}`, with the true gain
crossover.

Three kinds of loop are handled:

* rational :math:`L = N/D`: the gains at which :math:`D + K N` has a root on
  the imaginary axis are found exactly (roots at :math:`s = 0`, pairs at
  :math:`s = \pm j\omega`, and roots through infinity when
  :math:`\deg N = \deg D`), and the stability of every gain interval between
  them is decided by Routh's array (:func:`fotools.routh_array`);
* exact dead time :math:`L(s) e^{-sT}`: from the frequency response
  (:func:`fotools.fractional.exact_loop`), walking the :math:`-180^\circ` crossings of the
  continuous phase in order of gain and tracking how many closed-loop roots
  are in the right half plane. A biproper L makes the loop of *neutral* type:
  a chain of closed-loop roots lies near :math:`\Re s = \ln(K|L(j\infty)|)/T`
  and crosses the imaginary axis at the neutral limit
  :math:`K = 1/|L(j\infty)|`, which caps the marginal gain;
* a Pade approximation of the dead time of a given order (``ct.pade``), which
  is rational again.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import control as ct
import numpy as np
from scipy.optimize import brentq

from . import _validate as _v
from .fractional import exact_loop
from .loops import as_loop
from .routh import routh_array

__all__ = [
    "CrossoverEstimate",
    "MarginalGain",
    "gain_crossover_estimate",
    "marginal_gain",
    "stability_ratio",
]


class MarginalGain(NamedTuple):
    """Result of :func:`marginal_gain`."""

    K_m: float
    """Smallest K > 0 at which the closed loop loses stability (inf: never; 0: never stable)."""
    w_pc: float
    """Oscillation frequency at K_m in rad/s (nan when the loss is not oscillatory)."""
    limit: str
    r"""Which limit K_m is: ``"crossing"`` (roots cross the imaginary axis at s = 0 or
    :math:`\pm j\omega_{pc}`), ``"infinity"`` (a root of a biproper rational loop passes
    through infinity, :math:`1 + K L(\infty) = 0`), ``"neutral"`` (a biproper loop with an
    exact delay: its chain of roots reaches the axis at :math:`K = 1/|L(j\infty)|`), or
    ``"none"`` (K_m is 0 or inf)."""


class CrossoverEstimate(NamedTuple):
    """Result of :func:`gain_crossover_estimate`: eq. 15 against the true crossover."""

    w_gc_eq15: float
    """Eq. 15: w_pc * sqrt(K / K_m), rad/s."""
    w_gc: float
    """True gain crossover (where the magnitude of K L(jw) is 1), rad/s."""
    w_pc: float
    """Phase crossover at the marginal gain, rad/s."""
    K_m: float
    """Marginal gain."""
    slope_db_per_decade: float
    """Mean magnitude slope of L between w_gc and w_pc; eq. 15 is exact at -40."""


def marginal_gain(L, *, delay=None, pade_order=None) -> MarginalGain:
    r"""Marginal gain :math:`K_m` and oscillation frequency of :math:`1 + K L(s) e^{-sT} = 0`.

    Parameters
    ----------
    L : control.TransferFunction, control.StateSpace, DeadTimePlant or Loop
        Proper SISO open loop; the gain K multiplies it. A plant with dead time or a
        :class:`~fotools.loops.Loop` without factors brings its own delay.
    delay : float, optional
        Dead time :math:`T` in seconds, >= 0. Without ``pade_order`` it is
        treated exactly; a biproper L then gives a loop of neutral type
        (see Notes). ``delay`` times the modulus of the fastest pole or zero
        of L must lie in [1e-12, 300]: the search grid grows with that
        product, which bounds the cost to about a second.
    pade_order : int, optional
        Replace the dead time by ``ct.pade(delay, pade_order)``; needs
        ``delay``. An integer from 1 to 20.

    Returns
    -------
    MarginalGain
        ``K_m``: the smallest K > 0 at which the closed loop goes from stable
        to unstable. ``inf`` if it is stable for every K above some gain and
        never loses it; ``0.0`` if no K > 0 makes it stable. ``w_pc``: the
        frequency of the imaginary-axis roots at ``K_m``; ``nan`` when
        stability is lost through a real root at :math:`s = 0`, at infinity
        or at the neutral limit, or when ``K_m`` is 0 or inf. ``limit``:
        which of these limits ``K_m`` is.

    Raises
    ------
    TypeError
        If L is not a transfer function, or pade_order not an integer.
    ValueError
        If L is improper or has no poles, ``delay`` < 0 or out of the range
        above, ``pade_order`` is given without ``delay`` or is outside 1..20,
        or the direction in which a root crosses cannot be decided.

    See Also
    --------
    stability_ratio : the paper's stability ratio at that gain.
    fotools.routh.routh_array : the Routh array of the characteristic polynomial.

    Notes
    -----
    The closed loop may be unstable for small K (an unstable or
    double-integrator open loop) and become stable only above a lower gain;
    ``K_m`` is then the upper end of the first stable gain interval. A
    :math:`-180^\circ` crossing of the phase is destabilising only when the
    phase falls through it; a rising crossing brings a pair of roots back
    into the left half plane. Both are tracked.

    At :math:`K_m`, when a single pair of roots sits on the imaginary axis,
    the :math:`s^1` row of Routh's array vanishes (the "test function" of
    Section II-D) and :math:`\omega_{pc}` is the root of the auxiliary
    polynomial :math:`A s^2 + B` of the :math:`s^2` row,
    :math:`\omega_{pc} = \sqrt{B/A}`. It is also the frequency where the
    phase of :math:`L` crosses :math:`-180^\circ`, and :math:`K_m =
    1/|L(j\omega_{pc})|` is the gain margin of ``ct.stability_margins`` for
    loops that are stable at small K.

    With an exact delay the crossings are found on a frequency grid that is
    extended until :math:`|L|` beyond it is too small to give a smaller gain;
    the K = 0+ root count comes from the right-half-plane poles of L and a
    perturbation of the poles on the imaginary axis (simple and double poles).

    A biproper L with an exact delay (an ideal-derivative PID, say) makes
    the closed loop of neutral type. For large :math:`|s|` its equation tends
    to :math:`1 + K L(\infty) e^{-sT} = 0`, whose roots form a chain on the
    vertical line :math:`\Re s = \ln(K|L(\infty)|)/T`: stable below the
    neutral limit :math:`K = 1/|L(j\infty)|`, infinitely many unstable
    roots above it. ``K_m`` is then the smaller of the first destabilising
    :math:`-180^\circ` crossing and that limit (``limit="neutral"``). The
    gain :math:`K = -1/L(\infty)` at which :math:`1 + K L(\infty) = 0`
    (only when :math:`L(\infty) < 0`) is that same limit: past it the loop is
    unstable, so nothing is left to refuse.

    Examples
    --------
    >>> import control as ct
    >>> s = ct.tf("s")
    >>> m = marginal_gain(1 / (s * (s + 1) * (s + 2)))
    >>> round(m.K_m, 6), round(m.w_pc, 6)      # K_m = 6, w_pc = sqrt(2)
    (6.0, 1.414214)
    >>> m = marginal_gain(1 / (s + 1), delay=1.0)  # exact dead time
    >>> round(m.K_m, 4), round(m.w_pc, 4)
    (2.2618, 2.0288)
    >>> round(marginal_gain(1 / (s + 1), delay=1.0, pade_order=6).K_m, 4)
    2.2618
    >>> m = marginal_gain((s + 1) / (s + 2), delay=1.0)  # biproper: neutral type
    >>> round(m.K_m, 6), m.limit                          # 1/|L(j inf)| = 1
    (1.0, 'neutral')
    >>> import fotools as fo                              # a plant with its own dead time
    >>> round(marginal_gain(fo.foptd()).K_m, 4) == round(marginal_gain(
    ...     fo.foptd().rational, delay=1.0).K_m, 4)
    True
    """
    L, delay = _rational_and_delay(L, delay)
    L = _v.proper_tf(L, "L")
    num, den = _v.tf_coefficients(L, "L")
    if den.size < 2:
        raise ValueError("L must have at least one pole (denominator degree >= 1), "
                         f"got {L}")
    if pade_order is not None:
        n = _v.integer(pade_order, "pade_order", minimum=1, maximum=20,
                       why=" (ct.pade loses accuracy above order 20)")
        if delay is None:
            raise ValueError("pade_order needs a delay, got delay=None")
        T = _v.nonnegative(delay, "delay")
        if T > 0:
            pn, pd = ct.pade(_v.pade_delay(T, n, "delay"), n)
            num, den = np.polymul(num, pn), np.polymul(den, pd)
        return _rational_marginal(num, den)
    T = 0.0 if delay is None else _v.nonnegative(delay, "delay")
    if T == 0:
        return _rational_marginal(num, den)
    _check_delay_scale(num, den, T)
    return _delay_marginal(num, den, T)


def stability_ratio(L, K, *, delay=None, pade_order=None) -> float:
    r"""Stability ratio :math:`SR = K_m / K` (eq. 14).

    Parameters
    ----------
    L : control.TransferFunction
        Open loop without the gain.
    K : float
        Actual gain, > 0.
    delay, pade_order
        As in :func:`marginal_gain`.

    Returns
    -------
    float
        SR > 1 means the loop at gain K has room before it loses stability;
        for loops stable at small K, SR is the gain margin as a ratio.

    Raises
    ------
    ValueError
        If K <= 0, or as :func:`marginal_gain`.

    See Also
    --------
    marginal_gain : the gain at which the loop loses stability.

    Notes
    -----
    For a conditionally stable loop SR measures the distance to the *upper*
    stability limit only; a K below the lower limit gives SR > 1 although the
    loop is unstable.

    Examples
    --------
    >>> import control as ct
    >>> s = ct.tf("s")
    >>> round(stability_ratio(1 / (s * (s + 1) * (s + 2)), 2.0), 6)
    3.0
    """
    K = _v.positive(K, "K")
    return float(marginal_gain(L, delay=delay, pade_order=pade_order).K_m / K)


def gain_crossover_estimate(L, K, *, delay=None) -> CrossoverEstimate:
    r"""Compare eq. 15, :math:`\omega_{gc} = \omega_{pc}\sqrt{K/K_m}`, with the true crossover.

    Parameters
    ----------
    L : control.TransferFunction
        Open loop without the gain, proper.
    K : float
        Actual gain, > 0.
    delay : float, optional
        Exact dead time in seconds (a biproper L is of neutral type; see
        :func:`marginal_gain`).

    Returns
    -------
    CrossoverEstimate
        Eq. 15, the true gain crossover (the highest frequency where
        :math:`|K L| = 1` below :math:`\omega_{pc}`, or the highest one if none is below),
        :math:`\omega_{pc}`, :math:`K_m`, and the mean magnitude slope of
        :math:`L` between the two crossovers in dB per decade.

    Raises
    ------
    ValueError
        If K <= 0, the loop has no oscillatory marginal gain (w_pc is nan), or
        :math:`|K L|` never crosses 1.

    See Also
    --------
    marginal_gain : the :math:`K_m` and :math:`\omega_{pc}` of the estimate.
    stability_ratio : :math:`K_m/K` at the same gain (eq. 14).

    Notes
    -----
    By definition :math:`|K L(j\omega_{gc})| = 1` and
    :math:`|K_m L(j\omega_{pc})| = 1`, so
    :math:`|L(j\omega_{gc})| / |L(j\omega_{pc})| = K_m/K`. If
    :math:`|L| \propto \omega^{-n}` between the two frequencies, then
    :math:`\omega_{gc} = \omega_{pc} (K/K_m)^{1/n}`. Eq. 15 is the case
    :math:`n = 2`: it is exact if and only if the mean slope of :math:`|L|`
    between :math:`\omega_{gc}` and :math:`\omega_{pc}` is -40 dB/decade. A
    steeper slope makes eq. 15 underestimate :math:`\omega_{gc}`, a
    shallower one overestimate it.

    Examples
    --------
    >>> import control as ct
    >>> s = ct.tf("s")
    >>> e = gain_crossover_estimate(1 / (s * (s + 0.01) * (s + 100)), 20.0)
    >>> round(e.w_gc_eq15 / e.w_gc, 2), round(e.slope_db_per_decade)  # near -40 dB/dec
    (1.0, -40)
    """
    L = _v.proper_tf(L, "L")
    K = _v.positive(K, "K")
    m = marginal_gain(L, delay=delay)
    if not (math.isfinite(m.K_m) and m.K_m > 0 and math.isfinite(m.w_pc)):
        raise ValueError(f"L has no oscillatory marginal gain (K_m={m.K_m}, w_pc={m.w_pc}); "
                         "eq. 15 does not apply")
    loop = exact_loop(L, delay=0.0 if delay is None else delay)
    w_gc = _gain_crossover(loop, K, m.w_pc)
    est = m.w_pc * math.sqrt(K / m.K_m)
    ratio = abs(loop.response([w_gc])[0]) / abs(loop.response([m.w_pc])[0])
    if w_gc == m.w_pc:
        slope = float("nan")
    else:
        slope = -20.0 * math.log10(ratio) / math.log10(m.w_pc / w_gc)
    return CrossoverEstimate(float(est), float(w_gc), float(m.w_pc), float(m.K_m), float(slope))


# -- input limits ------------------------------------------------------------------------

#: Largest and smallest delay x (fastest pole or zero of L, rad/s) with an exact delay: the
#: phase crossings are found on a grid whose size grows with the product, and below the
#: lower limit the crossings lie beyond floating point.
_DELAY_SCALE_MAX = 300.0
_DELAY_SCALE_MIN = 1e-12


def _rational_and_delay(L, delay):
    """A python-control system as it is; any other loop (:func:`fotools.as_loop`) as its
    rational part and its own delay, which ``delay`` must then not repeat."""
    if isinstance(L, ct.TransferFunction | ct.StateSpace):
        return L, delay
    system, own = as_loop(L, "L").rational_model("L")
    if own and delay is not None:
        raise ValueError(f"L already carries its delay ({own:g} s); got "
                         f"delay={_v.show(delay)}")
    return system, (own if own else delay)


def _check_delay_scale(num, den, T):
    roots = np.concatenate([np.roots(den), np.roots(num) if num.size > 1 else []])
    w = [abs(x) for x in roots if abs(x) > 1e-12]
    if not w:
        return
    prod = T * max(w)
    if not _DELAY_SCALE_MIN <= prod <= _DELAY_SCALE_MAX:
        raise ValueError(
            f"delay times the fastest pole or zero of L must lie in [{_DELAY_SCALE_MIN:g}, "
            f"{_DELAY_SCALE_MAX:g}] for the exact-delay search (its grid grows with it), got "
            f"delay = {_v.show(T)} s and {_v.show(max(w))} rad/s (product {_v.show(prod)}); "
            "use pade_order=..., or rescale time")


# -- rational loops ---------------------------------------------------------------------


def _boundary_gains(num, den):
    """Gains K > 0 at which D + K N has a root on the imaginary axis (or at infinity)."""
    n = max(num.size, den.size)
    N = np.concatenate([np.zeros(n - num.size), num])
    D = np.concatenate([np.zeros(n - den.size), den])
    out = []  # (K, w) with w = 0 (real root at 0), w > 0 (pair), nan (through infinity)
    if N[-1] != 0:
        k0 = -D[-1] / N[-1]
        if k0 > 0:
            out.append((k0, 0.0))
    if N[0] != 0:
        kinf = -D[0] / N[0]
        if kinf > 0:
            out.append((kinf, math.nan))
    # D(jw) * N(-jw) as a polynomial in w; its imaginary part vanishes at crossings
    powers = np.arange(n - 1, -1, -1)
    Dj = D * (1j) ** powers
    Nm = N * (-1j) ** powers
    prod = np.polymul(Dj, Nm)
    im = np.trim_zeros(np.imag(prod), "f")
    scale = np.max(np.abs(prod))
    if im.size > 1 and np.max(np.abs(im)) > 1e-14 * scale:
        for r in np.roots(im):
            if abs(r.imag) > 1e-7 * max(1.0, abs(r)) or r.real <= 1e-12:
                continue
            w = _polish(r.real, im)
            jw = 1j * w
            Nw = np.polyval(N, jw)
            if abs(Nw) == 0:
                continue
            k = -np.polyval(D, jw) / Nw
            if k.real > 0 and abs(k.imag) <= 1e-6 * abs(k):
                out.append((float(k.real), float(w)))
    return out


def _polish(w, poly):
    dp = np.polyder(poly)
    for _ in range(3):
        d = np.polyval(dp, w)
        if d == 0:
            break
        w = w - np.polyval(poly, w) / d
    return float(w)


def _stable_at(num, den, K):
    n = max(num.size, den.size)
    N = np.concatenate([np.zeros(n - num.size), num])
    D = np.concatenate([np.zeros(n - den.size), den])
    p = np.trim_zeros(D + K * N, "f")
    if p.size < 2:
        return p.size == 1  # no roots left
    return routh_array([float(c) for c in p]).is_stable()


def _rational_marginal(num, den) -> MarginalGain:
    cands = sorted(_boundary_gains(num, den), key=lambda kw: kw[0])
    ks = [k for k, _ in cands]
    if not ks:
        return MarginalGain(math.inf, math.nan, "none") if _stable_at(num, den, 1.0) \
            else MarginalGain(0.0, math.nan, "none")
    tests = [ks[0] / 2] + [math.sqrt(a * b) for a, b in zip(ks, ks[1:], strict=False)] \
        + [ks[-1] * 2]
    stable = [_stable_at(num, den, k) for k in tests]
    for i, (k, w) in enumerate(cands):
        if stable[i] and not stable[i + 1]:
            return MarginalGain(float(k), float(w) if w > 0 else math.nan,
                                "infinity" if math.isnan(w) else "crossing")
    if stable[-1]:
        return MarginalGain(math.inf, math.nan, "none")
    return MarginalGain(0.0, math.nan, "none")


# -- exact dead time --------------------------------------------------------------------


def _delay_marginal(num, den, T) -> MarginalGain:
    loop = exact_loop(ct.tf(num, den), delay=T)
    z = _rhp_count_small_gain(num, den, T)
    # a biproper L: neutral type, every K above 1/|L(j inf)| is unstable (chain of roots)
    g_inf = float(abs(num[0] / den[0])) if num.size == den.size else 0.0
    k_neutral = 1.0 / g_inf if g_inf > 0 else math.inf
    poles = np.roots(den)
    zeros = np.roots(num) if num.size > 1 else np.array([])
    breaks = [abs(x) for x in np.concatenate([poles, zeros]) if abs(x) > 1e-12] + [1.0 / T]
    w_lo, w_hi = min(breaks) * 1e-4, max(breaks) * 1e2
    crossings = []
    if abs(np.polyval(den, 0.0)) > 1e-300:
        L0 = np.polyval(num, 0.0) / np.polyval(den, 0.0)
        if L0 < 0:
            dL0 = _dlds0(num, den)
            crossings.append([-1.0 / L0, 0.0, 1 if dL0 - T * L0 > 0 else -1, None])
    found_to = w_lo
    for _ in range(12):
        crossings += _phase_crossings(loop, found_to, w_hi)
        found_to = w_hi
        K_m, w_pc, limit = _capped_walk(crossings, z, k_neutral)
        # polish every crossing that can come before the marginal gain, then walk again
        bound = 1.5 * K_m if math.isfinite(K_m) and K_m > 0 else math.inf
        for c in crossings:
            if c[3] is not None and c[0] <= bound:
                _refine(loop, c)
        K_m, w_pc, limit = _capped_walk(crossings, z, k_neutral)
        # any crossing above w_hi needs K >= 1/max|L| there; |L| tends monotonically to
        # |L(j inf)| past all breaks (0 for a strictly proper L)
        w_tail = np.geomspace(w_hi, 10 * w_hi, 50)
        tail = max(float(np.max(loop.magnitude(w_tail))), g_inf)
        if K_m > 0 and (tail * K_m < 0.5 or (g_inf > 0 and tail * K_m <= 1.0)):
            return MarginalGain(K_m, w_pc, limit)
        # past every break the phase only falls, so later crossings only destabilise
        if K_m == 0 and np.all(np.imag(loop.log_derivative(w_tail)) < 0):
            return MarginalGain(0.0, math.nan, "none")
        w_hi *= 10
    raise ValueError("could not bracket the marginal gain of the delayed loop "
                     f"up to {w_hi:.3g} rad/s")


def _capped_walk(crossings, z, k_neutral):
    """:func:`_walk` over the crossings below the neutral limit, then the limit itself."""
    K_m, w_pc = _walk([c for c in crossings if c[0] < k_neutral], z)
    if math.isinf(K_m) and math.isfinite(k_neutral):
        return float(k_neutral), math.nan, "neutral"
    if K_m == 0 or math.isinf(K_m):
        return K_m, w_pc, "none"
    return K_m, w_pc, "crossing"


def _phase_crossings(loop, w_a, w_b):
    """-180 - 360 k crossings of the continuous phase on (w_a, w_b): (K, w, direction).

    Located on a grid (linear interpolation); :func:`_refine` polishes the ones
    that matter.
    """
    T = loop.delay
    n_log = int(200 * max(1.0, math.log10(w_b / w_a)))
    n_lin = int(min(2e5, 4 * w_b * T / math.pi)) + 2
    w = np.unique(np.concatenate([np.geomspace(w_a, w_b, n_log),
                                  np.linspace(w_a, w_b, n_lin)]))
    ph = loop.phase_rad(w)
    level = np.floor((ph + np.pi) / (2 * np.pi))  # integer changes at phase = -pi - 2 pi k
    out = []
    for i in np.nonzero(np.diff(level))[0]:
        lev_a, lev_b = sorted((int(level[i]), int(level[i + 1])))
        for lev in range(lev_a + 1, lev_b + 1):
            target = 2 * np.pi * lev - np.pi
            t = (target - ph[i]) / (ph[i + 1] - ph[i])
            wc = float(w[i] + t * (w[i + 1] - w[i]))
            k = 1.0 / float(loop.magnitude([wc])[0])
            out.append([k, wc, 2 if ph[i + 1] < ph[i] else -2, (float(w[i]), float(w[i + 1]),
                                                                  target)])
    return out


def _refine(loop, c):
    """Polish one grid crossing [K, w, dz, (lo, hi, target)] in place."""
    lo, hi, target = c[3]

    def f(x):
        return float(loop.phase_rad([x])[0] - target)

    wc = brentq(f, lo, hi, xtol=1e-14 * hi, rtol=4 * np.finfo(float).eps)
    slope = float(np.imag(loop.log_derivative([wc])[0]))
    if abs(slope) < 1e-9:
        raise ValueError(f"the phase touches -180 deg tangentially at w = {wc:.6g} "
                         "rad/s; the crossing direction cannot be decided")
    c[0], c[1], c[2], c[3] = 1.0 / float(loop.magnitude([wc])[0]), wc, 2 if slope < 0 else -2, None


def _walk(crossings, z):
    """Walk the crossings in order of gain from the K = 0+ count z of RHP roots."""
    if z < 0:
        raise ValueError("internal: negative right-half-plane root count")
    for k, w, dz, _ in sorted(crossings, key=lambda c: c[0]):
        before, z = z, z + dz
        if z < 0:
            raise ValueError("inconsistent root count while walking the -180 deg crossings; "
                             "the grid may have missed a crossing")
        if before == 0 and z > 0:
            return float(k), float(w) if w > 0 else math.nan
    return (math.inf, math.nan) if z == 0 else (0.0, math.nan)


def _dlds0(num, den):
    N0, D0 = np.polyval(num, 0.0), np.polyval(den, 0.0)
    return (np.polyval(np.polyder(num), 0.0) * D0 - N0 * np.polyval(np.polyder(den), 0.0)) / D0**2


def _rhp_count_small_gain(num, den, T):
    """Closed-loop roots in the right half plane for 0 < K << 1 with dead time T."""
    poles = np.roots(den)
    scale = max(1.0, float(np.max(np.abs(poles)))) if poles.size else 1.0
    tol = 1e-9 * scale
    z = int(np.sum(poles.real > tol))
    axis = [p for p in poles if abs(p.real) <= tol]
    groups = []
    for p in axis:
        for g in groups:
            if abs(g[0] - p) <= 1e-6 * scale:
                g[1] += 1
                break
        else:
            groups.append([complex(0.0, p.imag), 1])
    for p, m in groups:
        others = [q for q in poles if abs(q - p) > 1e-6 * scale]

        def h(s_, others=others):  # (s - p)^m G(s)
            return (np.polyval(num, s_) / den[0] / np.prod([s_ - q for q in others])
                    * np.exp(-s_ * T))

        c = h(p)
        # closed-loop roots near p: (s - p)^m = -K c (1 + c1 (s - p) + ...)
        angles = (np.angle(-c) + 2 * np.pi * np.arange(m)) / m
        cos = np.cos(angles)
        if np.all(np.abs(cos) > 1e-9):
            z += int(np.sum(cos > 0))
        elif m == 2:
            d = 1e-6 * max(1.0, abs(p))
            c1 = (h(p + d) - h(p - d)) / (2 * d * c)  # d ln h / ds
            re = -np.real(c * c1)
            if abs(re) < 1e-9 * abs(c):
                raise ValueError(f"cannot decide the direction of the double pole at {p} for "
                                 "small K")
            z += 2 if re > 0 else 0
        else:
            raise ValueError(f"cannot decide the direction of the pole at {p} (multiplicity "
                             f"{m}) for small K")
    return z


def _gain_crossover(loop, K, w_pc):
    w = np.geomspace(w_pc * 1e-6, w_pc * 1e6, 6001)
    g = np.log(K * loop.magnitude(w))
    idx = np.nonzero(np.sign(g[:-1]) != np.sign(g[1:]))[0]
    if idx.size == 0:
        raise ValueError(f"|K L(jw)| never crosses 1 for K = {K}")
    below = [i for i in idx if w[i] <= w_pc]
    i = below[-1] if below else idx[-1]

    def f(x):
        return float(np.log(K * loop.magnitude([x])[0]))

    return brentq(f, w[i], w[i + 1], xtol=1e-14 * w[i + 1])
