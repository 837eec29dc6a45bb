r"""Bode's ideal loop :math:`L(s) = (\omega_c/s)^\gamma`, the benchmark of iso-damping.

Its phase is :math:`-90\gamma` degrees at *every* frequency, so its phase
margin :math:`180 - 90\gamma` and its step overshoot do not depend on the
gain at all: a gain change only moves :math:`\omega_c` and rescales time.
The closed loop :math:`1/(1 + (s/\omega_c)^\gamma)` has the step response

.. math:: y(t) = 1 - E_\gamma\!\left(-(\omega_c t)^\gamma\right),

with the Mittag-Leffler function :math:`E_\gamma(z) = \sum_k
z^k/\Gamma(\gamma k + 1)`. Its peak is where :math:`\dot y = \omega_c
(\omega_c t)^{\gamma - 1} E_{\gamma,\gamma}(-(\omega_c t)^\gamma)` first
vanishes. This module evaluates both series with ``mpmath`` in 40-digit
arithmetic (so the alternating series does not cancel), and offers Talbot's
numerical inverse Laplace transform as an independent check.
"""

from __future__ import annotations

import functools
import math

import mpmath
import numpy as np

from . import _validate as _v
from .fractional import ExactLoop, FractionalFactor

__all__ = [
    "bode_ideal",
    "ideal_phase_margin_deg",
    "ideal_step",
    "ideal_peak",
    "ideal_overshoot_pct",
]

_DPS = 40


def bode_ideal(gamma, wc) -> ExactLoop:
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
    ExactLoop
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
    return ExactLoop(factors=(FractionalFactor(-gamma, K=gain),))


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
        In (0, 2).
    t : float or array_like
        Times in s, >= 0.
    wc : float, optional
        Crossover frequency in rad/s.
    method : {"series", "talbot"}, optional
        Mittag-Leffler series in 40-digit arithmetic, or Talbot's numerical
        inversion of :math:`1/(s(1 + (s/\omega_c)^\gamma))` (mpmath); the
        two are independent. For :math:`\gamma > 1` the transform has two
        poles at :math:`\omega_c e^{\pm j\pi/\gamma}`, which Talbot's
        contour misses at large :math:`\omega_c t` (it then returned 1.0000029
        instead of 1.5965 at :math:`\gamma = 1.99`, :math:`\omega_c t = 60`);
        their residues are subtracted and added back in closed form, and the
        inversion is repeated at a higher degree: if the two disagree by more
        than 1e-10 a ``ValueError`` says so.

    Returns
    -------
    numpy.ndarray

    Raises
    ------
    ValueError
        For gamma outside (0, 2), negative t, t beyond 60/wc for the series,
        or an unknown method.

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
    """
    gamma = _gamma(gamma)
    wc = _v.positive(wc, "wc")
    t = np.atleast_1d(np.asarray(t, dtype=float))
    if np.any(~np.isfinite(t)) or np.any(t < 0):
        raise ValueError(f"t must be finite and >= 0, got {t!r}")
    if method == "series":
        if np.any(wc * t > 60):
            raise ValueError(f"the series is limited to wc*t <= 60, got wc*t = {wc * t.max()}")
        return np.array([float(1 - _ml(gamma, 1.0, -mpmath.mpf(wc * x) ** gamma)) for x in t])
    if method == "talbot":
        return np.array([_talbot_step(gamma, wc, x) for x in t])
    raise ValueError(f"method must be 'series' or 'talbot', got {method!r}")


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


def _ml(a, b, z):
    """Mittag-Leffler E_{a,b}(z) by its power series, in _DPS digits."""
    with mpmath.workdps(_DPS):
        a, b, z = mpmath.mpf(a), mpmath.mpf(b), mpmath.mpf(z)
        total, k = mpmath.mpf(0), 0
        tiny = mpmath.mpf(10) ** (-(_DPS - 5))
        while True:
            term = z**k / mpmath.gamma(a * k + b)
            total += term
            if k > 5 and abs(term) < tiny * max(1, abs(total)):
                return total
            k += 1


@functools.lru_cache(maxsize=256)
def _peak(gamma: float):
    if gamma <= 1.0:
        return math.inf, 1.0

    def dy(t):  # proportional to dy/dt for t > 0
        return _ml(gamma, gamma, -mpmath.mpf(t) ** gamma)

    step, t_prev = 0.05, 0.05
    d_prev = dy(t_prev)
    while t_prev < 60:
        t_next = t_prev + step
        d_next = dy(t_next)
        if d_prev * d_next <= 0:
            with mpmath.workdps(_DPS):
                tp = mpmath.findroot(dy, (t_prev, t_next), solver="anderson")
            return float(tp), float(1 - _ml(gamma, 1.0, -mpmath.mpf(tp) ** gamma))
        t_prev, d_prev = t_next, d_next
    raise RuntimeError(f"no peak found for gamma={gamma} before t = 60/wc")  # pragma: no cover
