"""LoopExplorer: the open-loop phase of plant x controller x shaper around crossover (ch. 6, 7)."""

from __future__ import annotations

import math
from typing import NamedTuple

import control as ct
import numpy as np
import traitlets as t

from .. import _validate as _v
from .. import shapers
from ..isodamping import (
    flat_band,
    gain_crossover,
    phase_margin_deg,
    phase_slope_deg_per_decade,
)
from ..loops import FractionalFactor, Loop, OffsetFactor
from ._base import Choice, Explorer, FiniteFloat, within
from ._describe import describe
from ._esm import bundle

__all__ = ["LoopExplorer", "Stage", "LoopNumbers", "LOOP_LIMITS"]

LOOP_LIMITS = {"q_max_abs": 0.99, "q_min_abs": 0.01, "a_max": 100.0, "K_min": 1e-3,
               "K_max": 1e5}
"""Slider bounds: every formula stays valid inside them (q != 0, a >= 0, K > 0)."""

_OMEGA = (1e-2, 1e3)  # default frequency range, rad/s
_DELAY_LAG_DEG = 720.0  # a loop with dead time L is drawn up to where L alone lags this much
_MIN_DECADES = 3.0
_MAX_BAND_DECADES = _v.MAX_DECADES / 2  # the widest search of fotools.flat_band on each side


class Stage(NamedTuple):
    r"""One shaper stage: ``(s + a)^q`` (``form="shifted"``) or ``(s^q + a)^power``.

    ``form="offset"`` with ``power=-1`` is the shaper :math:`1/(s^q + a)` of eq. 24.
    """

    q: float
    a: float = 0.0
    form: str = "shifted"
    power: int = 1


class LoopNumbers(NamedTuple):
    """Live numbers of a loop: crossover (rad/s), phase margin and slope, flat band."""

    wgc: float
    pm_deg: float
    slope_deg_per_decade: float
    band: tuple[float, float]


class LoopExplorer(Explorer):
    r"""Sliders for each shaper stage's q and a, the number of stages and the loop gain.

    The front end draws the open-loop magnitude and continuous phase of
    :math:`K\,G_p(s)\,G_c(s)\prod_k G_{ph,k}(s)\,e^{-sL}` and shows the gain
    crossover, the phase margin, the phase slope there (deg/decade) and the
    flat band, the widest interval around crossover where the phase stays
    within ``tol_deg`` of its value at crossover. Stages are exact fractional
    factors, or their first-order realisations (eq. 9, 11).

    Parameters
    ----------
    plant : control.TransferFunction or fotools.DeadTimePlant
        The plant; a :class:`~fotools.plants.DeadTimePlant` brings its dead time.
    controller : control.TransferFunction
        The controller (a PID may be improper).
    stages : sequence of Stage or (q, a) tuples
        One to three shaper stages; a tuple ``(q, a)`` is ``Stage(q, a)``.
    delay : float, optional
        Extra dead time in seconds, >= 0.
    K : float, optional
        Loop gain multiplier, in [1e-3, 1e5] (a log slider).
    n_stages : int, optional
        Stages switched on at first (default: all).
    realisation : {"exact", "first-order"}, optional
        Shaper realisation at first.
    tol_deg : float, optional
        Phase tolerance of the flat band, degrees.
    omega : (float, float), optional
        Frequency range in rad/s. Default: 1e-2 to 1e3, and for a loop with a
        dead time L, 1e-2 to 4 pi / L (at least three decades), where the
        dead time alone lags 720 degrees: beyond it the phase only keeps
        falling, and a full range would squash the crossover region flat
        (to 1e3 rad/s a 1 s delay lags some 57000 degrees). At most 30
        decades wide (the range :func:`fotools.gain_crossover` scans).
    n_freq : int, optional
        Number of frequencies drawn (the update target is 400).

    Raises
    ------
    ValueError
        If a stage or gain is outside the slider bounds :data:`LOOP_LIMITS`,
        there are not 1-3 stages, or ``omega`` spans more than 30 decades.

    Notes
    -----
    Eq. 16, 20, 21 (DC motor) and 22-24 (dead-time plant) of the paper.

    Examples
    --------
    >>> import fotools as fo
    >>> w = LoopExplorer(fo.dc_motor(), fo.pid(1.64, 2.64, 0),
    ...                  stages=[(0.33, 0.0), (-0.8, 5.8), (-0.99, 58.0)], K=300.0)
    >>> nums = w.numbers()
    >>> round(nums.wgc, 4), round(nums.pm_deg, 2)
    (0.2077, 118.1)
    """

    _esm = bundle("loop.js")
    _state_names = ("K", "n_stages", "realisation", "stages")

    plant_num = t.List(t.Float())
    plant_den = t.List(t.Float())
    ctrl_num = t.List(t.Float())
    ctrl_den = t.List(t.Float())
    delay = FiniteFloat(0.0)
    #: plant x controller and the dead time, as the front end evaluates them (:func:`describe`)
    factors = t.List(t.Dict()).tag(sync=True)
    stages = t.List(t.Dict()).tag(sync=True)
    n_stages = t.Int(1).tag(sync=True)
    K = FiniteFloat(1.0).tag(sync=True)
    realisation = Choice(["exact", "first-order"], "exact").tag(sync=True)
    tol_deg = t.Float(2.0).tag(sync=True)

    def __init__(self, plant, controller, stages, *, delay=0.0, K=1.0, n_stages=None,
                 realisation="exact", tol_deg=2.0, omega=None, n_freq=400):
        if hasattr(plant, "rational") and hasattr(plant, "delay"):  # DeadTimePlant
            plant, delay = plant.rational, float(plant.delay) + _v.nonnegative(delay, "delay")
        plant = _v.siso_tf(plant, "plant")
        controller = _v.siso_tf(controller, "controller")
        delay = _v.nonnegative(delay, "delay")
        specs = [_stage(s, i) for i, s in enumerate(stages)]
        if not 1 <= len(specs) <= 3:
            raise ValueError(f"stages must hold 1 to 3 stages, got {len(specs)}")
        n_stages = len(specs) if n_stages is None else _v.integer(
            n_stages, "n_stages", minimum=1, maximum=len(specs))
        Kv = within(_v.positive(K, "K"), LOOP_LIMITS["K_min"], LOOP_LIMITS["K_max"], "K")
        if realisation not in ("exact", "first-order"):
            raise ValueError(f"realisation must be 'exact' or 'first-order', got {realisation!r}")
        omega = _default_omega(delay) if omega is None else omega
        lo, hi = (_v.positive(x, f"omega[{i}]") for i, x in enumerate(omega))
        if hi > lo:  # (high <= low is refused by Explorer) what fotools.gain_crossover scans
            _v.decade_span(lo, hi, "omega")
        pn, pd = _coeffs(plant, "plant")
        cn, cd = _coeffs(controller, "controller")
        super().__init__(
            omega=omega, n_freq=n_freq, limits=dict(LOOP_LIMITS), plant_num=pn, plant_den=pd,
            ctrl_num=cn, ctrl_den=cd, delay=delay, stages=specs, n_stages=n_stages, K=Kv,
            realisation=realisation, tol_deg=_v.positive(tol_deg, "tol_deg"),
        )

    @t.validate("stages")
    def _valid_stages(self, proposal):
        out = []
        for i, st in enumerate(proposal["value"]):
            st = dict(st)
            q = _v.real_scalar(st["q"], f"q{i + 1}")
            mag = self._clamped(abs(q), LOOP_LIMITS["q_min_abs"], LOOP_LIMITS["q_max_abs"],
                                f"|q{i + 1}|")
            st["q"] = math.copysign(mag, q)
            st["a"] = self._clamped(st["a"], 0.0, LOOP_LIMITS["a_max"], f"a{i + 1}")
            out.append(st)
        return out

    @t.validate("K")
    def _valid_K(self, proposal):
        return self._clamped(proposal["value"], LOOP_LIMITS["K_min"], LOOP_LIMITS["K_max"], "K")

    @t.validate("n_stages")
    def _valid_n_stages(self, proposal):
        n, top = proposal["value"], len(self.stages)
        value = min(max(n, 1), top)
        if value != n:
            self.message = f"n_stages = {n} is outside [1, {top}]; clamped to {value}"
        elif self.message.startswith("n_stages = "):  # a valid value clears the clamping note
            self.message = ""
        return value

    @t.validate("delay")
    def _valid_delay(self, proposal):
        return _v.nonnegative(proposal["value"], "delay")

    @t.observe("plant_num", "plant_den", "ctrl_num", "ctrl_den", "delay")
    def _describe_plant_and_controller(self, change):
        rational = ct.tf(self.plant_num, self.plant_den) * ct.tf(self.ctrl_num, self.ctrl_den)
        self.factors = describe(Loop(rational=rational, delay=self.delay))

    # -- fotools side ---------------------------------------------------------
    def exact_parts(self) -> tuple[Loop, list[dict]]:
        """The current loop without its offset stages, and those stages."""
        s_plant = ct.tf(self.plant_num, self.plant_den)
        s_ctrl = ct.tf(self.ctrl_num, self.ctrl_den)
        rational = self.K * s_plant * s_ctrl
        factors, offsets = [], []
        for st in self.stages[: self.n_stages]:
            if self.realisation == "first-order":
                section = _first_order(st)
                rational = rational * (section if st["power"] > 0 else 1 / section)
            elif st["form"] == "offset":
                offsets.append(st)
            else:
                factors.append(FractionalFactor(st["q"] * st["power"], a=st["a"]))
        return Loop(rational=rational, factors=tuple(factors), delay=self.delay), offsets

    def loop(self) -> Loop:
        """The current loop as a :class:`fotools.Loop`: the loop of :meth:`exact_parts`
        times its offset stages (:class:`fotools.OffsetFactor`)."""
        base, offsets = self.exact_parts()
        return base.times(*(OffsetFactor(o["q"], o["a"], power=o["power"]) for o in offsets))

    def response(self, omega) -> np.ndarray:
        """Complex open-loop response at ``omega`` (rad/s), from :meth:`loop`."""
        return self.loop().response(omega)

    def phase_rad(self, omega) -> np.ndarray:
        """Continuous open-loop phase in radians at ``omega`` (rad/s), from :meth:`loop`."""
        return self.loop().phase_rad(omega)

    def log_derivative(self, omega) -> np.ndarray:
        """Analytic d ln L/d ln omega (imaginary part: phase slope in rad per neper)."""
        return self.loop().log_derivative(omega)

    def numbers(self) -> LoopNumbers:
        """Crossover, phase margin, phase slope and flat band, computed with fotools.

        The crossover is the first downward one of :func:`fotools.gain_crossover` in the
        widget's frequency range; the margin and slope are :func:`fotools.phase_margin_deg`
        and :func:`fotools.isodamping.phase_slope_deg_per_decade` there, and the band is
        :func:`fotools.flat_band` at ``tol_deg``, cut to the frequency range (an edge the
        search does not reach is the end of the range, as the page draws it). NaN when
        the loop does not cross over in the range.
        """
        loop = self.loop()
        lo, hi = self.omega_range
        down = [w for w in gain_crossover(loop, w_range=(lo, hi))
                if np.real(loop.log_derivative(w))[0] < 0]  # |L| falls through 1
        if not down:
            nan = float("nan")
            return LoopNumbers(nan, nan, nan, (nan, nan))
        wgc = float(down[0])
        decades = min(max(math.log10(hi / wgc), math.log10(wgc / lo)), _MAX_BAND_DECADES)
        fb = flat_band(loop, wgc, self.tol_deg, decades=decades)
        band = (max(fb.w_low, lo), min(fb.w_high, hi))
        return LoopNumbers(wgc, phase_margin_deg(loop, wgc),
                           float(phase_slope_deg_per_decade(loop, wgc)[0]), band)

    def plot(self, ax=None):
        """Static view of the current state: open-loop phase, flat band, crossover.

        For readers without JavaScript; returns the matplotlib Axes.
        """
        import matplotlib.pyplot as plt

        ax = ax if ax is not None else plt.figure(figsize=(6.4, 3.2)).add_subplot()
        w = np.geomspace(*self.omega_range, self.n_freq)
        nums = self.numbers()
        ax.semilogx(w, np.degrees(self.phase_rad(w)), label="open-loop phase")
        if math.isfinite(nums.wgc):
            ax.axvspan(*nums.band, color="C2", alpha=0.2,
                       label=f"flat band (±{self.tol_deg:g} deg)")
            ax.axvline(nums.wgc, color="0.4", ls="--",
                       label=f"crossover {nums.wgc:.3g} rad/s, PM {nums.pm_deg:.1f} deg")
        ax.set_xlabel("omega (rad/s)")
        ax.set_ylabel("phase (deg)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize="small")
        return ax

    def kernel_numbers(self) -> dict:
        nums = self.numbers()
        return {"wgc": nums.wgc, "pm_deg": nums.pm_deg,
                "slope_deg_per_decade": nums.slope_deg_per_decade, "band": list(nums.band)}


def _default_omega(delay: float) -> tuple[float, float]:
    """The default frequency range (rad/s): see ``omega`` in :class:`LoopExplorer`."""
    lo, hi = _OMEGA
    if delay > 0:
        hi = min(hi, math.radians(_DELAY_LAG_DEG) / delay)
        lo = min(lo, hi / 10**_MIN_DECADES)
    return lo, hi


def _stage(spec, i: int) -> dict:
    st = Stage(*spec) if isinstance(spec, tuple) and not isinstance(spec, Stage) else spec
    if not isinstance(st, Stage):
        raise TypeError(f"stages[{i}] must be a Stage or a (q, a) tuple, got {spec!r}")
    q = _v.order_q(st.q, f"stages[{i}].q")
    within(abs(q), LOOP_LIMITS["q_min_abs"], LOOP_LIMITS["q_max_abs"], f"|stages[{i}].q|")
    a = within(_v.nonnegative(st.a, f"stages[{i}].a"), 0.0, LOOP_LIMITS["a_max"], f"stages[{i}].a")
    if st.form not in ("shifted", "offset"):
        raise ValueError(f"stages[{i}].form must be 'shifted' or 'offset', got {st.form!r}")
    if st.power not in (1, -1):
        raise ValueError(f"stages[{i}].power must be 1 or -1, got {st.power!r}")
    return {"q": q, "a": a, "form": st.form, "power": int(st.power)}


def _coeffs(sys: ct.TransferFunction, name: str) -> tuple[list[float], list[float]]:
    """The coefficient lists the front end needs (fotools' one tf_coefficients)."""
    num, den = _v.tf_coefficients(sys, name)
    return [float(x) for x in num], [float(x) for x in den]


def _first_order(st: dict) -> ct.TransferFunction:
    """First-order realisation of one stage (eq. 9 or eq. 11), from :mod:`fotools.shapers`."""
    build = shapers.offset_shaper if st["form"] == "offset" else shapers.shifted_shaper
    return build(st["q"], st["a"])

