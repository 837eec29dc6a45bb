r"""One measurement of a loop, its report: :func:`measure` returns a :class:`LoopReport`.

A chapter, a design or an explorer that needs a loop's numbers asks this module, so that
every number of the book comes from one place and one definition:

* crossover :math:`\omega_{gc}`, phase margin, phase slope at crossover and the flat
  band (:mod:`fotools.isodamping`, exact frequency response, continuous phase);
* the step response's overshoot as the **supremum** of the response: with an exact dead
  time :math:`\tau` the response jumps or has a kink at :math:`t = n\tau`, and its peak
  can be a left limit :math:`y(n\tau^-)`, the value just after a jump, or a cusp, which
  the largest sample of a grid misses (:func:`step_peak`);
* over a set of gains, the overshoot at each gain, the spread over the stable ones and
  the gains at which the closed loop is unstable.

Which engine steps the loop is decided by the loop, not by the caller: a rational loop
(with or without an exact delay) is marched by :func:`fotools.simulate.closed_loop_steps`, which
carries both limits at every sample; a loop with fractional factors is inverted exactly by
:func:`fotools.timeresponse.fractional_step`, evaluated also at every multiple :math:`n\tau` of the
delay, where its delay series' n-th term starts at :math:`(KL(\infty))^n`: the left limit
is the value there less that term, exactly (the other terms are continuous there). An
interior peak is then refined between its neighbouring samples (three passes of 21 points
of the exact response, each a tenth as wide as the one before, or a parabola through the
marched samples).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _validate as _v
from .isodamping import (
    FlatBand,
    flat_band,
    gain_crossover,
    phase_margin_deg,
    phase_slope_deg_per_decade,
    simulation_horizon,
)
from .loops import Loop, as_loop
from .matignon import loop_stable
from .simulate import closed_loop_steps
from .stability import MarginalGain, marginal_gain
from .timeresponse import fractional_step

__all__ = ["LoopReport", "StepPeak", "measure", "step_peak"]

#: how a peak is reached, :attr:`StepPeak.kind`
PEAK_KINDS = ("interior", "left limit", "jump", "cusp", "none")
#: the crossover search range of :func:`measure`, rad/s (the case studies' range)
W_RANGE = (1e-7, 1e4)
#: the flat band's default tolerance, degrees (the case studies' :data:`CASE_FLAT_TOL_DEG`)
TOL_DEG = 5.0
_N_FRACTIONAL = 500  # grid points of an exact (fractional) step response (then refined)
_N_MARCHED = 20000  # steps of a marched (rational) step response
_ZOOMS, _ZOOM_POINTS = 3, 21  # refining an exact peak: the bracket shrinks 10-fold a pass
T_MAX_S = 1e6  # the longest horizon, s (fractional_step's)
_MAX_MULTIPLES = 10_000  # multiples of the delay in the horizon (each is a sample)


@dataclass(frozen=True)
class StepPeak:
    """The supremum of a closed-loop unit-step response, and where it is reached."""

    overshoot_pct: float
    """``100 (sup y - y_final)/|y_final|``, at least 0 (float)."""
    peak_time: float
    """Where the supremum is reached, s; for a left limit, the jump's time (NaN: none)."""
    kind: str
    """``"interior"``, ``"left limit"`` (just before a jump at a multiple of the delay),
    ``"jump"`` (just after one), ``"cusp"`` (at a multiple of the delay where the
    response is continuous but not smooth) or ``"none"`` (no overshoot) (str)."""
    final_value: float
    """The exact closed-loop DC gain ``K L(0)/(1 + K L(0))`` (1 with an integrator)."""
    method: str
    """The engine: ``"delay line"`` (rational loops) or ``fractional_step``'s method."""


@dataclass(frozen=True)
class LoopReport:
    """A loop's numbers at the gain ``K`` (and over ``gains``), from :func:`measure`.

    Frequencies are in rad/s, angles in degrees, overshoots in percent of the final value
    and spreads in percentage points.
    """

    K: float
    """The loop gain measured (float)."""
    wgc: float
    """First gain crossover of ``K L`` in :data:`W_RANGE` (float)."""
    pm_deg: float
    """Phase margin at ``wgc`` (float)."""
    slope_deg_per_decade: float
    """Phase slope at ``wgc``: 0 is the iso-damping condition (float)."""
    flat: FlatBand
    """The flat band around ``wgc`` (its ``clipped`` says "at least") (FlatBand)."""
    stable: bool
    """Whether the closed loop at ``K`` is stable (bool)."""
    marginal: MarginalGain | None
    """The marginal gain of the loop (relative to gain 1) with its limit kind, for a
    rational loop with or without an exact delay; None for a loop with fractional
    factors (MarginalGain or None)."""
    step: StepPeak | None
    """The step response's supremum at ``K`` (None when unstable) (StepPeak or None)."""
    t_final: float
    """Horizon of the step responses, s (float)."""
    gains: tuple = ()
    """The gains of the sweep (tuple of float; empty without ``gains``)."""
    overshoots_pct: tuple = ()
    """Overshoot per gain (NaN where unstable) (tuple of float)."""
    peaks: tuple = ()
    """The :class:`StepPeak` per gain (None where unstable) (tuple)."""
    unstable_gains: tuple = ()
    """The gains of the sweep at which the closed loop is unstable (tuple of float)."""

    @property
    def spread_pct(self) -> float:
        """max - min of the overshoot over the stable gains of the sweep (NaN: none)."""
        good = [x for x in self.overshoots_pct if not math.isnan(x)]
        return float(max(good) - min(good)) if good else math.nan

    def _repr_markdown_(self) -> str:
        """The report as a table of its numbers (what a notebook shows for a report)."""
        rows = [("loop gain K", f"{self.K:.4g}"),
                ("gain crossover (rad/s)", f"{self.wgc:.4g}"),
                ("phase margin (deg)", f"{self.pm_deg:.2f}"),
                ("phase slope at crossover (deg/decade)", f"{self.slope_deg_per_decade:.3g}"),
                (f"flat band (±{self.flat.tol_deg:g} deg)", self.flat.width_text()),
                ("closed loop", "stable" if self.stable else "unstable")]
        if self.marginal is not None:
            rows.append(("marginal gain", f"{self.marginal.K_m:.4g}"))
        if self.step is not None:
            rows.append(("step overshoot (%)", f"{self.step.overshoot_pct:.2f} ({self.step.kind})"))
        if self.gains:
            rows.append((f"overshoot spread over {min(self.gains):g}x-{max(self.gains):g}x "
                         "(points)", f"{self.spread_pct:.2f}"))
            if self.unstable_gains:
                rows.append(("unstable at", ", ".join(f"{g:g}" for g in self.unstable_gains)))
        return "\n".join(["| quantity | value |", "| --- | --- |"]
                         + [f"| {k} | {v} |" for k, v in rows])

    def values(self) -> dict[str, float]:
        """The report's numbers by name, each finite (a word where a number is not), for
        one glue call in a chapter: ``glue("dc_pi_", report.values())``
        (:func:`fotools.paper.book.glue`).

        Examples
        --------
        >>> import control as ct
        >>> v = measure(ct.tf([1], [1, 1, 0]), K=1.0).values()
        >>> {k: round(v[k], 3) for k in ("wgc", "pm_deg", "overshoot_pct")}
        {'wgc': 0.786, 'pm_deg': 51.827, 'overshoot_pct': 16.303}
        >>> v["K_m_text"]
        'infinite (no gain destabilises the loop)'
        """
        out = {"K": self.K, "wgc": self.wgc, "pm_deg": self.pm_deg,
               "slope_deg_per_decade": self.slope_deg_per_decade,
               "flat_decades": self.flat.width_decades, "flat_low": self.flat.w_low,
               "flat_high": self.flat.w_high, "flat_text": self.flat.width_text()}
        if self.step is not None:
            out.update(overshoot_pct=self.step.overshoot_pct, peak_time=self.step.peak_time)
        if self.marginal is not None:
            if math.isfinite(self.marginal.K_m):
                out["K_m"] = self.marginal.K_m
            out["K_m_text"] = f"{self.marginal.K_m:.4g}" if math.isfinite(self.marginal.K_m) \
                else "infinite (no gain destabilises the loop)"
        if self.gains and not math.isnan(self.spread_pct):
            out["spread_pct"] = self.spread_pct
        return out


def measure(loop, *, K=1.0, gains=None, tol_deg=TOL_DEG, t_final=None) -> LoopReport:
    r"""Measure a loop: crossover, margins, flat band and the true step overshoot.

    Parameters
    ----------
    loop : Loop, control.TransferFunction, control.StateSpace or DeadTimePlant
        The open loop :math:`L` (any loop :func:`fotools.as_loop` takes); fractional
        factors and the delay are kept exact.
    K : float, optional
        The gain at which the loop is measured (:math:`K L`), > 0.
    gains : array_like, optional
        Gains of a sweep (absolute, > 0, at most 200): the overshoot at each, their
        spread over the stable ones and the unstable gains.
    tol_deg : float, optional
        Tolerance of the flat band, degrees, > 0.
    t_final : float, optional
        Horizon of the step responses, s, at most :data:`T_MAX_S`; default
        :func:`fotools.isodamping.simulation_horizon` of the crossover and delay.

    Returns
    -------
    LoopReport

    Raises
    ------
    ValueError
        For a bad ``K``, ``gains``, ``tol_deg`` or ``t_final``, or a loop that does not
        cross over in :data:`W_RANGE` at ``K``.
    TypeError
        If ``loop`` is not a loop.

    See Also
    --------
    step_peak : the supremum of one step response.
    fotools.isodamping.flat_band : the flat band.

    Notes
    -----
    The overshoot is the supremum of the exact response (:func:`step_peak`), never the
    largest sample of a grid: at a jump of the response (a biproper loop with an exact
    delay) the peak can be the left limit :math:`y(n\tau^-)`. A gain is unstable where the
    argument principle (:func:`fotools.matignon.loop_stable`) finds closed-loop poles in the right
    half-plane, or cannot decide because the loop is neutral (a biproper delay loop
    whose chain of roots reaches the axis).

    Examples
    --------
    The loop :math:`1/(s(s + 1))`: :math:`\zeta = 0.5` at :math:`K = 1`, an overshoot of
    :math:`100 e^{-\pi\zeta/\sqrt{1 - \zeta^2}}` = 16.303 %.

    >>> import control as ct
    >>> r = measure(ct.tf([1], [1, 1, 0]), gains=[1.0, 4.0])
    >>> round(r.step.overshoot_pct, 3), r.step.kind
    (16.303, 'interior')
    >>> [round(x, 2) for x in r.overshoots_pct], round(r.spread_pct, 2)
    ([16.3, 44.43], 28.13)
    """
    loop = as_loop(loop, "loop")
    loop.high_frequency_gain()  # refuses an improper loop, by name
    K = _v.positive(K, "K")
    tol = _v.positive(tol_deg, "tol_deg")
    sweep = _gains(gains)
    scaled = loop.scaled(K)
    crossings = gain_crossover(scaled, w_range=W_RANGE)
    if crossings.size == 0:
        raise ValueError(f"loop has no gain crossover in {W_RANGE} rad/s at K = {_v.show(K)}")
    wgc = float(crossings[0])
    horizon = simulation_horizon(wgc, loop.delay) if t_final is None else _horizon(t_final)
    marginal = _marginal(loop)
    rows = {g: _step_or_none(loop, g, horizon) for g in {K, *sweep}}
    return LoopReport(
        K=K, wgc=wgc, pm_deg=float(phase_margin_deg(scaled, wgc)),
        slope_deg_per_decade=float(phase_slope_deg_per_decade(scaled, wgc)[0]),
        flat=flat_band(scaled, wgc, tol), stable=rows[K] is not None, marginal=marginal,
        step=rows[K], t_final=horizon, gains=sweep,
        overshoots_pct=tuple(math.nan if rows[g] is None else rows[g].overshoot_pct
                             for g in sweep),
        peaks=tuple(rows[g] for g in sweep),
        unstable_gains=tuple(g for g in sweep if rows[g] is None))


def step_peak(loop, *, K=1.0, t_final) -> StepPeak:
    r"""The supremum of the closed-loop unit-step response of :math:`KL/(1 + KL)`.

    Parameters
    ----------
    loop : Loop, control.TransferFunction, control.StateSpace or DeadTimePlant
        The open loop; fractional factors and the delay are kept exact.
    K : float, optional
        Loop gain, > 0.
    t_final : float
        Horizon in s, > 0 and at most :data:`T_MAX_S`: the supremum over
        :math:`0 \le t \le` ``t_final``.

    Returns
    -------
    StepPeak

    Raises
    ------
    ValueError
        If the closed loop is unstable at ``K`` (its response has no supremum), or for a
        bad ``K`` or ``t_final``.

    See Also
    --------
    measure : every number of a loop, this one included.

    Notes
    -----
    Candidates are the samples of the exact response (both limits at every multiple
    of the delay); the largest is refined where it is interior. A rational loop is
    marched with the delay held exactly (:func:`fotools.simulate.closed_loop_steps`, second order
    in the step, 20,000 steps over the horizon); a fractional one is inverted
    (:func:`fotools.timeresponse.fractional_step`, estimated error about 1e-6 or better).

    Examples
    --------
    An integrator with delay, :math:`y' = 1 - y(t - 1)`: :math:`y(t) = t - 1` on
    :math:`[1, 2]`, then :math:`y = t - 1 - (t - 2)^2/2` on :math:`[2, 3]`, whose peak
    :math:`y(3) = 1.5` sits at a kink of the response.

    >>> import control as ct, fotools as fo
    >>> p = step_peak(fo.fractional.exact_loop(ct.tf([1], [1, 0]), delay=1.0), t_final=5.0)
    >>> round(p.overshoot_pct, 6), p.peak_time, p.kind
    (50.0, 3.0, 'cusp')
    """
    loop = as_loop(loop, "loop")
    loop.high_frequency_gain()  # refuses an improper loop, by name
    K = _v.positive(K, "K")
    t_final = _horizon(t_final)
    peak = _step_or_none(loop, K, t_final)
    if peak is None:
        raise ValueError(f"the closed loop is unstable at K = {_v.show(K)}: its step response "
                         "grows without bound and has no overshoot")
    return peak


# -- private helpers ---------------------------------------------------------


def _horizon(t_final) -> float:
    t_final = _v.positive(t_final, "t_final")
    if t_final > T_MAX_S:
        raise ValueError(f"t_final must be at most {T_MAX_S:g} s, got {_v.show(t_final)}")
    return t_final


def _gains(gains) -> tuple:
    if gains is None:
        return ()
    arr = _v.real_array(gains, "gains", what="a 1-D sequence of gains > 0")
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"gains must be a 1-D sequence of gains > 0, got {gains!r}")
    if arr.size > 200:
        raise ValueError(f"gains may hold at most 200 gains, got {arr.size}")
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(f"gains must be finite and > 0, got {arr.tolist()}")
    return tuple(float(g) for g in arr)


def _rational(loop: Loop):
    """``(rational part, delay)`` of a loop without factors, else None."""
    if not loop.factors:
        return loop.rational, float(loop.delay)
    return None


def _marginal(loop: Loop) -> MarginalGain | None:
    rational = _rational(loop)
    if rational is None:
        return None
    system, delay = rational
    return marginal_gain(system, delay=delay if delay else None)


def _stable(loop: Loop, K: float) -> bool:
    try:
        return loop_stable(loop, K=K).stable
    except ValueError:  # neutral: the argument principle cannot close its contour
        return False


def _final_value(loop: Loop, K: float) -> float:
    """The closed-loop DC gain: 1 when L grows without bound as w -> 0 (an integrator,
    integer or fractional), else K L(0)/(1 + K L(0))."""
    l_a, l_b = loop.response(np.array([1e-10, 1e-12]))
    if abs(l_b) > 1e3 and abs(l_b) > 3.0 * abs(l_a):  # |L| still growing two decades down
        return 1.0
    return float((K * l_b / (1.0 + K * l_b)).real)


def _step_or_none(loop: Loop, K: float, t_final: float) -> StepPeak | None:
    """The supremum at K, or None when the closed loop is unstable."""
    if loop.delay and t_final / loop.delay > _MAX_MULTIPLES:
        raise ValueError(f"loop.delay must be at least t_final/{_MAX_MULTIPLES} = "
                         f"{_v.show(t_final / _MAX_MULTIPLES)} s (the response may change at "
                         f"every multiple of it), got {_v.show(loop.delay)} s")
    rational = _rational(loop)
    if rational is not None:
        return _marched_peak(loop, K, t_final)
    if not _stable(loop, K):
        return None
    return _exact_peak(loop, K, t_final)


def _marched_peak(loop: Loop, K, t_final) -> StepPeak | None:
    system, delay = loop.rational, float(loop.delay)
    dt = t_final / _N_MARCHED
    if delay:
        dt = delay / max(1, math.ceil(delay / dt))
    sweep = closed_loop_steps(system, [K], delay=delay, t_final=t_final, dt=dt, warn=False)
    if not sweep.stable[0]:
        return None
    t, y, yl = sweep.t, sweep.y[0], sweep.y_left[0]
    m = sweep.delay_steps
    yf = _final_value(loop, K)
    at_delay = (np.arange(t.size) % m == 0) if m else np.zeros(t.size, bool)
    at_delay[0] = False  # at t = 0 the left limit is the rest before the step
    t = np.where(at_delay, np.arange(t.size) // max(m, 1) * delay, t)  # n tau exactly
    return _classify(t, y, yl, at_delay, yf, "delay line", refine=_parabola(t, y, at_delay))


def _exact_peak(loop: Loop, K, t_final) -> StepPeak:
    tau = float(loop.delay)
    grid = np.linspace(0.0, t_final, _N_FRACTIONAL)
    multiples = tau * np.arange(1, int(t_final / tau) + 1) if tau > 0 else np.array([])
    t = np.unique(np.concatenate([grid, multiples]))
    res = fractional_step(loop, K=K, t=t)
    y, yl, noise = res.y, res.y.copy(), res.error.copy()
    if multiples.size:  # at n tau the delay series' n-th term starts at (K L(inf))^n
        where = np.searchsorted(t, multiples)
        yl[where] = y[where] - loop.delay_jumps(K, np.round(multiples / tau))
    at_delay = np.isin(t, multiples)
    yf = _final_value(loop, K)
    sgn = 1.0 if yf > 0 else -1.0

    def refine(k):  # zoom in on the exact response between the neighbours, inside the
        lo, hi = t[max(k - 1, 0)], t[min(k + 1, t.size - 1)]  # segment of the delay
        if tau > 0:
            n = math.floor(t[k] / tau)
            lo, hi = max(lo, n * tau), min(hi, (n + 1) * tau)
        for _ in range(_ZOOMS):  # each pass: _ZOOM_POINTS points, in one inversion
            x = np.linspace(lo, hi, _ZOOM_POINTS)
            v = sgn * fractional_step(loop, K=K, t=x).y
            j = int(np.argmax(v))
            lo, hi = x[max(j - 1, 0)], x[min(j + 1, x.size - 1)]
        return float(x[j]), float(sgn * v[j])

    return _classify(t, y, yl, at_delay, yf, res.method, refine=refine, noise=10.0 * noise)


def _parabola(t, y, at_delay):
    def refine(k):  # the vertex of the parabola through three marched samples
        if k == 0 or k == t.size - 1 or at_delay[k - 1] or at_delay[k + 1]:
            return float(t[k]), float(y[k])  # beside a kink: the sample (dt is small)
        y0, y1, y2 = y[k - 1], y[k], y[k + 1]
        den = y0 - 2.0 * y1 + y2
        if den >= 0:
            return float(t[k]), float(y1)
        x = 0.5 * (y0 - y2) / den
        return float(t[k] + x * (t[k + 1] - t[k])), float(y1 - 0.25 * (y0 - y2) * x)
    return refine


def _classify(t, y, yl, at_delay, yf, method, *, refine, noise=0.0) -> StepPeak:
    """The supremum among the samples' two limits; ``noise`` (per sample, or 0 for a
    march whose limits are exact) is how far apart the limits may be without a jump."""
    sgn = 1.0 if yf > 0 else -1.0
    right, left = sgn * y, sgn * yl
    jump = np.abs(right - left) > noise + 1e-12 * abs(yf)
    k_r, k_l = int(np.argmax(right)), int(np.argmax(left))
    if left[k_l] > right[k_r] and at_delay[k_l] and jump[k_l]:
        t_peak, value, kind = float(t[k_l]), float(left[k_l]), "left limit"
    else:
        k = k_r
        if at_delay[k]:
            kind = "jump" if jump[k] and right[k] > left[k] else "cusp"
            t_peak, value = float(t[k]), float(right[k])
        else:  # refined where the response is smooth: inside its segment of the delay
            t_peak, raw = refine(k)
            value, kind = max(sgn * raw, float(right[k])), "interior"
    over = 100.0 * (value - abs(yf)) / abs(yf)
    if over < 1e-9:
        return StepPeak(0.0, math.nan, "none", float(yf), method)
    return StepPeak(float(over), t_peak, kind, float(yf), method)
