r"""Automatic flat-phase shaper design: the cascade the paper builds by hand.

Given a plant and a PID controller, :func:`flat_phase` finds a cascade of
``stages`` fractional stages and one overall gain,

.. math::

   L(s) = K \prod_{i=1}^{n} S_i(s)\; G_c(s)\, G_p(s)\, e^{-s\tau}, \qquad
   S_i(s) = (s + a_i)^{q_i} \ \text{("shifted", eq. 11)} \quad\text{or}\quad
   S_i(s) = s^{q_i} + a_i \ \text{("offset", eq. 9)},

so that at the chosen gain crossover :math:`\omega_{gc}`

* the phase slope :math:`d\angle L/d\ln\omega` is zero (iso-damping),
* the phase margin equals ``pm_deg`` (where given),
* :math:`|L(j\omega_{gc})| = 1` (K in closed form),
* the band where the phase stays within :math:`\pm 2` degrees of its value at
  :math:`\omega_{gc}` is as wide as possible.

**Why the shifted form is easy.** At :math:`\omega_{gc}`, with
:math:`u = a/\omega_{gc}`, a shifted stage adds the phase
:math:`q\arctan(1/u)` and the slope :math:`q\,u/(1+u^2)` (rad per neper):
both are *linear in q*. The two equality targets are therefore linear
equations in the orders once the corners are fixed; the designer solves them
for some of the orders and searches the corners (and the remaining orders)
for the widest flat band with :func:`scipy.optimize.differential_evolution`,
started from the slope-matching point (every corner at :math:`\omega_{gc}`,
where a stage's slope per unit order is largest). With one stage and a
phase margin there is nothing left to search: :func:`single_stage_shaper` solves the
two equations in closed form.

**Reachability.** One shifted stage supplies the pair (phase, slope) =
:math:`q\,(t, \tfrac12\sin 2t)`, :math:`t = \arctan(\omega_{gc}/a) \in (0,
\pi/2)`, :math:`|q| < 1`. The set of such pairs is the region under the arch
:math:`y = \tfrac12 \sin 2x` and its mirror image through the origin.
The loop needs the pair :math:`(\Delta, -\sigma_0)`, :math:`\Delta` the phase
to add for the target margin and :math:`\sigma_0` the phase slope of
:math:`G_cG_p e^{-s\tau}` at :math:`\omega_{gc}`, so one stage reaches the
target if and only if :math:`\sigma_0\Delta \le 0`, :math:`|\Delta| < \pi/2`
and :math:`|\sigma_0| < \tfrac12 \sin 2|\Delta|` (with :math:`|q| < 1`;
:func:`shaper_reachable` with ``stages=1``). With ``n`` stages the shaper_reachable set is
the Minkowski sum of ``n`` copies, tested exactly with support functions.

When the targets cannot all be met, the result says so (``met`` is False,
``message`` gives the misses) and :class:`DesignWarning` is issued; the
returned design is then the least-squares compromise, never a silent
poor design.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.optimize import brentq, differential_evolution, least_squares, minimize

from . import _validate as _v
from .fractional import exact_loop
from .isodamping import (
    WIDE_GAINS,
    FlatBand,
    OvershootSpread,
    flat_band,
    gain_crossover,
    overshoot_spread,
    phase_margin_deg,
    phase_slope,
    simulation_horizon,
)
from .loops import FractionalFactor, Loop, OffsetFactor, as_loop
from .realisation import model_error, realise

__all__ = [
    "Q_MAX",
    "DESIGN_FLAT_TOL_DEG",
    "DesignWarning",
    "ShaperStage",
    "ShaperTargets",
    "FlatPhaseDesign",
    "DesignResiduals",
    "flat_phase",
    "shaper_targets",
    "single_stage_shaper",
    "shaper_reachable",
]

#: Largest abs(q) a stage may use (the paper's own stages go up to 0.99).
Q_MAX = 0.99
#: Half-width of the flat band the designer widens, degrees (the cases report theirs at
#: :data:`fotools.paper.cases.CASE_FLAT_TOL_DEG`).
DESIGN_FLAT_TOL_DEG = 2.0
_DECADES = 4.0  # flat band searched this far either side of wgc
_PPD = 100  # points per decade of the designer's internal band estimate
_MAG_STRIDE = 4  # the crossover check uses every 4th grid point (25 per decade)
_V_BOUND = 3.0  # corners within 3 decades of wgc
_OUSTALOUP_ORDER = 4  # 9 zero-pole pairs per stage, over 6 decades around the corner
_OUSTALOUP_DECADES = 3.0
_ROLL_OFF_MARGIN = 0.01  # sum of the orders must stay this far below the relative degree
_TOL_SLOPE = 1e-6  # rad per neper
_TOL_PM_DEG = 1e-4
_TOL_GAIN_DB = 1e-6


class DesignWarning(UserWarning):
    """The flat-phase targets could not all be met; the design reports the misses."""


class ShaperStage(NamedTuple):
    """One shaper stage: order ``q`` and corner/offset ``a``.

    ``(s + a)^q`` for the shifted form (``a`` in rad/s), ``s^q + a`` for the
    offset form (``a`` dimensionless, in units of rad/s to the power q).
    """

    q: float
    a: float


class ShaperTargets(NamedTuple):
    """What the shaper must add at ``wgc``: ``phase_change_rad`` and ``-base_slope``."""

    wgc: float
    """The gain crossover, rad/s."""
    base_slope: float
    """Phase slope of the unshaped loop at wgc, rad per neper."""
    base_pm_deg: float
    """Phase margin of the unshaped loop if it crossed over at wgc, degrees."""
    phase_change_rad: float
    """Phase the shaper must add for the target margin (nan without a target)."""


class DesignResiduals(NamedTuple):
    """How far a design is from its equality targets at wgc."""

    slope_deg_per_decade: float
    """Phase slope (target 0)."""
    pm_error_deg: float
    """Phase margin minus its target (nan if no target)."""
    gain_error_db: float
    """:math:`20\\log_{10}|L(j\\omega_{gc})|` (target 0)."""


@dataclass(frozen=True, eq=False)
class FlatPhaseDesign:
    """Result of :func:`flat_phase`: the design, its loops, its metrics, whether it met the targets.

    Every metric is measured independently of the optimiser, on ``loop``
    with :mod:`fotools.isodamping`.
    """

    form: str
    """"shifted" or "offset"."""
    stages: tuple
    """The stages, tuple of :class:`ShaperStage`."""
    K: float
    """Overall gain (> 0), from :math:`|L(j\\omega_{gc})| = 1`."""
    wgc: float
    """Target gain crossover, rad/s."""
    pm_target_deg: float
    """Target phase margin, degrees (nan if none was given)."""
    loop: Loop
    """The exact shaped loop (its stages as :class:`~fotools.FractionalFactor` or
    :class:`~fotools.OffsetFactor` factors), gain K included."""
    realised: Loop
    """Rational loop: each stage replaced by Oustaloup's filter, delay kept exact."""
    shaper_order: int
    """States of the realised shaper (9 per stage)."""
    realisation_error_deg: float
    """Largest phase error of ``realised`` against ``loop`` over wgc/10..10 wgc, degrees."""
    realisation_error_db: float
    """Largest gain error over the same band, dB."""
    slope_deg_per_decade: float
    """Phase slope of ``loop`` at wgc."""
    pm_deg: float
    """Phase margin of ``loop`` at wgc."""
    gain_error_db: float
    """:math:`20\\log_{10}|L(j\\omega_{gc})|`."""
    flat: FlatBand
    """The 2-degree flat band of ``loop`` around wgc (:func:`fotools.flat_band`)."""
    crossovers: np.ndarray
    """Every gain crossover of ``loop`` within 3 decades of wgc, rad/s (met needs wgc alone)."""
    gain_band: tuple
    """Gain crossover of 0.5 L and of 2 L (nearest to wgc), rad/s: where the crossover moves
    over the 0.5x-2x gain range; iso-damping needs it inside ``flat``."""
    spread: OvershootSpread | None
    """Overshoot over 0.5x-2x of K (21 gains, realised loop), or None if not asked for."""
    met: bool
    """True if slope, PM and gain targets are met to tolerance and wgc is the only crossover."""
    message: str
    """Plain statement of what was met, or by how much each target was missed."""

    @property
    def residuals(self) -> DesignResiduals:
        """Misses of the equality targets: slope (deg/decade), PM (deg, nan if free), gain (dB)."""
        return DesignResiduals(self.slope_deg_per_decade, self.pm_deg - self.pm_target_deg,
                         self.gain_error_db)


def shaper_targets(plant, controller, *, wgc, pm_deg=None, delay=None) -> ShaperTargets:
    r"""Slope and phase the shaper must supply at ``wgc``.

    Parameters
    ----------
    plant : control.TransferFunction, DeadTimePlant or Loop
        :math:`G_p` (a :class:`~fotools.DeadTimePlant` brings its delay).
    controller : control.TransferFunction
        :math:`G_c`.
    wgc : float
        Gain crossover in rad/s, in [1e-100, 1e100].
    pm_deg : float, optional
        Target phase margin in degrees, in (0, 180).
    delay : float, optional
        Extra dead time in s.

    Returns
    -------
    ShaperTargets

    See Also
    --------
    flat_phase : the designer that meets them.

    Examples
    --------
    >>> import fotools as fo
    >>> pid = fo.pid(0.364, 0.22, 0.149)   # the paper's PID for its dead-time plant, eq. 23
    >>> t = shaper_targets(fo.foptd(), pid, wgc=1.033, pm_deg=54.4)
    >>> round(t.base_slope, 3), round(math.degrees(t.phase_change_rad), 2)
    (-0.507, -0.04)
    """
    base = _base_loop(plant, controller, delay)
    wgc = _v.positive(wgc, "wgc")
    pm = _pm(pm_deg)
    w = np.array([wgc])
    _v.polyval_range(w, *_v.tf_coefficients(base.rational, "rational part"), "wgc")
    sigma = float(phase_slope(base, w)[0])
    base_pm = float(180.0 + base.phase_deg(w)[0])
    delta = math.radians(pm - base_pm) if pm is not None else math.nan
    return ShaperTargets(wgc, sigma, base_pm, delta)


def single_stage_shaper(base_slope, phase_change_rad, *, q_max=Q_MAX) -> ShaperStage | None:
    r"""Closed-form single shifted stage that zeroes the slope and adds the phase, at 1 rad/s.

    Parameters
    ----------
    base_slope : float
        :math:`\sigma_0`, the slope to cancel, rad per neper.
    phase_change_rad : float
        :math:`\Delta`, the phase to add, rad.
    q_max : float, optional
        Largest allowed :math:`|q|`, in (0, 1].

    Returns
    -------
    ShaperStage or None
        ``ShaperStage(q, u)`` with :math:`u = a/\omega_{gc}` (multiply by wgc to get
        a), or None when no stage with :math:`0 < |q| \le` ``q_max`` exists. At
        ``(0, 0)`` there is nothing to change and none is needed: None here, while
        :func:`shaper_reachable` calls that target reachable (by no stage at all).

    See Also
    --------
    shaper_reachable : the same question for up to three stages.

    Notes
    -----
    With :math:`t = \arctan(1/u)` the equations are :math:`q t = \Delta` and
    :math:`\tfrac12 q \sin 2t = -\sigma_0`. Their ratio
    :math:`2t/\sin 2t = -\Delta/\sigma_0` rises from 1 to infinity on
    :math:`(0, \pi/2)`, so it has one root when :math:`-\Delta/\sigma_0 > 1`;
    then :math:`q = \Delta/t` (feasible if :math:`|q| \le q_{max}`). The root is
    found with :func:`scipy.optimize.brentq` in :math:`\ln u` (:math:`u = \cot t`),
    to a few ulps of u even for the small corners of a nearly flat base loop. For
    :math:`\sigma_0 = 0` the stage is :math:`s^q` (u = 0).

    Examples
    --------
    >>> st = single_stage_shaper(-0.2, 0.5)
    >>> round(st.q, 4), round(st.a, 4)
    (0.4705, 0.5569)
    >>> t = math.atan(1 / st.a)                    # check: q t = 0.5, q sin(2t)/2 = 0.2
    >>> round(st.q * t, 9), round(st.q * math.sin(2 * t) / 2, 9)
    (0.5, 0.2)
    >>> single_stage_shaper(-0.6, 0.5) is None       # |slope| > 1/2: no single stage
    True
    """
    sigma = _v.real_scalar(base_slope, "base_slope")
    delta = _v.real_scalar(phase_change_rad, "phase_change_rad")
    q_max = _qmax(q_max)
    if sigma == 0.0:
        q = delta / (math.pi / 2)
        return ShaperStage(q, 0.0) if 0 < abs(q) <= q_max else None
    ratio = -delta / sigma
    if not ratio > 1.0:
        return None
    u = _corner_of_ratio(ratio)
    q = delta / math.atan2(1.0, u)
    if abs(q) > q_max:
        return None
    return ShaperStage(q, u)


def shaper_reachable(base_slope, phase_change_rad, *, stages, q_max=Q_MAX) -> np.ndarray:
    r"""Whether ``stages`` shifted stages can zero the slope and add the phase (exact test).

    Parameters
    ----------
    base_slope, phase_change_rad : float or array_like
        :math:`\sigma_0` (rad per neper) and :math:`\Delta` (rad), finite real
        numbers, broadcast together.
    stages : int
        1 to 3.
    q_max : float, optional
        Largest allowed :math:`|q|`.

    Returns
    -------
    numpy.ndarray of bool

    See Also
    --------
    single_stage_shaper : the stage itself, for one stage.

    Notes
    -----
    One stage supplies :math:`q(t, \tfrac12\sin 2t)`; the set :math:`A` of
    these pairs for :math:`q \in (0, q_{max}]` is the region between the axis
    and the arch :math:`q_{max}(t, \tfrac12\sin 2t)`, which is convex; the
    set for :math:`q < 0` is :math:`-A`. ``n`` stages, ``k`` of them with
    :math:`q > 0`, reach :math:`kA \oplus (n-k)(-A)`, a convex set whose
    support function is :math:`k h_A(d) + (n-k) h_A(-d)`; a point belongs to
    it if :math:`d \cdot p \le` that for every direction :math:`d` (720
    directions, :math:`h_A` from 4001 points of the arch). Up to the grid this
    is exact. It is the phase algebra at :math:`\omega_{gc}` only: the
    designer also asks the loop to roll off (sum of the orders below the
    relative degree) and to cross over once, which :func:`flat_phase` checks.

    Examples
    --------
    >>> [bool(shaper_reachable(sigma, 0.5, stages=1)[()]) for sigma in (-0.2, -0.6)]
    [True, False]
    >>> [bool(shaper_reachable(-0.6, 0.5, stages=n)[()]) for n in (2, 3)]
    [False, True]
    """
    n = _v.integer(stages, "stages", minimum=1, maximum=3)
    q_max = _qmax(q_max)
    sigma, delta = (_v.real_array(x, name) for x, name in ((base_slope, "base_slope"),
                                                          (phase_change_rad, "phase_change_rad")))
    for x, name in ((sigma, "base_slope"), (delta, "phase_change_rad")):
        if not np.all(np.isfinite(x)):
            raise ValueError(f"{name} must be finite, got {_v.show(x[~np.isfinite(x)][0])}")
    try:
        sigma, delta = np.broadcast_arrays(sigma, delta)
    except ValueError as err:
        raise ValueError(f"base_slope and phase_change_rad must broadcast together, got "
                         f"shapes {sigma.shape} and {delta.shape}") from err
    px, py = delta.ravel(), -sigma.ravel()
    theta = np.linspace(0.0, 2 * np.pi, 720, endpoint=False)
    d = np.stack([np.cos(theta), np.sin(theta)])  # (2, D)
    t = np.linspace(0.0, np.pi / 2, 4001)
    arch = q_max * np.stack([t, 0.5 * np.sin(2 * t)])  # (2, T), plus the origin
    h_pos = np.maximum(0.0, (d.T @ arch).max(axis=1))  # support of A
    h_neg = np.maximum(0.0, (-d.T @ arch).max(axis=1))  # support of A at -d
    ok = np.zeros(px.shape, dtype=bool)
    slack = 1e-9
    supports = [k * h_pos + (n - k) * h_neg + slack for k in range(n + 1)]
    for start in range(0, px.size, 2048):  # chunks keep the (points, directions) array small
        part = slice(start, start + 2048)
        proj = px[part, None] * d[0] + py[part, None] * d[1]
        for h in supports:
            ok[part] |= np.all(proj <= h, axis=1)
    return ok.reshape(sigma.shape)


def flat_phase(plant, controller, *, wgc, pm_deg=None, stages=1, form="shifted", delay=None,
               spread=True, q_max=Q_MAX, warn=True) -> FlatPhaseDesign:
    r"""Flat-phase shaper: zero slope, target PM and unit gain at ``wgc``, widest flat band.

    Parameters
    ----------
    plant : control.TransferFunction, DeadTimePlant or Loop
        :math:`G_p`; a :class:`~fotools.DeadTimePlant` brings its delay.
    controller : control.TransferFunction
        :math:`G_c` (PID).
    wgc : float
        Gain crossover in rad/s, in [1e-100, 1e100].
    pm_deg : float, optional
        Target phase margin in degrees, in (0, 180). Without it the phase
        margin is free and the flat band alone is widened.
    stages : int, optional
        Number of stages, 1 to 3.
    form : {"shifted", "offset"}, optional
        ``"shifted"``: :math:`(s + a)^q` per stage (eq. 11, the paper's
        eq. 21 cascade); ``"offset"``: :math:`s^q + a` per stage (eq. 9).
    delay : float, optional
        Extra dead time in s (added to a DeadTimePlant's).
    spread : bool, optional
        Also simulate the overshoot over 0.5x-2x of K (21 gains) on the
        realised loop (about 0.5-1 s).
    q_max : float, optional
        Largest allowed :math:`|q|` per stage, in (0, 1].
    warn : bool, optional
        Issue a :class:`DesignWarning` when the targets are missed (default
        True). ``warn=False`` leaves the verdict to ``met`` and ``message``,
        for sweeps that expect misses.

    Returns
    -------
    FlatPhaseDesign

    Raises
    ------
    ValueError
        If wgc <= 0, stages is not in 1..3, pm_deg is outside (0, 180), or
        form is unknown.
    TypeError
        If ``spread`` or ``warn`` is not True or False.

    Warns
    -----
    DesignWarning
        When the targets cannot all be met (unless ``warn=False``); ``met``
        is then False and ``message`` gives the misses.

    See Also
    --------
    shaper_targets : the slope and phase the stages must supply.
    single_stage_shaper : the closed-form one-stage answer.
    shaper_reachable : whether n shifted stages can reach a target.

    Notes
    -----
    The shifted form uses the closed form (:func:`single_stage_shaper`) for one
    stage with a target margin, otherwise differential evolution over the
    corners (and the orders left free by the linear equality targets), from
    the slope-matching start. The offset form uses SLSQP with the two
    equality constraints from a grid of starts. The internal flat-band
    estimate (100 points per decade, interpolated edges) is only the
    objective; the reported ``flat`` is :func:`fotools.flat_band`. The
    realisation uses :func:`fotools.approximations.oustaloup_zpk` (order 4: 9 states per
    stage, band 3 decades either side of :math:`|j\omega_{gc} + a|`).

    Examples
    --------
    >>> import fotools as fo
    >>> d = flat_phase(fo.dc_motor(), fo.pid(1.64, 2.64, 0.0), wgc=0.265,
    ...                pm_deg=60.0, spread=False)
    >>> d.met, len(d.stages), round(d.pm_deg, 6), abs(d.slope_deg_per_decade) < 1e-9
    (True, 1, 60.0, True)
    >>> round(d.stages[0].q, 3), d.shaper_order
    (-0.339, 9)
    >>> [abs(x) < 1e-9 for x in d.residuals]
    [True, True, True]

    A phase margin one stage cannot reach is a miss, told by ``met`` and
    ``message`` (and a DesignWarning unless ``warn=False``):

    >>> d = flat_phase(fo.dc_motor(), fo.pid(1.64, 2.64, 0.0), wgc=0.265,
    ...                pm_deg=170.0, spread=False, warn=False)
    >>> d.met, d.message.startswith("targets not met")
    (False, True)
    """
    warn = _v.flag(warn, "warn")
    spread = _v.flag(spread, "spread")
    base = _base_loop(plant, controller, delay)
    wgc = _v.in_range(wgc, "wgc", 1e-100, 1e100, why=" rad/s")
    n = _v.integer(stages, "stages", minimum=1, maximum=3)
    pm = _pm(pm_deg)
    if not isinstance(form, str) or form not in tuple(_FORMS):  # an array or a dict too
        raise ValueError(f"form must be one of {tuple(_FORMS)}, got {form!r}")
    q_max = _qmax(q_max)
    problem = _Problem(base, wgc, pm, n, _FORMS[form], q_max)
    if not (np.all(np.isfinite(problem.base_lnmag)) and np.all(np.isfinite(problem.base_phase))
            and math.isfinite(problem.sigma)):
        raise ValueError(f"wgc = {_v.show(wgc)} rad/s: the base loop's gain or phase is not "
                         f"finite in floating point within {_DECADES} decades of wgc; choose a "
                         "wgc where |L| is representable, or rescale time")
    return _finish(problem, problem.form.solve(problem), spread, warn)


# -- private helpers ---------------------------------------------------------


def _base_loop(plant, controller, delay) -> Loop:
    extra = 0.0 if delay is None else _v.nonnegative(delay, "delay")
    ctrl = _v.nonzero_tf(controller, "controller")
    plant = as_loop(plant, "plant")
    if plant.factors:
        raise ValueError("plant must not carry fractional factors")
    return exact_loop(ctrl, plant, delay=extra)


def _pm(pm_deg):
    if pm_deg is None:
        return None
    pm = _v.real_scalar(pm_deg, "pm_deg")
    if not 0.0 < pm < 180.0:
        raise ValueError(f"pm_deg must lie in (0, 180) degrees, got {pm_deg!r}")
    return pm


def _qmax(q_max):
    q = _v.real_scalar(q_max, "q_max")
    if not 0.0 < q <= 1.0:
        raise ValueError(f"q_max must lie in (0, 1], got {q_max!r}")
    return q


def _corner_of_ratio(ratio):
    r"""The corner :math:`u = a/\omega_{gc} > 0` of the one shifted stage whose phase and
    slope are in the ratio ``ratio`` (> 1): the root of :math:`g(u) = 2t/\sin 2t`,
    :math:`t = \arctan(1/u)`, that is :math:`g(u) = (1 + u^2)\arctan(1/u)/u`.

    :math:`2t/\sin 2t` is strictly increasing on :math:`(0, \pi/2)` (with :math:`x = 2t`,
    its derivative has the sign of :math:`\sin x - x\cos x > 0`: :math:`\tan x > x`
    below :math:`\pi/2`, :math:`\cos x \le 0` above) and :math:`t` strictly decreasing
    in :math:`u`, so :math:`g` falls strictly from :math:`\infty` to 1 on
    :math:`(0, \infty)`: one root. brentq brackets it in :math:`\ln u`, from
    :math:`u = 1/(2\,\text{ratio})`, where :math:`g \ge 2\,\text{ratio}\arctan(2\,
    \text{ratio}) > \pi\,\text{ratio} - 1 >` ``ratio``, to :math:`u = 10^{12}`
    (:math:`t = 10^{-12}`, the lower end of the bisection this replaces), where
    :math:`g` is 1 in floating point. ``xtol`` = ``rtol`` = 4 eps in :math:`\ln u` is
    u to a few ulps. Solving for u rather than t keeps a small corner accurate: near
    :math:`t = \pi/2` the corner :math:`\cot t` of a t rounded to the last bit is off
    by about 2e-16 absolute (1e-9 relative at u = 1.6e-7).
    """
    if ratio == math.inf:  # only when |base_slope| underflows: the s^q limit
        return 0.0

    def excess(v):
        u = math.exp(v)
        return math.atan2(1.0, u) * (1.0 + u * u) / u - ratio

    lo, hi = math.log(0.5 / ratio), math.log(1e12)
    if excess(hi) >= 0.0:  # ratio within an ulp of 1
        return 1e12
    eps4 = 4 * np.finfo(float).eps
    return math.exp(brentq(excess, lo, hi, xtol=eps4, rtol=eps4, maxiter=200))


class _Form:
    """What one stage form changes in the designer; :data:`_FORMS` picks one from ``form``.

    Populations are ``q, a`` of shape (S, n) (S candidate designs of n stages) and
    frequencies ``w`` of shape (W,); the sums run over the stages.
    """

    name: str

    def grid_phase(self, q, a, w):
        """Phase the stages add, rad, (S, W)."""
        raise NotImplementedError

    def grid_lnmag(self, q, a, w):
        """Log-magnitude the stages add, nepers, (S, W)."""
        raise NotImplementedError

    def high_order(self, q):
        """Each stage's order at high frequency (what counts against the relative degree)."""
        raise NotImplementedError

    def at_wgc(self, q, a, wgc):
        """(phase slope, phase) the stages of one design add at ``wgc``: rad per neper, rad."""
        raise NotImplementedError

    def corner_unit(self, q, wgc):
        """Scale of ``a``: the searches use ``a = 10**v * corner_unit`` with v in +-3."""
        raise NotImplementedError

    def factor(self, stage):
        """The stage as a factor of the loop (:mod:`fotools.loops`)."""
        raise NotImplementedError

    def solve(self, pb):
        """The stages that meet the targets with the widest flat band (or the compromise)."""
        raise NotImplementedError

    def unreachable_note(self, pb):
        """Why the targets cannot be met, when that is known exactly (else "")."""
        return ""


class _Shifted(_Form):
    """:math:`(s + a)^q`, eq. 11: phase and slope linear in q, closed forms."""

    name = "shifted"

    def grid_phase(self, q, a, w):
        return np.sum(q[:, :, None] * np.arctan2(w[None, None, :], a[:, :, None]), axis=1)

    def grid_lnmag(self, q, a, w):
        return 0.5 * np.sum(q[:, :, None] * np.log(w[None, None, :] ** 2
                                                   + a[:, :, None] ** 2), axis=1)

    def high_order(self, q):
        return q

    def at_wgc(self, q, a, wgc):
        return (float(np.sum(q * wgc * a / (wgc**2 + a**2))),
                float(np.sum(q * np.arctan2(wgc, a))))

    def corner_unit(self, q, wgc):
        return wgc

    def factor(self, stage):
        return FractionalFactor(stage.q, a=stage.a)

    def solve(self, pb):
        return _solve_shifted(pb)

    def unreachable_note(self, pb):
        if pb.delta is not None and not shaper_reachable(
                pb.sigma, pb.delta, stages=pb.n, q_max=pb.q_max)[()]:
            return f" ({pb.n} shifted stage(s) with |q| <= {pb.q_max} cannot reach this target)"
        return ""


class _Offset(_Form):
    """:math:`s^q + a`, eq. 9: a rises as wgc**q, the high-frequency order is max(q, 0)."""

    name = "offset"

    def grid_phase(self, q, a, w):
        z = np.exp(q[:, :, None] * np.log(1j * w[None, None, :]))
        return np.sum(np.angle(z + a[:, :, None]), axis=1)

    def grid_lnmag(self, q, a, w):
        z = np.exp(q[:, :, None] * np.log(1j * w[None, None, :]))
        return np.sum(np.log(np.abs(z + a[:, :, None])), axis=1)

    def high_order(self, q):
        return np.maximum(q, 0.0)

    def at_wgc(self, q, a, wgc):
        z = np.exp(q * np.log(1j * wgc))
        return float(np.sum(np.imag(q * z / (z + a)))), float(np.sum(np.angle(z + a)))

    def corner_unit(self, q, wgc):
        return wgc ** q

    def factor(self, stage):
        return OffsetFactor(stage.q, stage.a)

    def solve(self, pb):
        return _solve_offset(pb)


#: The stage forms by name, in the order the error message lists them.
_FORMS = {form.name: form for form in (_Shifted(), _Offset())}


class _Problem:
    """Precomputed base loop data on the designer's grid."""

    def __init__(self, base, wgc, pm, n, form: _Form, q_max):
        self.base, self.wgc, self.pm, self.n, self.form, self.q_max = base, wgc, pm, n, form, q_max
        m = int(_DECADES * _PPD)
        self.lnw = math.log(wgc) + np.linspace(-_DECADES, _DECADES, 2 * m + 1) * math.log(10.0)
        self.w = np.exp(self.lnw)
        self.centre = m
        self.w[m] = wgc
        self.base_phase = base.phase_rad(self.w)
        self.base_lnmag = np.log(base.magnitude(self.w))
        num, den = (np.trim_zeros(np.atleast_1d(np.asarray(c, float)), "f")
                    for c in (base.rational.num[0][0], base.rational.den[0][0]))
        self.rel_degree = len(den) - len(num)
        self.sigma = float(phase_slope(base, np.array([wgc]))[0])
        self.base_pm = float(180.0 + math.degrees(self.base_phase[m]))
        self.delta = math.radians(pm - self.base_pm) if pm is not None else None
        self.tol = math.radians(DESIGN_FLAT_TOL_DEG)

    def split(self, x):
        """Orders and corners of one design from ``x = (q_1..q_n, v_1..v_n)``."""
        q = np.asarray(x[:self.n])
        return q, 10.0 ** np.asarray(x[self.n:]) * self.form.corner_unit(q, self.wgc)

    def crossover_violation(self, q, a):
        """How far |L| rises back to 1 above wgc or falls to 1 below it, on the grid (S,), nepers.

        Zero when wgc is the only gain crossover within the grid (4 decades each side)
        and the loop rolls off beyond it: the shaper's high-frequency order (sum of q,
        max(q, 0) for offset stages) is below the relative degree minus 0.01, or equal
        to it exactly, so that |L| cannot come back to 1 at higher frequencies.
        """
        k = _MAG_STRIDE  # every k-th grid point; the centre is one of them
        mag = self.form.grid_lnmag(q, a, self.w[::k])
        c = self.centre // k
        rel = self.base_lnmag[None, ::k] + mag
        rel = rel - rel[:, [c]]
        order = np.sum(self.form.high_order(q), axis=1)
        # exactly the relative degree (offset stages with q < 0): |L| tends to a constant,
        # which the grid check above covers; otherwise the orders must stay below it
        roll_off = np.where(order == self.rel_degree, 0.0,
                            order - (self.rel_degree - _ROLL_OFF_MARGIN))
        return (np.maximum(0.0, rel[:, c + 1:].max(axis=1) + 1e-3)
                + np.maximum(0.0, (-rel[:, :c]).max(axis=1) + 1e-3)
                + np.maximum(0.0, roll_off))

    def width(self, q, a):
        """Internal flat-band width in decades for each member (S,)."""
        phase = self.base_phase[None, :] + self.form.grid_phase(q, a, self.w)
        dev = np.abs(phase - phase[:, [self.centre]]) - self.tol
        c = self.centre
        total = np.zeros(q.shape[0])
        rows = np.arange(q.shape[0])
        for dv in (dev[:, c:], dev[:, c::-1]):
            out = dv > 0
            j = np.argmax(out, axis=1)
            hit = out[rows, j]
            j = np.maximum(j, 1)
            d0, d1 = dv[rows, j - 1], dv[rows, j]
            frac = np.where(hit, -d0 / np.where(d1 - d0 == 0, 1.0, d1 - d0), 0.0)
            total += np.where(hit, j - 1 + frac, dv.shape[1] - 1.0)
        return total * (self.lnw[1] - self.lnw[0]) / math.log(10.0)

    def residuals(self, q, a):
        """(slope rad/neper, PM error rad) at wgc for one design."""
        slope, phase = self.form.at_wgc(q, a, self.wgc)
        res = [self.sigma + slope]
        if self.delta is not None:
            res.append(phase - self.delta)
        return np.array(res)


def _solve_shifted(pb: _Problem):
    n, m = pb.n, (1 if pb.delta is None else 2)
    if n == 1 and m == 2:
        st = single_stage_shaper(pb.sigma, pb.delta, q_max=pb.q_max)
        if st is not None:
            return [ShaperStage(st.q, st.a * pb.wgc)]
        return _least_squares(pb)
    n_free_q = n - m

    def unpack(x):  # x: (D, S) -> q, a (S, n), violation (S,)
        x = np.atleast_2d(x.T) if x.ndim == 2 else x[None, :]
        u = 10.0 ** x[:, :n]
        s_i, p_i = u / (1 + u**2), np.arctan(1.0 / u)
        q = np.zeros_like(u)
        q[:, m:] = x[:, n:]
        rhs_s = -pb.sigma - np.sum(q[:, m:] * s_i[:, m:], axis=1)
        if m == 1:
            q[:, 0] = rhs_s / s_i[:, 0]
        else:
            rhs_p = pb.delta - np.sum(q[:, m:] * p_i[:, m:], axis=1)
            det = s_i[:, 0] * p_i[:, 1] - s_i[:, 1] * p_i[:, 0]
            det = np.where(np.abs(det) < 1e-12, 1e-12, det)
            q[:, 0] = (rhs_s * p_i[:, 1] - s_i[:, 1] * rhs_p) / det
            q[:, 1] = (s_i[:, 0] * rhs_p - rhs_s * p_i[:, 0]) / det
        viol = np.sum(np.maximum(0.0, np.abs(q) - pb.q_max), axis=1)
        a = u * pb.wgc
        safe = np.where(np.isfinite(q), q, 0.0)
        viol = viol + pb.crossover_violation(np.clip(safe, -1, 1), a)
        return q, a, viol

    def objective(x):
        q, a, viol = unpack(x)
        bad = ~np.isfinite(q).all(axis=1) | (viol > 0)
        val = np.where(bad, 0.0, -pb.width(np.where(bad[:, None], 0.0, q), a)) + 10.0 * viol
        return np.where(np.isfinite(val), val, 1e3)

    bounds = [(-_V_BOUND, _V_BOUND)] * n + [(-pb.q_max, pb.q_max)] * n_free_q
    x0 = np.concatenate([np.linspace(-0.5, 0.5, n) if n > 1 else [0.0], np.zeros(n_free_q)])
    res = differential_evolution(objective, bounds, x0=x0, seed=1, popsize=12, maxiter=120,
                                 tol=1e-7, polish=False, vectorized=True, updating="deferred")
    q, a, viol = unpack(res.x)
    if viol[0] > 0 or not np.isfinite(q).all():
        return _least_squares(pb)
    return [ShaperStage(float(qi), float(ai)) for qi, ai in zip(q[0], a[0], strict=True)]


def _solve_offset(pb: _Problem):
    n, split = pb.n, pb.split

    def neg_width(x):
        q, a = split(x)
        return -float(pb.width(q[None, :], a[None, :])[0])

    cons = [{"type": "eq", "fun": lambda x: pb.residuals(*split(x))},
            {"type": "ineq",
             "fun": lambda x: -pb.crossover_violation(*(v[None, :] for v in split(x)))}]
    bounds = [(-pb.q_max, pb.q_max)] * n + [(-_V_BOUND, _V_BOUND)] * n
    best = None
    starts = [np.full(n, 0.5), np.full(n, -0.5), np.where(np.arange(n) % 2 == 0, 0.5, -0.5)]
    for q0 in starts[: 2 if n == 1 else 3]:
        for v0 in (-1.0, 1.0):
            x0 = np.concatenate([q0, np.full(n, v0)])
            r = minimize(neg_width, x0, method="SLSQP", bounds=bounds, constraints=cons,
                         options={"maxiter": 100, "ftol": 1e-9})
            q, a = split(r.x)
            ok = (np.all(np.abs(pb.residuals(q, a)) < 1e-7)
                  and pb.crossover_violation(q[None, :], a[None, :])[0] == 0)
            score = (ok, -r.fun if ok else -np.linalg.norm(pb.residuals(q, a)))
            if best is None or score > best[0]:
                best = (score, q, a)
    if not best[0][0]:
        return _least_squares(pb)
    return [ShaperStage(float(qi), float(ai)) for qi, ai in zip(best[1], best[2], strict=True)]


def _least_squares(pb: _Problem):
    """Least-squares compromise on the equality targets (used when they cannot all be met)."""
    n, split = pb.n, pb.split
    best = None
    lo = np.concatenate([np.full(n, -pb.q_max), np.full(n, -_V_BOUND)])
    hi = np.concatenate([np.full(n, pb.q_max), np.full(n, _V_BOUND)])
    for q0 in (-0.5, 0.5):
        for v0 in (-1.0, 1.0):
            x0 = np.concatenate([np.full(n, q0), np.full(n, v0) + np.linspace(0, 0.3, n)])
            r = least_squares(lambda x: _penalised(pb, *split(x)), x0, bounds=(lo, hi))
            if best is None or r.cost < best.cost:
                best = r
    q, a = split(best.x)
    return [ShaperStage(float(qi), float(ai)) for qi, ai in zip(q, a, strict=True)]


def _penalised(pb: _Problem, q, a):
    """Equality residuals plus the crossover/roll-off violation as one more residual."""
    viol = pb.crossover_violation(q[None, :], a[None, :])[0]
    return np.append(pb.residuals(q, a), 10.0 * viol)


def _finish(pb: _Problem, stage_list, spread, warn) -> FlatPhaseDesign:
    wgc = pb.wgc
    w = np.array([wgc])
    unit = pb.base.times(*(pb.form.factor(st) for st in stage_list))
    K = float(1.0 / unit.magnitude(w)[0])
    loop = unit.scaled(K)
    slope = float(phase_slope(loop, w)[0]) * 180.0 / math.pi * math.log(10.0)
    pm = phase_margin_deg(loop, wgc)
    gain_db = float(20.0 * np.log10(loop.magnitude(w)[0]))
    flat = flat_band(loop, wgc, DESIGN_FLAT_TOL_DEG, decades=_DECADES)
    crossings = gain_crossover(loop, w_range=(wgc / 1e3, wgc * 1e3))
    gain_band = tuple(_nearest_crossover(loop.scaled(g), wgc) for g in (0.5, 2.0))
    realised = _realise(pb, stage_list, K, loop)
    misses = []
    if abs(slope) > _TOL_SLOPE * 180.0 / math.pi * math.log(10.0):
        misses.append(f"phase slope {slope:+.3g} deg/decade instead of 0")
    if pb.pm is not None and abs(pm - pb.pm) > _TOL_PM_DEG:
        misses.append(f"phase margin {pm:.3f} deg instead of {pb.pm:.3f} (miss {pm - pb.pm:+.3g})")
    if abs(gain_db) > _TOL_GAIN_DB:
        misses.append(f"|L(j wgc)| = {gain_db:+.3g} dB instead of 0")
    roll = sum(float(pb.form.high_order(st.q)) for st in stage_list) - pb.rel_degree
    if roll != 0.0 and roll > -_ROLL_OFF_MARGIN + 1e-4:  # 1e-4: slack of the penalty
        misses.append(f"the loop does not roll off: sum of the orders minus the relative "
                      f"degree is {roll:+.3g} (must be < -{_ROLL_OFF_MARGIN}), so |L| "
                      "returns to 1 above wgc")
    others = crossings[np.abs(np.log(crossings / wgc)) > 1e-6]
    if others.size:
        misses.append(f"wgc is not the only gain crossover: also at "
                      f"{', '.join(f'{x:.4g}' for x in others)} rad/s")
    met = not misses
    if met:
        msg = (f"met: slope 0, |L| = 1 at wgc = {wgc:.4g} rad/s, PM {pm:.3f} deg; "
               f"2-deg flat band {flat.width_decades:.3f} decades")
    else:
        msg = "targets not met" + pb.form.unreachable_note(pb) + ": " + "; ".join(misses)
        if warn:
            warnings.warn(msg, DesignWarning, stacklevel=3)
    sp = None
    if spread:
        t_final = simulation_horizon(wgc, pb.base.delay)
        sp = overshoot_spread(realised.loop.system, np.array(WIDE_GAINS), delay=pb.base.delay,
                              t_final=t_final, warn=False)
    return FlatPhaseDesign(
        form=pb.form.name, stages=tuple(stage_list), K=K, wgc=wgc,
        pm_target_deg=math.nan if pb.pm is None else pb.pm, loop=loop,
        realised=realised.loop, shaper_order=realised.order,
        realisation_error_deg=realised.error_deg, realisation_error_db=realised.error_db,
        slope_deg_per_decade=slope, pm_deg=pm, gain_error_db=gain_db, flat=flat,
        crossovers=crossings, gain_band=gain_band, spread=sp, met=met, message=msg)


def _nearest_crossover(loop: Loop, wgc):
    w = gain_crossover(loop, w_range=(wgc / 1e4, wgc * 1e4))
    return float(w[np.argmin(np.abs(np.log(w / wgc)))]) if w.size else math.nan


class _Realised(NamedTuple):
    """The realised loop of a design and how far it is from the exact one."""

    loop: Loop
    order: int
    error_db: float
    error_deg: float


def _realise(pb: _Problem, stage_list, K, loop: Loop) -> _Realised:
    """Oustaloup realisation of every stage, in zero-pole form around the base loop."""
    width = 10.0 ** _OUSTALOUP_DECADES
    realised = realise(loop, _OUSTALOUP_ORDER, method="oustaloup",
                       band=(pb.wgc / width, pb.wgc * width)).loop
    err = model_error(realised, loop, band=(pb.wgc / 10, pb.wgc * 10), points=400)
    return _Realised(realised, len(realised.poles()) - (realised.den.size - 1), err.gain_db,
                     err.phase_deg)

