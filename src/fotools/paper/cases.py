r"""The paper's two case studies as tested data (Section III, eq. 17-24, Fig. 1-4).

Chapters and tests import the *same* loops and measurements from here.

**DC motor (Section III-A).** Plant eq. 17 (:func:`fotools.dc_motor`), PI
controller eq. 18, and four loops (:func:`dc_motor_loop`):

* ``"pi"`` -- :math:`G_c G_p` alone;
* ``"gph1"`` -- with :math:`G_{ph1} = (s+0.5)/(0.5s+1)` (eq. 20), the
  first-order form of :math:`s^{1/3}`;
* ``"cascade_exact"`` -- with the exact cascade of eq. 21,
  :math:`s^{0.33}(s+5.8)^{-0.8}(s+58)^{-0.99}`;
* ``"cascade_first_order"`` -- eq. 21 in the first-order realisations the
  paper uses: :math:`G_{ph1}` times the eq. 11 forms of
  :math:`(s+5.8)^{-0.8}` and :math:`(s+58)^{-0.99}`
  (:func:`fotools.shapers.shifted_shaper`).

The paper gives no loop gain for Fig. 2. :func:`dc_motor_case` offers the
loop as printed (``K = 1``), ``K`` normalised so that every shaped loop
crosses over where the PI loop does (0.265 rad/s, the default: the shaper
is added without changing the bandwidth), or any chosen crossover. As
printed, the cascade lowers the loop gain by 47 dB at 1 rad/s and moves
the crossover to :math:`4\cdot 10^{-5}` rad/s:

>>> import numpy as np
>>> casc, pi = dc_motor_loop("cascade_exact"), dc_motor_loop("pi")
>>> round(float(20 * np.log10(casc.magnitude(1.0)[0] / pi.magnitude(1.0)[0])), 1)
-47.2
>>> f"{dc_motor_case('cascade_exact', crossover=None).wgc:.0e}"
'4e-05'

**Dead-time plant (Section III-B).** Plant eq. 22 (exact delay), PID eq. 23
(ideal derivative, as printed) and the shaper of eq. 24,
:math:`G_{ph} = 1/(s^{0.66} + 1)`, read as the inverse of the offset
shaper :math:`K(s^q + a)` of eq. 9 with :math:`q = 0.66`, :math:`a = 1`,
:math:`K = 1` (:func:`foptd_loop`):

* ``"pid"`` -- :math:`G_c G e^{-s}`;
* ``"first_order"`` -- with :math:`1/\mathrm{offset\_shaper}(0.66, 1)`, the
  first-order realisation of eq. 9 inverted (the paper's Fig. 3);
* ``"exact"`` -- with the exact :math:`1/((j\omega)^{0.66} + 1)`
  (an :class:`~fotools.OffsetFactor` with ``power=-1``);
* ``"carlson1"``, ``"carlson2"``, ``"carlson3"`` -- with
  :math:`1/(H_n(s) + 1)`, :math:`H_n` Carlson's n-step approximant of
  :math:`s^{2/3}` at 1 rad/s (:func:`fotools.carlson_polynomials`; 0.66 is
  read as 2/3), orders 2, 10, 42 (the paper's Fig. 4 "higher order
  realized model").

For every loop, :func:`dc_motor_case` / :func:`foptd_case` measure the gain
crossover, phase margin, phase slope and 5-degree flat band at the
crossover, and the overshoot spread over the paper's 20 % gain range
(0.8x-1.2x, 21 gains) and over 0.5x-2x. A loop with fractional factors is
simulated through a rational model whose order and frequency-response error
(over one decade either side of the crossover) are part of the result.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from fractions import Fraction

import control as ct
import numpy as np

from .. import _validate as _v
from ..controllers import pid
from ..fractional import exact_loop
from ..isodamping import (
    PAPER_GAINS,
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
from ..loops import FractionalFactor, Loop, OffsetFactor, ZpkFactor
from ..plants import dc_motor, foptd
from ..realisation import carlson_offset_zpk, model_error, realise
from ..shapers import offset_shaper, shifted_shaper
from ..simulate import closed_loop_steps

__all__ = [
    "PAPER_GAINS",
    "WIDE_GAINS",
    "CASE_FLAT_TOL_DEG",
    "DC_MOTOR_VARIANTS",
    "FOPTD_VARIANTS",
    "LoopCase",
    "dc_motor_controller",
    "foptd_controller",
    "g_ph1",
    "dc_motor_loop",
    "foptd_loop",
    "dc_motor_case",
    "foptd_case",
]

# PAPER_GAINS and WIDE_GAINS (the paper's 20 % gain range and the wider one) are
# fotools.isodamping's, re-exported here with the case data that uses them
#: Half-width of the flat band reported for every case, degrees (the designer's own:
#: :data:`fotools.design.DESIGN_FLAT_TOL_DEG`).
CASE_FLAT_TOL_DEG = 5.0
DC_MOTOR_VARIANTS = ("pi", "gph1", "cascade_exact", "cascade_first_order")
FOPTD_VARIANTS = ("pid", "first_order", "exact", "carlson1", "carlson2", "carlson3")

_CARLSON_N_DC = 2  # Carlson iterations used to simulate the exact eq. 21 cascade


@dataclass(frozen=True)
class LoopCase:
    """Measured iso-damping figures of one loop of a case study.

    Attributes
    ----------
    name : str
        Variant name (e.g. ``"cascade_exact"``).
    loop : Loop
        The exact loop at gain 1 (a :class:`~fotools.Loop`); the frequency-domain
        metrics use it.
    gain : float
        Nominal loop gain K the metrics refer to.
    model_order : int
        States of the rational model that was simulated.
    model_error_db, model_error_deg : float
        Largest gain (dB) and phase (deg) error of that model against
        ``loop`` over ``model_band`` (0 where the loop is rational).
    model_band : tuple of float
        Band of the error, rad/s (one decade either side of ``wgc``).
    wgc : float
        Gain crossover of ``gain * loop`` in rad/s.
    pm_deg : float
        Phase margin in degrees.
    slope_deg_per_decade : float
        Phase slope at ``wgc``.
    flat : FlatBand
        Band around ``wgc`` where the phase stays within ``CASE_FLAT_TOL_DEG``.
    spread_paper : OvershootSpread
        Over ``PAPER_GAINS`` times ``gain``; simulated on first use (then kept),
        so that a caller who needs only the frequency-domain figures does not
        pay for the step responses.
    spread_wide : OvershootSpread
        Over ``WIDE_GAINS`` times ``gain``; simulated on first use, as above.
    model : control.StateSpace or control.TransferFunction
        The rational model that is simulated (the dead time is kept apart,
        exact: ``delay``).
    delay : float
        Dead time of the loop in s.
    t_final : float
        Simulation horizon of the spreads in s.

    Examples
    --------
    >>> c = foptd_case("first_order")
    >>> sweep = c.steps()                       # the 21 responses behind spread_paper
    >>> sweep.y.shape, bool(sweep.gains[10] == c.gain)
    ((21, 2971), True)
    """

    name: str
    loop: Loop
    gain: float
    model_order: int
    model_error_db: float
    model_error_deg: float
    model_band: tuple
    wgc: float
    pm_deg: float
    slope_deg_per_decade: float
    flat: FlatBand
    model: ct.StateSpace | ct.TransferFunction
    delay: float
    t_final: float

    @functools.cached_property
    def spread_paper(self) -> OvershootSpread:
        return self.spread(PAPER_GAINS)

    @functools.cached_property
    def spread_wide(self) -> OvershootSpread:
        return self.spread(WIDE_GAINS)

    def spread(self, multipliers) -> OvershootSpread:
        """Overshoot spread of ``model`` (exact delay) over ``gain`` times ``multipliers``,
        on the case's horizon (``spread_paper`` and ``spread_wide`` keep theirs)."""
        return overshoot_spread(self.model, self.gain * np.asarray(multipliers, dtype=float),
                                delay=self.delay, t_final=self.t_final, warn=False)  # .stable

    def steps(self, multipliers=PAPER_GAINS):
        """Step responses of ``model`` (exact delay) at ``gain`` times ``multipliers``.

        Same horizon and step as the measurements; returns a
        :class:`fotools.simulate.StepSweep`.
        """
        sp = self.spread_paper
        gains = self.gain * np.asarray(multipliers, dtype=float)
        return closed_loop_steps(self.model, gains, delay=sp.delay, t_final=sp.t_final,
                                 dt=sp.dt, warn=False)  # see .stable


def dc_motor_controller() -> ct.TransferFunction:
    """The PI controller of eq. 18, :math:`1.64 + 2.64/s`.

    Examples
    --------
    >>> [float(c) for c in dc_motor_controller().num[0][0]]
    [1.64, 2.64]
    """
    return pid(1.64, 2.64, 0.0)


def foptd_controller() -> ct.TransferFunction:
    """The PID controller of eq. 23, :math:`0.364 + 0.22/s + 0.149 s` (ideal derivative).

    Examples
    --------
    >>> [float(c) for c in foptd_controller().num[0][0]]
    [0.149, 0.364, 0.22]
    """
    return pid(0.364, 0.22, 0.149)


def g_ph1() -> ct.TransferFunction:
    """The phase shaper of eq. 20, :math:`(s + 0.5)/(0.5 s + 1)` (first-order :math:`s^{1/3}`).

    Examples
    --------
    >>> [float(c) for c in g_ph1().den[0][0]]
    [0.5, 1.0]
    """
    return ct.tf([1.0, 0.5], [0.5, 1.0])


def dc_motor_loop(variant):
    """One loop of the DC-motor case at gain 1 (see the module docstring).

    Parameters
    ----------
    variant : {"pi", "gph1", "cascade_exact", "cascade_first_order"}

    Returns
    -------
    Loop

    Raises
    ------
    ValueError
        For an unknown variant.

    Examples
    --------
    >>> L = dc_motor_loop("cascade_exact")
    >>> [f.q for f in L.factors], [f.a for f in L.factors]
    ([0.33, -0.8, -0.99], [0.0, 5.8, 58.0])
    """
    base = dc_motor_controller() * dc_motor()
    if variant == "pi":
        return exact_loop(base)
    if variant == "gph1":
        return exact_loop(base * g_ph1())
    if variant == "cascade_exact":
        return exact_loop(base, FractionalFactor(0.33), FractionalFactor(-0.8, a=5.8),
                          FractionalFactor(-0.99, a=58.0))
    if variant == "cascade_first_order":
        return exact_loop(base * g_ph1() * shifted_shaper(-0.8, 5.8) * shifted_shaper(-0.99, 58.0))
    raise ValueError(f"variant must be one of {DC_MOTOR_VARIANTS}, got {variant!r}")


def foptd_loop(variant):
    """One loop of the dead-time case at gain 1 (see the module docstring).

    Parameters
    ----------
    variant : {"pid", "first_order", "exact", "carlson1", "carlson2", "carlson3"}

    Returns
    -------
    Loop
        With the exact 1 s dead time; the exact variant holds eq. 24's shaper as an
        :class:`~fotools.OffsetFactor`, the Carlson variants keep their high-order
        shaper in zero-pole form (a :class:`~fotools.ZpkFactor`).

    Raises
    ------
    ValueError
        For an unknown variant.

    Examples
    --------
    >>> foptd_loop("exact").delay, foptd_loop("carlson2").system.nstates   # 2 + 10 states
    (1.0, 12)
    """
    P = foptd()
    base = foptd_controller() * P.rational
    if variant == "pid":
        return exact_loop(base, delay=P.delay)
    if variant == "first_order":
        return exact_loop(base / offset_shaper(0.66, 1.0), delay=P.delay)
    if variant == "exact":
        return exact_loop(base, OffsetFactor(0.66, 1.0, power=-1), delay=P.delay)
    if variant in ("carlson1", "carlson2", "carlson3"):
        z, p, k = carlson_offset_zpk(Fraction(2, 3), 1.0, int(variant[-1]), about=1.0)
        return exact_loop(base, ZpkFactor(z, p, k), delay=P.delay)
    raise ValueError(f"variant must be one of {FOPTD_VARIANTS}, got {variant!r}")


@functools.lru_cache(maxsize=32)
def dc_motor_case(variant, *, crossover="pi") -> LoopCase:
    """Iso-damping measurements of one DC-motor loop.

    Parameters
    ----------
    variant : str
        One of :data:`DC_MOTOR_VARIANTS`.
    crossover : "pi", None or float, optional
        Nominal gain. ``"pi"`` (default): K set so that the loop crosses over
        where the PI loop does (0.265 rad/s), i.e. the shaper is added
        without changing the bandwidth. ``None``: K = 1, the loop as printed
        (the paper gives no gain for Fig. 2). A float: K set so that the loop
        crosses over at that frequency (rad/s).

    Returns
    -------
    LoopCase

    Raises
    ------
    ValueError
        For an unknown variant or a non-positive crossover.

    Notes
    -----
    The exact cascade (eq. 21) is simulated through Carlson realisations
    (n = 2) of its three factors; 0.33 is read as 1/3 and -0.99 as -1, and
    the resulting error is in ``model_error_deg``.

    Examples
    --------
    >>> c = dc_motor_case("pi")
    >>> round(c.wgc, 4), round(c.pm_deg, 1)
    (0.2649, 90.3)
    """
    loop = dc_motor_loop(variant)
    if crossover is None:
        gain = 1.0
    else:
        w_ref = (_first_crossover(dc_motor_loop("pi")) if crossover == "pi"
                 else _v.positive(crossover, "crossover"))
        gain = float(1.0 / loop.magnitude(w_ref)[0])
    return _measure(variant, loop, gain, n=_CARLSON_N_DC)


@functools.lru_cache(maxsize=16)
def foptd_case(variant) -> LoopCase:
    """Iso-damping measurements of one loop of the dead-time case (nominal gain 1).

    Parameters
    ----------
    variant : str
        One of :data:`FOPTD_VARIANTS`. ``"exact"`` is simulated through
        ``"carlson3"``'s model; its error against the exact shaper is reported.

    Returns
    -------
    LoopCase

    Examples
    --------
    >>> c = foptd_case("pid")
    >>> round(c.wgc, 3), round(c.pm_deg, 1)
    (1.033, 54.4)
    """
    loop = foptd_loop(variant)
    if variant == "exact":
        model = foptd_loop("carlson3")
        return _measure(variant, loop, 1.0, model=model)
    if variant.startswith("carlson"):  # a rational model of the exact shaper
        return _measure(variant, loop, 1.0, model=loop, reference=foptd_loop("exact"))
    return _measure(variant, loop, 1.0)


# -- private helpers ---------------------------------------------------------


def _first_crossover(loop: Loop):
    w = gain_crossover(loop, w_range=(1e-7, 1e4))
    if w.size == 0:
        raise ValueError("the loop has no gain crossover in (1e-7, 1e4) rad/s")
    return float(w[0])


def _measure(name, loop: Loop, gain, *, n=None, model=None, reference=None) -> LoopCase:
    scaled = loop.scaled(gain)
    wgc = _first_crossover(scaled)
    band = (wgc / 10.0, wgc * 10.0)
    pm = phase_margin_deg(scaled, wgc)
    slope = float(phase_slope(scaled, wgc)[0] * 180.0 / math.pi * math.log(10.0))
    flat = flat_band(scaled, wgc, CASE_FLAT_TOL_DEG)
    # the rational model that is simulated, and its error against the exact loop
    if model is not None:  # simulated through a rational model given in zero-pole form
        system, delay = model.system, model.delay
        err_db, err_deg = model_error(model, reference if reference is not None else loop,
                                      band=band)
    elif not loop.is_rational:
        real = realise(loop, n, band=band)
        system, delay = real.system, real.delay
        err_db, err_deg = real.max_gain_error_db, real.max_phase_error_deg
    else:
        system, delay = (loop.system if loop.factors else loop.rational), loop.delay
        err_db, err_deg = 0.0, 0.0
    order = system.nstates if isinstance(system, ct.StateSpace) else len(system.den[0][0]) - 1
    t_final = simulation_horizon(wgc, delay)
    # the step-response spreads are simulated when first read (LoopCase.spread_paper, ...)
    return LoopCase(name, loop, float(gain), int(order), float(err_db), float(err_deg), band,
                    wgc, pm, slope, flat, system, delay, t_final)
