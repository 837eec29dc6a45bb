r"""Bode's ideal loop :math:`L(s) = (\omega_c/s)^\gamma`, the benchmark of iso-damping.

Its phase is :math:`-90\gamma` degrees at *every* frequency, so its phase
margin :math:`180 - 90\gamma` and its step overshoot do not depend on the
gain at all: a gain change only moves :math:`\omega_c` and rescales time.
The closed loop :math:`1/(1 + (s/\omega_c)^\gamma)` has the step response

.. math:: y(t) = 1 - E_\gamma\!\left(-(\omega_c t)^\gamma\right),

with the Mittag-Leffler function :math:`E_\gamma(z) = \sum_k
z^k/\Gamma(\gamma k + 1)`. Its peak is where :math:`\dot y = \omega_c
(\omega_c t)^{\gamma - 1} E_{\gamma,\gamma}(-(\omega_c t)^\gamma)` first
vanishes. The series alternates and cancels (at :math:`\omega_c t = 60` its terms
reach :math:`10^{26}`), so this module evaluates both functions in double precision
from the integral representation of Gorenflo and Mainardi,

.. math::

   \begin{aligned}
   E_\gamma(-x^\gamma) ={}& \frac{\operatorname{sgn}(\sin\gamma\pi)}{\gamma\pi}
   \int_0^\beta \exp\!\left(-x \left(\frac{\sin\delta}{\sin(\beta - \delta)}
   \right)^{1/\gamma}\right) d\delta \\
   &+ \frac{2}{\gamma} e^{x\cos(\pi/\gamma)} \cos(x \sin(\pi/\gamma)),
   \end{aligned}

with :math:`\beta = \pi\min(\gamma, 2 - \gamma)` and the last term only for
:math:`\gamma > 1` (the residues of the two poles :math:`e^{\pm j\pi/\gamma}`). It is
their Laplace-inversion integral along the branch cut, with :math:`\rho = r^\gamma`
written as :math:`\sin\delta/\sin(\beta - \delta)`; the integrand lies in [0, 1], so nothing
cancels. A tanh-sinh rule on two pieces, split where the exponent is 1 and cut where it
is 45 (the rest is below 3e-20), is exact to rounding at every :math:`x`. Talbot's
numerical inverse Laplace transform in 30-digit arithmetic (``mpmath``) is the
independent check.

References
----------
R. Gorenflo, F. Mainardi, "Fractional calculus: integral and differential equations
of fractional order", in *Fractals and Fractional Calculus in Continuum Mechanics*,
Springer, 1997, 223-276 (the representation of :math:`E_\gamma(-t^\gamma)`).
"""

from __future__ import annotations

import functools
import math

import mpmath
import numpy as np
from scipy.optimize import brentq

from . import _validate as _v
from .loops import FractionalFactor, Loop

__all__ = [
    "bode_ideal",
    "ideal_phase_margin_deg",
    "ideal_step",
    "ideal_peak",
    "ideal_overshoot_pct",
]

#: ideal_step's limits: the closed form costs about 3 us per time point, Talbot's check
#: in 30-digit arithmetic about 30 ms; below _GAMMA_MIN, 1/gamma leaves floating point.
_MAX_POINTS = {"series": 100_000, "talbot": 100}
_GAMMA_MIN = 1e-300


def bode_ideal(gamma, wc) -> Loop:
    r"""Bode's ideal loop :math:`(\omega_c/s)^\gamma` as an exact loop.

    Parameters
    ----------
    gamma : float
        Slope order, in (0, 2) (phase :math:`-90\gamma` deg, magnitude
        :math:`-20\gamma` dB per decade).
    wc : float
        Gain crossover frequency in rad/s, > 0.

    Returns
    -------
    Loop
        One factor ``FractionalFactor(-gamma, K=wc**gamma)``.

    Raises
    ------
    ValueError
        If gamma is outside (0, 2) or wc <= 0.

    See Also
    --------
    ideal_phase_margin_deg : its phase margin, the same at any gain.
    ideal_step : its closed-loop step response.
    ideal_overshoot_pct : the overshoot of that step.

    Examples
    --------
    >>> import numpy as np
    >>> L = bode_ideal(1.5, 2.0)
    >>> [round(float(x), 6) for x in L.magnitude([2.0])], L.phase_deg([0.1, 10.0]).tolist()
    ([1.0], [-135.0, -135.0])
    """
    gamma = _gamma(gamma)
    wc = _v.positive(wc, "wc")
    gain = math.exp(min(gamma * math.log(wc), 709.0))
    if not 0.0 < gain < math.inf:
        raise ValueError(f"wc must keep wc**gamma within floating point, got wc = {_v.show(wc)} "
                         f"with gamma = {_v.show(gamma)}")
    return Loop(factors=(FractionalFactor(-gamma, K=gain),))


def ideal_phase_margin_deg(gamma) -> float:
    """Phase margin of Bode's ideal loop, :math:`180 - 90\\gamma` degrees, at any gain.

    See Also
    --------
    bode_ideal : the loop itself.
    ideal_overshoot_pct : the overshoot, also independent of the gain.

    Examples
    --------
    >>> ideal_phase_margin_deg(1.5)
    45.0
    """
    return 180.0 - 90.0 * _gamma(gamma)


def ideal_step(gamma, t, *, wc=1.0, method="series") -> np.ndarray:
    r"""Closed-loop unit-step response :math:`1 - E_\gamma(-(\omega_c t)^\gamma)`.

    Parameters
    ----------
    gamma : float
        In (0, 2) (and at least 1e-300).
    t : float or array_like
        Times in s, >= 0: at most 100,000 for ``"series"``, 100 for ``"talbot"``.
    wc : float, optional
        Crossover frequency in rad/s; ``wc * t`` must stay finite.
    method : {"series", "talbot"}, optional
        ``"series"`` (default): the Mittag-Leffler closed form, evaluated in double
        precision from its integral representation (module docstring), all times at
        once: accurate to about 1e-15 at any :math:`\omega_c t`. ``"talbot"``:
        Talbot's numerical inversion of :math:`1/(s(1 + (s/\omega_c)^\gamma))` in
        30-digit arithmetic (mpmath), an independent check. For :math:`\gamma > 1`
        the transform has two poles at :math:`\omega_c e^{\pm j\pi/\gamma}`, which
        Talbot's contour misses at large :math:`\omega_c t` (it then returned
        1.0000029 instead of 1.5965 at :math:`\gamma = 1.99`, :math:`\omega_c t = 60`);
        their residues are subtracted and added back in closed form, and the
        inversion is repeated at a higher degree: if the two disagree by more
        than 1e-10 a ``ValueError`` says so.

    Returns
    -------
    numpy.ndarray

    Raises
    ------
    ValueError
        For gamma outside (0, 2) or below 1e-300, negative or non-finite t, more times
        than the method's limit, ``wc * t`` beyond floating point, or an unknown method.

    See Also
    --------
    ideal_overshoot_pct : its overshoot, in closed form.
    fotools.timeresponse.fractional_step : the exact step of any fractional loop.

    Examples
    --------
    >>> import numpy as np
    >>> y = ideal_step(1.0, [1.0, 2.0])                 # gamma = 1: 1 - exp(-t)
    >>> bool(np.allclose(y, 1 - np.exp([-1.0, -2.0])))
    True
    >>> [round(float(v), 6) for v in ideal_step(1.5, [2.9534, 200.0])]  # peak, settled
    [1.300195, 1.0]
    """
    gamma = _gamma(gamma)
    if gamma < _GAMMA_MIN:
        raise ValueError(f"gamma must be at least {_GAMMA_MIN:g} for ideal_step (1/gamma must "
                         f"stay in floating point), got {gamma!r}")
    wc = _v.positive(wc, "wc")
    if not isinstance(method, str) or method not in _MAX_POINTS:
        raise ValueError(f"method must be 'series' or 'talbot', got {method!r}")
    t = np.atleast_1d(_v.real_array(t, "t", what="times in s"))
    if t.ndim > 1:
        raise ValueError(f"t must be a scalar or a 1-D array of times, got shape {t.shape}")
    bad = ~np.isfinite(t) | (t < 0)
    if np.any(bad):
        raise ValueError(f"t must be finite and >= 0, got {_v.show(float(t[bad][0]))}")
    if t.size > _MAX_POINTS[method]:
        raise ValueError(f"t must hold at most {_MAX_POINTS[method]} times for "
                         f"method={method!r}, got {t.size}")
    with np.errstate(over="ignore"):
        x = wc * t
    if not np.all(np.isfinite(x)):
        raise ValueError(f"wc*t must stay within floating point, got wc = {_v.show(wc)} with "
                         f"t up to {_v.show(float(t.max()))} s")
    if method == "talbot":
        return np.array([_talbot_step(gamma, wc, v) for v in t])
    y = np.zeros(t.size)
    pos = x > 0
    if gamma == 1.0:
        y[pos] = -np.expm1(-x[pos])
    elif np.any(pos):
        y[pos] = 1.0 - _mittag_leffler(gamma, x[pos])[0]
    return y


def ideal_peak(gamma, *, wc=1.0):
    r"""Peak time (s) and peak value of the step response of Bode's ideal loop.

    Returns ``(t_peak, y_peak)``: the first zero of
    :math:`E_{\gamma,\gamma}(-(\omega_c t)^\gamma)`, and :math:`y` there.
    For :math:`\gamma \le 1` the response is monotone: ``(inf, 1.0)``.

    See Also
    --------
    ideal_step : the step response itself.
    ideal_overshoot_pct : the peak's overshoot in closed form.

    Examples
    --------
    >>> tp, yp = ideal_peak(1.5)
    >>> round(tp, 4), round(yp, 4)
    (2.9534, 1.3002)
    """
    gamma = _gamma(gamma)
    wc = _v.positive(wc, "wc")
    tp, yp = _peak(round(gamma, 15))
    return tp / wc, yp


def ideal_overshoot_pct(gamma) -> float:
    r"""Step overshoot of Bode's ideal loop in %, independent of gain and :math:`\omega_c`.

    Parameters
    ----------
    gamma : float
        In (0, 2).

    Returns
    -------
    float
        0 for :math:`\gamma \le 1`, rising to 100 % as :math:`\gamma \to 2`
        (about 30 % at :math:`\gamma = 1.5`, phase margin 45 deg).

    See Also
    --------
    ideal_step : the step response itself.

    Examples
    --------
    >>> round(ideal_overshoot_pct(1.5), 2)
    30.02
    >>> ideal_overshoot_pct(1.0)
    0.0
    """
    return 100.0 * (ideal_peak(gamma)[1] - 1.0)


# -- private helpers ---------------------------------------------------------


def _gamma(gamma) -> float:
    g = _v.real_scalar(gamma, "gamma")
    if not 0 < g < 2:
        raise ValueError(f"gamma must lie in (0, 2), got {gamma!r}")
    return g


def _talbot_step(gamma: float, wc: float, t: float) -> float:
    """1 - E_gamma(-(wc t)^gamma) by Talbot's inversion, with the poles taken out."""
    if t == 0:
        return 0.0
    with mpmath.workdps(30):
        g, w = mpmath.mpf(gamma), mpmath.mpf(wc)
        poles = []
        if gamma > 1:  # (s/wc)^gamma = -1 on the principal sheet; residue of F is -1/gamma
            p = w * mpmath.expjpi(1 / g)
            poles = [p, mpmath.conj(p)]

        def F(s):
            return 1 / (s * (1 + (s / w) ** g)) + sum(1 / (g * (s - p)) for p in poles)

        def invert(degree):
            y = mpmath.invertlaplace(F, t, method="talbot", degree=degree)
            return y - sum(mpmath.exp(p * t) for p in poles).real / g

        y1, y2 = invert(70), invert(100)
    if not abs(y1 - y2) <= 1e-10 * max(1.0, abs(y2)):
        raise ValueError(f"Talbot's inversion did not converge at t = {t!r} (wc = {wc!r}, "
                         f"gamma = {gamma!r}): degrees 70 and 100 give {float(y1):.10g} and "
                         f"{float(y2):.10g}; use method='series' (wc*t <= 60)")
    return float(y2)


def _mittag_leffler(gamma: float, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r""":math:`E_\gamma(-x^\gamma)` and :math:`x^{\gamma-1}E_{\gamma,\gamma}(-x^\gamma)`
    (its negative derivative in x) at x > 0, gamma in (0, 2) but not 1, in double precision.

    The integral of the module docstring, :math:`\delta \in [0, \beta]`, split where
    :math:`u = x\rho^{1/\gamma}` is 1 and 45 (beyond, :math:`e^{-u} < 3 \cdot 10^{-20}`):
    each piece by the tanh-sinh rule, which resolves the power-law ends. Angles are
    carried together with their complements :math:`\beta - \delta`, so that
    :math:`\rho` keeps its relative accuracy at both ends.
    """
    a1 = min(gamma, 2.0 - gamma)
    beta = math.pi * a1
    sin_b = math.sin(math.pi * min(a1, 1.0 - a1))
    cos_b = math.cos(beta)
    pi_minus_b = math.pi * (1.0 - a1)
    log_u0 = -gamma * np.log(x)  # ln rho where u = 1

    def split(log_rho):
        """delta where rho = exp(log_rho), and beta - delta, the smaller one computed."""
        big = log_rho > 0
        r = np.exp(-np.abs(log_rho))
        lo = np.where(big, np.arctan2(sin_b, r + cos_b), np.arctan2(r * sin_b, 1.0 + r * cos_b))
        hi = np.where(big, np.arctan2(r * sin_b, 1.0 + r * cos_b), np.arctan2(sin_b, r + cos_b))
        first = lo <= hi
        return np.where(first, lo, beta - hi), np.where(first, beta - lo, hi)

    d1, e1 = split(log_u0)
    d2, e2 = split(log_u0 + gamma * math.log(45.0))
    w2 = np.where(d1 > 0.5 * beta, e1 - e2, d2 - d1)
    h = 1 / 64 if a1 < 0.1 else 1 / 32 if a1 < 0.4 or abs(gamma - 1.0) < 0.05 else 1 / 16
    p, q, w = _tanh_sinh(h)
    value = np.zeros(x.size)
    moment = np.zeros(x.size)
    for lo in range(0, x.size, 2048):
        part = slice(lo, lo + 2048)
        a, b, d, wd = (v[part, None] for v in (d1, e1, e2, w2))
        # piece 1: delta in [0, d1]; piece 2: delta in [d1, d2] (beta - delta = e2 + ...)
        for delta, comp, length in ((a * p, b + a * q, d1[part]),
                                    (a + wd * p, d + wd * q, w2[part])):
            arg = np.where(delta > 0.5 * math.pi, pi_minus_b + comp, delta)  # sin(pi - delta)
            with np.errstate(divide="ignore", over="ignore"):
                log_u = (np.log(np.sin(arg) / np.sin(comp)) - log_u0[part, None]) / gamma
            np.clip(log_u, -745.0, 709.0, out=log_u)
            u = np.exp(log_u)
            value[part] += length * (np.exp(-u) @ w)
            moment[part] += length * (np.exp(log_u - u) @ w)
    scale = (1.0 if gamma < 1 else -1.0) / (gamma * math.pi)
    E = scale * value
    rate = scale * moment / x
    if gamma > 1:  # the two poles' residues
        cp, sp = math.cos(math.pi / gamma), math.sin(math.pi / gamma)
        with np.errstate(under="ignore"):
            env = (2.0 / gamma) * np.exp(x * cp)
        E = E + env * np.cos(x * sp)
        rate = rate - env * (cp * np.cos(x * sp) - sp * np.sin(x * sp))
    return E, rate


@functools.lru_cache(maxsize=8)
def _tanh_sinh(h: float):
    """Tanh-sinh nodes on [0, 1] as (p, 1 - p) and weights, for step h (|k h| <= 3.2)."""
    k = np.arange(-int(3.2 / h), int(3.2 / h) + 1) * h
    e = np.pi * np.sinh(k)
    p = 1.0 / (1.0 + np.exp(-e))
    q = 1.0 / (1.0 + np.exp(e))
    return p, q, h * np.pi * np.cosh(k) * p * q


@functools.lru_cache(maxsize=256)
def _peak(gamma: float):
    """First zero of dy/dt (wc = 1): a scan of 0.05 steps to t = 100, then Brent's method."""
    if gamma <= 1.0:
        return math.inf, 1.0
    for block in range(10):  # 10 s of t per block, stopping at the first fall
        x = np.arange(200 * block, 200 * block + 201)[1:] * 0.05
        falls = np.nonzero(_mittag_leffler(gamma, x)[1] <= 0)[0]
        if falls.size:
            break
    if falls.size == 0 or x[falls[0]] == 0.05:  # pragma: no cover - every gamma in (1, 2) peaks
        raise RuntimeError(f"no peak found for gamma={gamma} in (0.05, 100]/wc")
    i = falls[0]
    if i == 0:  # the fall is at the start of a block
        x, i = np.array([x[0] - 0.05, x[0]]), 1

    def rate(v):
        return float(_mittag_leffler(gamma, np.array([v]))[1][0])

    tp = brentq(rate, x[i - 1], x[i], xtol=1e-15, rtol=4 * np.finfo(float).eps)
    return float(tp), float(1.0 - _mittag_leffler(gamma, np.array([tp]))[0][0])
