r"""Iso-damping metrics: phase slope, flat band, gain crossover, overshoot spread.

A loop is iso-damped when its phase is flat around the gain crossover
(:math:`d\angle L/d\ln\omega = 0` at :math:`\omega_{gc}`), so that the phase
margin, and with it the step overshoot, does not change with the loop gain.
This module measures both sides of that claim:

* frequency domain, from the *exact* response (rational part, fractional
  factors, dead time): :func:`phase_slope` (analytic), :func:`gain_crossover`,
  :func:`phase_margin_deg`, :func:`flat_band`;
* time domain: :func:`overshoot_spread` runs step responses over a range of
  gains with the dead time held exactly (:func:`fotools.simulate.closed_loop_step`).
  A fractional factor cannot be simulated as it is:
  :func:`fotools.realisation.realise` replaces each factor :math:`K(s + a)^q`
  by a Carlson approximant of stated order and reports the error of the
  realised loop against the exact one over a stated band, so the time
  response always says which rational model produced it.

Units: ``phase_slope`` is in rad per neper (per unit of :math:`\ln\omega`);
:func:`phase_slope_deg_per_decade` gives degrees per decade.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import control as ct
import numpy as np
from scipy.optimize import brentq

from . import _validate as _v
from ._statespace import dc_gain
from .loops import Loop, as_loop
from .realisation import Realisation, realise
from .simulate import closed_loop_steps

__all__ = [
    "phase_slope",
    "phase_slope_deg_per_decade",
    "gain_crossover",
    "phase_margin_deg",
    "flat_band",
    "FlatBand",
    "step_metrics",
    "StepMetrics",
    "overshoot_spread",
    "OvershootSpread",
    "FLAT_SLOPE_DEG_PER_DECADE",
    "ISO_SPREAD_PCT",
    "PAPER_GAINS",
    "WIDE_GAINS",
    "simulation_horizon",
]

_DEG_PER_DECADE = 180.0 / math.pi * math.log(10.0)  # rad/neper -> deg/decade

FLAT_SLOPE_DEG_PER_DECADE = 10.0
"""Largest phase slope at crossover (degrees per decade, in magnitude) that the book
calls flat: the ledger's rule, and :mod:`fotools.paper.robustness`'s."""
ISO_SPREAD_PCT = 2.0
"""Largest overshoot spread (percentage points) that the book calls iso-damped."""
#: Gain multipliers of the paper's "20 %" range (Fig. 4): 0.8x to 1.2x, 21 values.
PAPER_GAINS = tuple(float(x) for x in np.round(np.linspace(0.8, 1.2, 21), 12))
#: The wider range: 0.5x to 2x, 21 values spaced evenly on a log scale.
WIDE_GAINS = tuple(float(x) for x in np.round(np.geomspace(0.5, 2.0, 21), 12))


def simulation_horizon(wgc, delay=0.0) -> float:
    """Step-response horizon in s for a loop crossing over at ``wgc`` rad/s.

    ``60/wgc`` (some ten periods of the crossover), at least 20 dead times, rounded up
    to one significant digit: the horizon of the case studies, the designer and the
    robustness checks, so that their overshoot spreads compare.

    Parameters
    ----------
    wgc : float
        Gain crossover in rad/s, > 0.
    delay : float, optional
        Dead time in s, >= 0.

    Returns
    -------
    float

    Examples
    --------
    >>> simulation_horizon(0.265)               # 60/0.265 = 226 s
    300.0
    >>> simulation_horizon(1.033, delay=1.0)    # 60/1.033 = 58 s > 20 s
    60.0
    >>> simulation_horizon(10.0, delay=1.0)     # 20 dead times
    20.0
    """
    wgc = _v.positive(wgc, "wgc")
    delay = _v.nonnegative(delay, "delay")
    t = max(60.0 / wgc, 20.0 * delay)
    if not math.isfinite(t) or t <= 0:
        raise ValueError(f"wgc = {_v.show(wgc)} rad/s and delay = {_v.show(delay)} s give no "
                         "finite horizon")
    unit = 10.0 ** math.floor(math.log10(t))
    return float(math.ceil(t / unit) * unit)


def phase_slope(L: Loop | ct.TransferFunction | ct.StateSpace, w):
    r"""Phase slope :math:`d\angle L(j\omega)/d\ln\omega` in rad per neper.

    Parameters
    ----------
    L : Loop, control.TransferFunction or control.StateSpace
        The open loop (any :class:`fotools.loops.Loop`; a rational system is read as
        the loop it is).
    w : float or array_like
        Frequencies in rad/s, > 0.

    Returns
    -------
    numpy.ndarray
        The slope at each frequency, from the analytic logarithmic derivative
        (:math:`\mathrm{Im}\, d\ln L/d\ln\omega`), no finite differences.

    See Also
    --------
    phase_slope_deg_per_decade : the same slope in degrees per decade.
    flat_band : the band around crossover where the phase stays flat.

    Notes
    -----
    Flat phase at the gain crossover is the iso-damping condition of the
    paper (abstract, Section I). A dead time :math:`e^{-s\tau}` contributes
    :math:`-\omega\tau`; :math:`s^q` contributes 0.

    Examples
    --------
    >>> import control as ct
    >>> round(float(phase_slope(ct.tf([1], [1, 1]), 1.0)[0]), 6)  # -w/(1+w^2) at w = 1
    -0.5
    """
    loop, w = as_loop(L), _v.omega(w, "w")
    _in_range(loop, w, "w")
    return np.imag(loop.log_derivative(w))


def phase_slope_deg_per_decade(L: Loop | ct.TransferFunction | ct.StateSpace, w):
    """Phase slope in degrees per decade (:func:`phase_slope` times 180 ln10 / pi).

    See Also
    --------
    phase_slope : the same slope in rad per neper.
    flat_band : the band where the phase stays flat.

    Examples
    --------
    >>> import fotools as fo
    >>> L = fo.fractional.exact_loop(delay=1.0)                   # e^{-s}: slope -w rad/neper
    >>> round(float(phase_slope_deg_per_decade(L, 1.0)[0]), 3)
    -131.928
    """
    return phase_slope(L, w) * _DEG_PER_DECADE


def gain_crossover(L: Loop | ct.TransferFunction | ct.StateSpace, *, w_range=(1e-4, 1e4),
                   points_per_decade=200):
    """All gain crossover frequencies (:math:`|L(j\\omega)| = 1`) inside ``w_range``.

    Parameters
    ----------
    L : Loop, control.TransferFunction or control.StateSpace
        Open loop.
    w_range : (float, float), optional
        Search interval in rad/s, at most 30 decades wide.
    points_per_decade : int, optional
        Density of the scan that brackets each crossing (refined by Brent's
        method to machine precision); at most 10**6 scan points in all (the
        limit is checked before the grid is allocated).

    Returns
    -------
    numpy.ndarray
        Crossover frequencies in rad/s, ascending (empty if none); the
        first is ``gain_crossover(L)[0]``.

    See Also
    --------
    phase_margin_deg : the phase margin at a crossover.
    flat_band : the flat band around it.

    Examples
    --------
    >>> import control as ct
    >>> [round(float(w), 6) for w in gain_crossover(ct.tf([2], [1, 0]))]
    [2.0]
    """
    loop = as_loop(L)
    lo, hi = _v.w_range(w_range)
    ppd = _v.integer(points_per_decade, "points_per_decade", minimum=10, maximum=_MAX_SCAN_POINTS)
    _in_range(loop, np.array([lo, hi]), "w_range")
    x = np.linspace(math.log(lo), math.log(hi), _scan_size(ppd, lo, hi))

    def f(lnw):
        return np.log(loop.magnitude(np.exp(lnw)))

    g = f(x)
    idx = np.nonzero(np.sign(g[:-1]) * np.sign(g[1:]) <= 0)[0]
    out = []
    for i in idx:
        if g[i] == 0:
            out.append(math.exp(x[i]))
        elif g[i + 1] != 0:
            out.append(math.exp(brentq(lambda v: float(f(v)[0]), x[i], x[i + 1], xtol=1e-14)))
    return np.unique(np.array(out, dtype=float))


def phase_margin_deg(L: Loop | ct.TransferFunction | ct.StateSpace, wgc):
    """Phase margin :math:`180 + \\angle L(j\\omega_{gc})` in degrees, from the continuous phase.

    See Also
    --------
    gain_crossover : the crossovers to read it at.
    phase_slope_deg_per_decade : how fast the phase changes there.

    Examples
    --------
    >>> import fotools as fo
    >>> L = fo.fractional.exact_loop(fo.FractionalFactor(-1.5))     # s^-1.5: -135 deg everywhere
    >>> round(float(phase_margin_deg(L, 1.0)), 6)
    45.0
    """
    w = _v.positive(wgc, "wgc")
    loop = as_loop(L)
    _in_range(loop, np.array([w]), "wgc")
    return float(180.0 + loop.phase_deg(np.array([w]))[0])


class FlatBand(NamedTuple):
    """The interval around ``wgc`` where the phase stays within ``tol_deg``."""

    w_low: float
    w_high: float
    width_decades: float
    phase_deg: float
    tol_deg: float
    clipped: bool

    def width_text(self, *, digits: int = 2) -> str:
        """The width in words, "at least ..." when the search range clipped the band.

        Parameters
        ----------
        digits : int, optional
            Significant digits of the width (default 2).

        Examples
        --------
        >>> FlatBand(0.1, 10.0, 2.0, -90.0, 2.0, False).width_text()
        '2.0 decades'
        >>> FlatBand(1e-4, 4.35, 4.64, -90.0, 5.0, True).width_text()
        'at least 4.6 decades'
        """
        digits = _v.integer(digits, "digits", minimum=1, maximum=15)
        width = f"{self.width_decades:#.{digits}g}".rstrip(".")
        return ("at least " if self.clipped else "") + f"{width} decades"


FlatBand.w_low.__doc__ = 'Ends of the band in rad/s (float).'
FlatBand.w_high.__doc__ = 'Ends of the band in rad/s (float).'
FlatBand.width_decades.__doc__ = r":math:`\log_{10}(w_{high}/w_{low})` (float)."
FlatBand.phase_deg.__doc__ = 'Phase at ``wgc`` in degrees (float).'
FlatBand.tol_deg.__doc__ = 'The tolerance used (float).'
FlatBand.clipped.__doc__ = (
    'True if the band reached an end of the search range (then it is at least this '
    'wide) (bool).'
)


def flat_band(L: Loop | ct.TransferFunction | ct.StateSpace, wgc, tol_deg, *, decades=4.0,
              points_per_decade=400) -> FlatBand:
    r"""The widest interval around ``wgc`` where the phase stays within ``tol_deg``.

    Parameters
    ----------
    L : Loop, control.TransferFunction or control.StateSpace
        Open loop.
    wgc : float
        Centre frequency in rad/s (normally the gain crossover).
    tol_deg : float
        Allowed deviation of the continuous phase from its value at ``wgc``,
        in degrees, > 0.
    decades : float, optional
        Search at most this many decades on each side (at most 15).
    points_per_decade : int, optional
        Scan density; each edge is refined by Brent's method. With
        ``decades`` it may give at most 10**6 scan points.

    Returns
    -------
    FlatBand

    See Also
    --------
    phase_slope : the phase slope at crossover.
    gain_crossover : where the loop crosses over.

    Notes
    -----
    This makes the paper's "flat phase about a wide range of frequency"
    (Section I, II-C) a number: the band is the connected set of
    frequencies containing ``wgc`` with :math:`|\angle L(j\omega) -
    \angle L(j\omega_{gc})| \le` ``tol_deg``.

    Examples
    --------
    >>> import control as ct
    >>> fb = flat_band(ct.tf([1], [1, 1]), 1.0, 5.0)   # -atan(w) within 5 deg of -45
    >>> round(fb.w_low, 4), round(fb.w_high, 4)      # tan(40 deg), tan(50 deg)
    (0.8391, 1.1918)
    """
    loop = as_loop(L)
    wgc = _v.positive(wgc, "wgc")
    tol = _v.positive(tol_deg, "tol_deg")
    decades = _v.positive(decades, "decades")
    ppd = _v.integer(points_per_decade, "points_per_decade", minimum=10, maximum=_MAX_SCAN_POINTS)
    _v.at_most(decades, "decades", _v.MAX_DECADES / 2, " on each side")
    if not 1e-300 < wgc * 10.0 ** -decades and wgc * 10.0**decades < 1e300:
        raise ValueError(f"wgc = {_v.show(wgc)} rad/s with decades = {_v.show(decades)} leaves "
                         "floating point; narrow decades")
    _scan_size(ppd, 1.0, 10.0**decades)
    _in_range(loop, np.array([wgc * 10.0**decades, wgc * 10.0**-decades]), "wgc")
    phi0 = float(loop.phase_deg(np.array([wgc]))[0])

    def excess(lnw):
        return float(abs(loop.phase_deg(np.array([math.exp(lnw)]))[0] - phi0) - tol)

    n = int(math.ceil(ppd * decades))
    edges, clipped = [], False
    for sign in (-1.0, 1.0):
        x = math.log(wgc) + sign * np.linspace(0.0, decades * math.log(10.0), n + 1)
        dev = np.abs(loop.phase_deg(np.exp(x)) - phi0) - tol
        out = np.nonzero(dev > 0)[0]
        if out.size == 0:
            edges.append(math.exp(x[-1]))
            clipped = True
        else:
            k = out[0]
            a, b = sorted((x[k - 1], x[k]))
            edges.append(math.exp(brentq(excess, a, b, xtol=1e-13)))
    w_low, w_high = edges
    return FlatBand(w_low, w_high, math.log10(w_high / w_low), phi0, tol, clipped)


class StepMetrics(NamedTuple):
    """Overshoot (%), 2 % settling time (s) and peak time (s) of one step response."""

    overshoot_pct: float
    settling_time: float
    peak_time: float
    final_value: float


def step_metrics(t, y, final_value, *, settle_tol=0.02, y_left=None) -> StepMetrics:
    """Overshoot, settling time and peak time of a sampled step response.

    Parameters
    ----------
    t, y : array_like
        Sample times (s, strictly increasing) and output: 1-D, finite, of
        the same length (at least 2). A response that turns NaN or infinite
        (a diverging simulation) is refused, not measured.
    final_value : float
        Steady-state value (not read from the tail of ``y``), not 0.
    settle_tol : float, optional
        Settling band as a fraction of ``final_value`` (0.02 = 2 %), in
        (0, 1].
    y_left : array_like, optional
        Left limits of the output at the samples (``StepResult.y_left``).
        A response with jumps can peak just *before* a jump; with
        ``y_left`` the peak and the settling test use both limits, so the
        peak is exact instead of one sample late.

    Returns
    -------
    StepMetrics
        Overshoot is :math:`100 (\\max y - y_\\infty)/|y_\\infty|`, at least 0,
        measured in the direction of the step (for :math:`y_\\infty < 0`, of
        :math:`-y`); the settling time is the first sample after which ``y``
        stays within the band (NaN if it leaves it at the last sample); the peak
        time is the time of the maximum, NaN when there is no overshoot.

    See Also
    --------
    overshoot_spread : the same metrics over a gain sweep.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 10, 10001)
    >>> m = step_metrics(t, 1 - np.exp(-t), 1.0)
    >>> m.overshoot_pct, round(m.settling_time, 2)              # ln 50 = 3.91
    (0.0, 3.91)
    """
    t = _samples(t, "t")
    y = _samples(y, "y", size=t.size)
    if np.any(np.diff(t) <= 0):
        raise ValueError("t must be strictly increasing")
    yf = _v.nonzero(final_value, "final_value")
    tol = _v.in_range(settle_tol, "settle_tol", 1e-12, 1.0)
    yl = y if y_left is None else _samples(y_left, "y_left", size=t.size)
    sgn = np.sign(yf)
    reach = np.maximum(sgn * y, sgn * yl)  # the larger of the two limits, in the step direction
    k = int(np.argmax(reach))
    over = max(0.0, 100.0 * (reach[k] - abs(yf)) / abs(yf))
    dev = np.maximum(np.abs(y - yf), np.abs(yl - yf))
    dev[0] = abs(y[0] - yf)  # the left limit at t = 0 is the initial rest, not a deviation
    outside = np.nonzero(dev > tol * abs(yf))[0]
    if outside.size == 0:
        ts = float(t[0])
    elif outside[-1] == y.size - 1:
        ts = math.nan
    else:
        ts = float(t[outside[-1] + 1])
    if over < 1e-9:  # rounding noise of a monotone response that reaches its final value
        over = 0.0
    tp = float(t[k]) if over > 0 else math.nan  # no overshoot: no peak
    return StepMetrics(float(over), ts, tp, yf)


@dataclass(frozen=True)
class OvershootSpread:
    """Step-response metrics of one loop over a range of gains.

    Attributes
    ----------
    gains : numpy.ndarray
        Loop gains K.
    overshoot_pct, settling_time, peak_time : numpy.ndarray
        Per gain (NaN where the loop is unstable).
    stable : numpy.ndarray
        Per gain.
    spread_pct : float
        max - min of the overshoot over the stable gains (percentage points;
        NaN if fewer than one is stable).
    t_final, dt : float
        Simulation horizon and step (s).
    delay : float
        Dead time (s), exact.
    realisation : Realisation or None
        The rational model used for fractional factors (None if L was
        rational already).
    """

    gains: np.ndarray
    overshoot_pct: np.ndarray
    settling_time: np.ndarray
    peak_time: np.ndarray
    stable: np.ndarray
    spread_pct: float
    t_final: float
    dt: float
    delay: float
    realisation: Realisation | None


def overshoot_spread(L: Loop | Realisation | ct.TransferFunction | ct.StateSpace, gains, *,
                     delay=0.0, t_final, dt=None, n=None, band=None,
                     settle_tol=0.02, warn=True) -> OvershootSpread:
    r"""Overshoot, settling and peak time of :math:`KL e^{-s\tau}` for each gain, and their spread.

    Parameters
    ----------
    L : control.TransferFunction, control.StateSpace, Loop, DeadTimePlant or Realisation
        Open loop. A :class:`~fotools.Loop` with fractional factors is realised with
        :func:`~fotools.realise` (``n`` and ``band`` then required); a loop's own delay
        is used.
    gains : array_like
        Loop gains (e.g. ``np.linspace(0.8, 1.2, 21)`` for the paper's 20 %).
    delay : float, optional
        Dead time in s for a rational ``L`` (must be 0 if L carries one).
    t_final, dt
        As in :func:`fotools.simulate.closed_loop_step`.
    n : int, optional
        Carlson iterations for fractional factors.
    band : (float, float), optional
        Band for the realisation error, rad/s.
    settle_tol : float, optional
        Settling band (0.02 = 2 %).
    warn : bool, optional
        As in :func:`fotools.simulate.closed_loop_step`: ``warn=False`` leaves unstable
        gains to ``stable`` (their overshoot is NaN) without a warning.

    Returns
    -------
    OvershootSpread

    Raises
    ------
    ValueError
        If a delay is given twice, or fractional factors come without ``n``
        and ``band``.

    See Also
    --------
    step_metrics : the metrics of one response.
    fotools.simulate.closed_loop_steps : the responses it reads.

    Notes
    -----
    The final value is the exact closed-loop DC gain :math:`KL(0)/(1+KL(0))`
    (1 for a loop with an integrator), not the tail of the simulation. A
    constant overshoot over the gains is the paper's iso-damping claim
    (Fig. 2 and Fig. 4, "constant overshoot for ... 20 %" gain variation).

    Examples
    --------
    >>> import control as ct
    >>> res = overshoot_spread(ct.tf([1], [1, 1, 0]), [1.0, 4.0], t_final=30.0, dt=0.01)
    >>> [round(float(x), 1) for x in res.overshoot_pct]   # zeta = 0.5, 0.25
    [16.3, 44.4]
    >>> round(res.spread_pct, 1)
    28.1
    """
    warn = _v.flag(warn, "warn")
    real = None
    delay = _v.nonnegative(delay, "delay")
    n = None if n is None else _v.integer(n, "n", minimum=1, maximum=4)  # checked if unused
    band = None if band is None else _v.w_range(band, "band")
    system, own = L, 0.0
    if isinstance(L, Realisation):
        real = L
    elif isinstance(L, ct.TransferFunction | ct.StateSpace):
        _v.nonzero_tf(L, "L")  # SISO, continuous time, not identically 0
    else:
        loop = as_loop(L, "L")
        if not loop.is_rational:
            if n is None or band is None:
                raise ValueError("L has fractional factors: give n (Carlson iterations) and band")
            real = realise(loop, n, band=band)
        else:
            system, own = loop.rational_model("L")
    if real is not None:
        system, own = real.system, real.delay
    if delay and own:
        raise ValueError(f"L already carries its delay ({own} s); got delay={delay}")
    total_delay = own + delay
    sweep = closed_loop_steps(system, gains, delay=total_delay, t_final=t_final, dt=dt,
                              warn=warn)
    l0 = dc_gain(system)
    rows = []
    for K, y, yl, ok in zip(sweep.gains, sweep.y, sweep.y_left, sweep.stable, strict=True):
        if not ok:
            rows.append((math.nan, math.nan, math.nan))
            continue
        yf = 1.0 if math.isinf(l0) else K * l0 / (1.0 + K * l0)
        m = step_metrics(sweep.t, y, yf, settle_tol=settle_tol, y_left=yl)
        rows.append((m.overshoot_pct, m.settling_time, m.peak_time))
    over, ts, tp = (np.array(c) for c in zip(*rows, strict=True))
    good = over[sweep.stable]
    spread = float(good.max() - good.min()) if good.size else math.nan
    return OvershootSpread(sweep.gains, over, ts, tp, sweep.stable, spread,
                           float(t_final), sweep.dt, total_delay, real)


# -- private helpers ---------------------------------------------------------


def _in_range(loop: Loop, w, name):
    """Frequencies where the loop's rational part can be evaluated (named in the error)."""
    rational = getattr(loop, "rational", None)
    if rational is None:  # e.g. the designer's shaped loops, which check their own input
        rational = getattr(getattr(loop, "base", None), "rational", None)
    if isinstance(rational, ct.TransferFunction):
        _v.polyval_range(w, *_v.tf_coefficients(rational, "rational part"), name)


def _samples(x, name, *, size=None):
    """A finite 1-D float array of at least 2 samples (of length ``size`` if given)."""
    arr = _v.real_array(x, name)
    if arr.ndim != 1 or arr.size < 2:
        raise ValueError(f"{name} must be a 1-D array of at least 2 samples, got shape "
                         f"{arr.shape}")
    if size is not None and arr.size != size:
        raise ValueError(f"{name} must have the length of t ({size}), got {arr.size}")
    if not np.all(np.isfinite(arr)):
        k = int(np.argmax(~np.isfinite(arr)))
        raise ValueError(f"{name} must be finite, got {arr[k]} at index {k}")
    return arr


#: Largest scan size of :func:`gain_crossover` and :func:`flat_band`.
_MAX_SCAN_POINTS = 10**6


def _scan_size(ppd, lo, hi) -> int:
    """Points of a log scan at ``ppd`` points per decade, bounded before allocation."""
    n = int(ppd * math.log10(hi / lo)) + 2
    _v.at_most(n, "points_per_decade x decades", _MAX_SCAN_POINTS,
               " grid points; lower points_per_decade or narrow the range")
    return n
