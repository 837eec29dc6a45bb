r"""Does a verdict depend on the approximation? The paper's eq. 21 and eq. 24 claims re-run.

The ledger judges two shaping claims through one rational realisation each:

* **eq. 21** (DC motor): the cascade :math:`s^{0.33}(s+5.8)^{-0.8}(s+58)^{-0.99}`
  makes the loop's phase flat at crossover; Fig. 2 shows iso-damped steps;
* **eq. 24** (dead-time plant): :math:`1/(s^{0.66} + 1)` makes the phase flat
  at crossover; Fig. 4 shows a constant overshoot over a 20 % gain change.

:func:`verdict_robustness` re-runs both verdicts -- *flat* (phase slope at crossover
below :data:`fotools.isodamping.FLAT_SLOPE_DEG_PER_DECADE` in magnitude) and
*iso-damped* (overshoot spread over the paper's gains 0.8x-1.2x below
:data:`fotools.isodamping.ISO_SPREAD_PCT`) -- on

* the exact fractional loop: the analytic phase slope of the exact response,
  and step responses from :func:`fotools.timeresponse.fractional_step` (no
  approximation at all);
* each of the five approximations of :mod:`fotools.approximations`, at two
  orders (:data:`ORDERS`), every fractional operator of the loop replaced by
  it (:func:`realise_loop`).

A verdict is *robust* when every realisation reaches the exact loop's
verdict. :func:`robustness_note` turns the result into the sentence the
ledger prints beside the row.
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np

from .. import _validate as _v
from .._ratio import ratio_error
from ..approximations import APPROXIMATION_METHODS
from ..isodamping import (
    FLAT_SLOPE_DEG_PER_DECADE,
    ISO_SPREAD_PCT,
    PAPER_GAINS,
    WIDE_GAINS,
    gain_crossover,
    overshoot_spread,
    phase_slope_deg_per_decade,
    simulation_horizon,
    step_metrics,
)
from ..loops import Loop, as_loop
from ..realisation import realise
from ..response import stable as stable_at
from ..timeresponse import fractional_step
from . import cases

__all__ = [
    "ORDERS",
    "CLAIMS",
    "RealisedMetrics",
    "Robustness",
    "realise_loop",
    "loop_metrics",
    "verdict_robustness",
    "robustness_note",
]

#: The two orders per method (each method's own ``order``; degree in brackets for q = 2/3):
#: Carlson 1, 2 (2, 10); Oustaloup 1, 3 (3, 7); refined 2, 5 (4, 7); Matsuda 2, 5; CFE 2, 5.
ORDERS = {"carlson": (1, 2), "oustaloup": (1, 3), "refined-oustaloup": (2, 5),
          "matsuda": (2, 5), "cfe": (2, 5)}
#: The claims :func:`verdict_robustness` knows, and the ledger rows they belong to.
CLAIMS = {"eq21": "eq. 21, Fig. 1", "eq24": "eq. 24, Fig. 3"}

_DECADES = 2.0  # each approximant's band: two decades either side of its operating point


class RealisedMetrics(NamedTuple):
    """Iso-damping figures of one realisation (or of the exact loop)."""

    method: str
    order: int
    degree: int
    wgc: float
    slope_deg_per_decade: float
    spread_paper_pct: float
    spread_wide_pct: float
    phase_error_deg: float
    gain_error_db: float
    stable: bool


RealisedMetrics.spread_paper_pct.__doc__ = (
    "Overshoot spread over 0.8x-1.2x gain, percentage points; NaN if the loop is not "
    "asymptotically stable at every gain (float)."
)
RealisedMetrics.spread_wide_pct.__doc__ = (
    "Overshoot spread over 0.5x-2x gain, percentage points; NaN if the loop is not "
    "asymptotically stable at every gain (float)."
)
RealisedMetrics.stable.__doc__ = (
    "Asymptotically stable at every gain of both ranges (False, e.g., when a filter zero at "
    "s = 0 cancels the controller's integrator and leaves a closed-loop mode at 0) (bool)."
)


class Robustness(NamedTuple):
    """A claim's verdicts on the exact loop and on every realisation."""

    claim: str
    exact: RealisedMetrics
    realisations: tuple
    flat_exact: bool
    flat_robust: bool
    iso_exact: bool
    iso_robust: bool


def realise_loop(loop: Loop, *, method, order, wgc) -> Loop:
    r"""Replace every fractional operator of a loop by one approximation.

    Parameters
    ----------
    loop : Loop
        An exact loop (anything :func:`fotools.as_loop` takes): factors
        :math:`K(s+a)^q` are replaced by
        :math:`K H(s + a)`, an offset factor :math:`1/(K(s^q + a))` by
        :math:`1/(K(H(s) + a))`, with :math:`H \approx s^q`.
    method : str
        One of :data:`fotools.approximations.APPROXIMATION_METHODS`.
    order : int
        The method's order.
    wgc : float
        Crossover of the loop, rad/s, in [1e-12, 1e12]: each approximant's band spans two
        decades either side of its operating point :math:`|j\omega_{gc} + a|`.
        Carlson reads q as the nearest fraction with denominator <= 10
        (0.33 as 1/3, 0.66 as 2/3, -0.99 as -1).

    Returns
    -------
    Loop
        The exact rational part and delay, times the realised factors in
        zero-pole form (``.system`` for simulation); :meth:`fotools.Loop.approximated`.

    See Also
    --------
    loop_metrics : the crossover, slope and spreads of the realised loop.
    verdict_robustness : every claim's verdicts over the realisations.

    Examples
    --------
    >>> from fotools.paper import cases
    >>> L = realise_loop(cases.foptd_loop("exact"), method="oustaloup", order=3, wgc=0.7)
    >>> len(L.poles()) - 2, L.delay   # 2N + 1 = 7 poles for 1/(H + 1), and the exact delay
    (7, 1.0)
    """
    wgc = _v.in_range(wgc, "wgc", 1e-12, 1e12, why=" rad/s (the realised poles and zeros "
                      "span two more decades either side, in state space)")
    width = 10.0 ** _DECADES
    loop = as_loop(loop, "loop")
    _v.proper_tf(loop.rational, "loop (its rational part)")
    return realise(loop, order, method=method, band=(wgc / width, wgc * width)).loop


def loop_metrics(loop: Loop, *, gain, method="exact", order=0, n_points=600) -> RealisedMetrics:
    """Crossover, phase slope and overshoot spreads of a loop at a nominal gain.

    Parameters
    ----------
    loop : Loop
        With ``method="exact"`` the exact loop (steps by
        :func:`fotools.timeresponse.fractional_step`); otherwise a rational loop, a realisation
        from :func:`realise_loop` (steps by :func:`fotools.simulate.closed_loop_steps` on its
        rational model, delay exact).
    gain : float
        Nominal loop gain K; the spreads use 0.8x-1.2x and 0.5x-2x of it.
    method, order : str, int
        Labels stored in the result.
    n_points : int, optional
        Time points of the exact step responses.

    Returns
    -------
    RealisedMetrics
        ``phase_error_deg`` and ``gain_error_db`` are 0 here (see :func:`verdict_robustness`).

    See Also
    --------
    realise_loop : the realisation that ``method`` and ``order`` name.
    verdict_robustness : these metrics for each claim's loop.

    Examples
    --------
    >>> from fotools.paper import cases
    >>> L = realise_loop(cases.foptd_loop("exact"), method="cfe", order=5, wgc=0.662)
    >>> m = loop_metrics(L, gain=1.0, method="cfe", order=5)
    >>> round(m.wgc, 3), round(m.slope_deg_per_decade, 1), round(m.spread_paper_pct, 1)
    (0.662, -67.0, 14.4)
    """
    loop = as_loop(loop, "loop")
    gain = _v.positive(gain, "gain")
    if not isinstance(method, str) or method not in ("exact", *APPROXIMATION_METHODS):
        raise ValueError(f"method must be 'exact' or one of {APPROXIMATION_METHODS}, "
                         f"got {method!r}")
    order = _v.integer(order, "order", minimum=0)
    n_points = _v.integer(n_points, "n_points", minimum=50, maximum=20000)
    if method != "exact" and not loop.is_rational:
        raise TypeError(f"loop must be rational (from realise_loop) for method={method!r}, "
                        f"got a loop with {len(loop.fractional())} fractional factor(s)")
    scaled = loop.scaled(gain)
    crossings = gain_crossover(scaled, w_range=(1e-6, 1e4))
    if crossings.size == 0:
        raise ValueError("gain: the loop has no gain crossover in [1e-6, 1e4] rad/s at "
                         f"gain = {_v.show(gain)}")
    wgc = float(crossings[0])
    slope = float(phase_slope_deg_per_decade(scaled, wgc)[0])
    delay = loop.delay
    t_final = simulation_horizon(wgc, delay)
    spreads, stable = [], True
    for mult in (PAPER_GAINS, WIDE_GAINS):
        gains = gain * np.array(mult)
        if method == "exact":  # the documented NaN for a gain at which the loop is unstable
            ok = all(stable_at(loop, K=K).stable for K in gains)
            stable = stable and ok
            spreads.append(_exact_spread(loop, gains, wgc, t_final, n_points) if ok else math.nan)
        else:
            res = overshoot_spread(loop.system, gains, delay=delay, t_final=t_final, warn=False)
            stable = stable and bool(np.all(res.stable))
            spreads.append(res.spread_pct if np.all(res.stable) else math.nan)
    degree = 0 if method == "exact" else int(len(loop.poles()) - (loop.den.size - 1))
    return RealisedMetrics(method, int(order), degree, wgc, slope, spreads[0], spreads[1],
                           0.0, 0.0, stable)


def verdict_robustness(claim) -> Robustness:
    """Re-run a claim's flatness and iso-damping verdicts on the exact loop and ten realisations.

    Parameters
    ----------
    claim : {"eq21", "eq24"}
        See :data:`CLAIMS`. eq. 21 is taken at the ledger's gain (the one that
        keeps the PI loop's crossover), eq. 24 at gain 1.

    Returns
    -------
    Robustness
        ``realisations`` holds one :class:`RealisedMetrics` per method and
        order of :data:`ORDERS`, each with its largest phase and gain error
        against the exact loop over one decade either side of the exact
        crossover.

    See Also
    --------
    robustness_note : the one-line summary the ledger shows.
    loop_metrics : the metrics each verdict reads.
    fotools.paper.ledger.ledger : the claims and their verdicts.

    Notes
    -----
    Takes about 6 s per claim on a 2-core machine (up to 84 exact step
    responses and 420 simulated ones of the realisations); the result is
    cached. ``tests/test_robustness.py`` checks
    it against the case studies' own models.

    Examples
    --------
    Eq. 24's shaper does not flatten the phase, on the exact loop and on all ten
    realisations alike:

    >>> r = verdict_robustness("eq24")
    >>> r.flat_exact, r.flat_robust, len(r.realisations)
    (False, True, 10)
    >>> round(r.exact.slope_deg_per_decade, 1)
    -66.9
    """
    if not isinstance(claim, str) or claim not in CLAIMS:
        raise ValueError(f"claim must be one of {tuple(CLAIMS)}, got {claim!r}")
    return _verdict_robustness(claim)


@functools.lru_cache(maxsize=4)
def _verdict_robustness(claim) -> Robustness:
    if claim == "eq21":
        loop, gain = cases.dc_motor_loop("cascade_exact"), cases.dc_motor_case("cascade_exact").gain
    else:
        loop, gain = cases.foptd_loop("exact"), 1.0
    exact = loop_metrics(loop, gain=gain)
    w = np.geomspace(exact.wgc / 10, exact.wgc * 10, 401)
    ref = loop.response(w)
    rows = []
    for method in APPROXIMATION_METHODS:
        for order in ORDERS[method]:
            real = realise_loop(loop, method=method, order=order, wgc=exact.wgc)
            m = loop_metrics(real, gain=gain, method=method, order=order)
            gain_db, phase_deg = ratio_error(real.response(w) / ref)
            rows.append(m._replace(phase_error_deg=phase_deg, gain_error_db=gain_db))
    flat = abs(exact.slope_deg_per_decade) < FLAT_SLOPE_DEG_PER_DECADE
    iso = exact.spread_paper_pct < ISO_SPREAD_PCT
    flat_all = all((abs(r.slope_deg_per_decade) < FLAT_SLOPE_DEG_PER_DECADE) == flat for r in rows)
    iso_all = all((r.spread_paper_pct < ISO_SPREAD_PCT) == iso for r in rows)
    return Robustness(claim, exact, tuple(rows), flat, flat_all, iso, iso_all)


def robustness_note(claim) -> str:
    """The ledger's robustness note for a claim: which verdicts survive every approximation.

    Parameters
    ----------
    claim : {"eq21", "eq24"} or Robustness
        A claim of :data:`CLAIMS` (computed by :func:`verdict_robustness`), or
        a result already computed.

    Returns
    -------
    str
        One clause per verdict (flatness, iso-damping): "robust" with the range
        of the ten realisations, or "depends on the approximation" naming the
        realisations that reverse it.

    See Also
    --------
    verdict_robustness : the verdicts it summarises.
    fotools.paper.ledger.ledger : the table that carries the note.

    Examples
    --------
    >>> ex = RealisedMetrics("exact", 0, 0, 1.0, -4.9, 0.0, 0.0, 0.0, 0.0, True)
    >>> a = ex._replace(method="cfe", order=5, slope_deg_per_decade=-5.1)
    >>> b = ex._replace(method="matsuda", order=2, slope_deg_per_decade=-12.0)
    >>> robustness_note(Robustness("eq21", ex, (a, b), True, False, True, True))[:75]
    'flatness verdict depends on the approximation: exact 4.90 (limit 10), rever'
    """
    r = claim if isinstance(claim, Robustness) else verdict_robustness(claim)
    parts = []
    for name, exact_ok, robust, key, limit in (
        ("flatness", r.flat_exact, r.flat_robust, "slope_deg_per_decade",
         FLAT_SLOPE_DEG_PER_DECADE),
        ("iso-damping", r.iso_exact, r.iso_robust, "spread_paper_pct", ISO_SPREAD_PCT),
    ):
        vals = [abs(getattr(x, key)) for x in r.realisations]
        exact_v = abs(getattr(r.exact, key))
        if robust:
            parts.append(f"{name} verdict robust: exact {exact_v:.2f}, the {len(vals)} "
                         f"realisations {min(vals):.2f} to {max(vals):.2f} (limit {limit:g})")
        else:
            odd = [f"{x.method} {x.order}" for x in r.realisations
                   if (abs(getattr(x, key)) < limit) != exact_ok]
            parts.append(f"{name} verdict depends on the approximation: exact {exact_v:.2f} "
                         f"(limit {limit:g}), reversed by {', '.join(odd)}")
    return "; ".join(parts)


# -- private helpers ---------------------------------------------------------


def _exact_spread(loop: Loop, gains, wgc, t_final, n_points):
    """Overshoot spread from exact step responses.

    The overshoot is read on [0, 20/wgc] (the first peak of these loops comes
    before 5/wgc); if a peak falls in the last quarter, the full horizon is used.
    """
    over = []
    for K in gains:
        T = min(t_final, 20.0 / wgc)
        while True:
            t = np.linspace(0.0, T, n_points)
            y = fractional_step(loop, K=K, t=t).y
            m = step_metrics(t, y, 1.0)
            if m.peak_time < 0.75 * T or T >= t_final:
                break
            T = t_final
        over.append(m.overshoot_pct)
    return float(np.max(over) - np.min(over))


