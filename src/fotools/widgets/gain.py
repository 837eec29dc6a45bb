r"""GainExplorer: drag the loop gain and watch the step responses (chapters 6 and 7).

The loop gain only scales the open loop, so each loop is discretised once, in
Python, and the browser re-runs the unity-feedback loop for the current gain.
The widget state carries what :func:`fotools.simulate.closed_loop_step` itself uses:

* with a dead time, the first-order-hold matrices ``Phi, G0, G1`` of the
  rational part, ``c``, ``D`` and the delay in steps; the front end runs the
  same delay-line recursion (left and right limits of the error at jumps);
* without a dead time, the continuous ``A, B, C, D``; the front end forms the
  closed loop for the current gain and discretises it exactly (zero-order hold
  by a matrix exponential), as :func:`fotools.simulate.closed_loop_step` does.

Stability is decided in Python with the same test as
:func:`fotools.simulate.closed_loop_step` and shipped as the intervals of stable gains,
so the page never draws a diverging curve as if it were a response.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import control as ct
import numpy as np
import traitlets as t

from .. import _validate as _v
from .._delayline import SampledLoop, rational_ss, step_size
from .._statespace import dc_gain
from ..isodamping import overshoot_spread, step_metrics
from ..simulate import closed_loop_steps
from ._base import Explorer, FiniteFloat
from ._esm import bundle

__all__ = ["GainExplorer", "GainNumbers", "GAIN_LIMITS"]

GAIN_LIMITS = {"K_min": 0.5, "K_max": 2.0}
"""Slider bounds of the relative gain K/K_n (0.5x to 2x of nominal)."""

#: Relative gains of the spread shown beside the slider: 21 values, log-spaced over 0.5x-2x.
SPREAD_GAINS = tuple(float(x) for x in np.round(np.geomspace(0.5, 2.0, 21), 12))
_GRID = 121  # relative gains scanned for a change of stability (then bisected)


class GainNumbers(NamedTuple):
    """Live numbers at the current gain (NaN overshoot where the loop is unstable)."""

    unshaped_pct: float
    shaped_pct: float
    unshaped_stable: bool
    shaped_stable: bool


GainNumbers.unshaped_pct.__doc__ = "Overshoot of the unshaped loop in % (float, NaN if unstable)."
GainNumbers.shaped_pct.__doc__ = "Overshoot of the shaped loop in % (float, NaN if unstable)."
GainNumbers.unshaped_stable.__doc__ = "Whether the unshaped loop is stable (bool)."
GainNumbers.shaped_stable.__doc__ = "Whether the shaped loop is stable (bool)."


class GainExplorer(Explorer):
    r"""A slider for the loop gain, with the step responses of an unshaped and a shaped loop.

    The front end draws both closed-loop step responses at :math:`K K_n`
    (each loop has its own nominal gain :math:`K_n`), faint traces at the ends
    of the range (0.5 and 2 times), the overshoot of each loop at the current
    gain and the overshoot spread over the range (21 log-spaced gains, from
    :func:`fotools.isodamping.overshoot_spread`). No kernel is needed: the simulation is
    the algorithm of :func:`fotools.simulate.closed_loop_step`, run in the page.

    Parameters
    ----------
    unshaped, shaped : control.TransferFunction or control.StateSpace
        Proper rational open loops at unit gain (a high-order realised shaper
        is best passed as a state-space cascade).
    delay : float, optional
        Dead time in s, >= 0, held exactly (a delay line of ``delay/dt`` steps).
    nominal : (float, float), optional
        Nominal gains :math:`K_n` of the two loops.
    t_final : float
        Horizon in s.
    dt : float, optional
        Step in s (default: about ``t_final/3000``, a whole fraction of the delay).
    K : float, optional
        Initial relative gain :math:`K/K_n`, in [0.5, 2].
    labels : (str, str), optional
        Names of the two loops.
    shaper_order : int, optional
        Order of the realised shaper (default: the difference of the two
        models' orders), stated by the widget.
    shaper : str, optional
        What the shaper is and how it was realised, stated by the widget.

    Raises
    ------
    ValueError
        For gains outside the slider bounds, a bad step or horizon, or an
        ill-posed loop (as :func:`fotools.simulate.closed_loop_step`).

    Notes
    -----
    Iso-damping (Fig. 2 and Fig. 4 of the paper): the overshoot should stay
    constant as the gain moves. With the realised shaper of eq. 21 or eq. 24.

    Stability uses the test of :func:`fotools.simulate.closed_loop_step` (spectral
    radius of the sampled delay loop, or the closed-loop eigenvalues without
    delay) at 121 log-spaced gains over the range, each change of verdict
    bisected to 1e-12; a window of instability narrower than the grid step
    (1.2 %) would be missed. The shipped intervals are what the page marks.

    Examples
    --------
    >>> import control as ct
    >>> w = GainExplorer(ct.tf([1], [1, 1, 0]), ct.tf([1], [1, 2, 0]), t_final=30.0, dt=0.01)
    >>> w.n_steps, w.loops[0]["kind"], w.loops[0]["order"]
    (3000, 'zoh', 2)
    >>> nums = w.numbers()                  # zeta = 0.5: 16.3 % overshoot
    >>> round(nums.unshaped_pct, 1), nums.shaped_stable
    (16.3, True)
    """

    _esm = bundle("gain.js")
    _state_names = ("K",)

    K = FiniteFloat(1.0).tag(sync=True)
    loops = t.List(t.Dict()).tag(sync=True)
    dt = t.Float(0.01).tag(sync=True)
    n_steps = t.Int(1).tag(sync=True)
    delay = FiniteFloat(0.0).tag(sync=True)
    delay_steps = t.Int(0).tag(sync=True)
    shaper = t.Unicode("").tag(sync=True)
    spread_gains = t.List(t.Float()).tag(sync=True)

    def __init__(self, unshaped, shaped, *, delay=0.0, nominal=(1.0, 1.0), t_final, dt=None,
                 K=1.0, labels=("unshaped", "shaped"), shaper_order=None, shaper=""):
        delay = _v.nonnegative(delay, "delay")
        t_final = _v.positive(t_final, "t_final")
        K = _v.positive(K, "K")
        if not GAIN_LIMITS["K_min"] <= K <= GAIN_LIMITS["K_max"]:
            raise ValueError(f"K must be in [{GAIN_LIMITS['K_min']}, {GAIN_LIMITS['K_max']}] "
                             f"(relative to nominal), got {K!r}")
        try:
            k_n = [_v.positive(g, "nominal") for g in nominal]
            names = [str(s) for s in labels]
        except TypeError as err:
            raise TypeError("nominal and labels must be pairs") from err
        if len(k_n) != 2 or len(names) != 2:
            raise ValueError(f"nominal and labels must be pairs, got {nominal!r}, {labels!r}")
        parts, delays = [], []
        for L, name in ((unshaped, "unshaped"), (shaped, "shaped")):
            if isinstance(L, ct.TransferFunction):
                L = _v.proper_tf(L, name)
            A, B, C, D, total = rational_ss(L, delay)  # a Loop brings its own delay
            parts.append((A, B, C, D))
            delays.append(total)
        if not math.isclose(delays[0], delays[1], rel_tol=1e-12, abs_tol=1e-15):
            raise ValueError(f"the two loops must have the same dead time, got {delays}")
        delay = delays[0]
        dt, m = step_size(dt, delay, t_final)
        n_steps = max(int(math.ceil(t_final / dt - 1e-9)), 1)
        self._models = []
        loops = []
        for i, (A, B, C, D) in enumerate(parts):
            lo, hi = (k_n[i] * GAIN_LIMITS[k] for k in ("K_min", "K_max"))
            if D < 0 and lo <= -1.0 / D <= hi:
                raise ValueError(f"{names[i]}: the loop is ill-posed (1 + K D = 0) at "
                                 f"K = {-1.0 / D!r}, inside the slider's range [{lo}, {hi}]")
            self._models.append(ct.ss(A, B, C, D))
            loops.append(_loop_state(A, B, C, D, k_n[i], names[i], dt, m, n_steps, delay))
        for i, loop in enumerate(loops):
            res = _spread(self._models[i], loop["nominal"], SPREAD_GAINS, delay, t_final, dt)
            loop["spread_pct"] = float(res.spread_pct) if math.isfinite(res.spread_pct) else None
            loop["spread_unstable"] = int(np.sum(~res.stable))
            top = np.nanmax(res.overshoot_pct) if np.any(res.stable) else math.nan
            loop["spread_max_pct"] = float(top) if math.isfinite(top) else None
        if shaper_order is None:
            shaper_order = loops[1]["order"] - loops[0]["order"]
        self._shaper_order = _v.integer(shaper_order, "shaper_order", minimum=0)
        self._t_final = t_final
        super().__init__(omega=(1e-3, 1e3), n_freq=16, limits=dict(GAIN_LIMITS), K=K,
                         loops=loops, dt=dt, n_steps=n_steps, delay=delay, delay_steps=m,
                         shaper=_describe(shaper, self._shaper_order, loops[1]["order"],
                                          loops[1]["label"]),
                         spread_gains=list(SPREAD_GAINS))

    @classmethod
    def from_cases(cls, unshaped, shaped, *, t_final=None, dt=None, K=1.0, labels=None,
                   shaper=""):
        """The explorer for two loops of a case study (:mod:`fotools.paper.cases`).

        Parameters
        ----------
        unshaped, shaped : fotools.paper.cases.LoopCase
            E.g. ``foptd_case("pid")`` and ``foptd_case("carlson3")``; each
            brings its simulated model, its nominal gain and the dead time.
        t_final : float, optional
            Horizon in s (default: the shorter of the two cases' horizons).
        dt, K, shaper
            As in :class:`GainExplorer`.
        labels : (str, str), optional
            Names of the loops (default: the cases' variant names).

        Examples
        --------
        >>> from fotools.paper.cases import foptd_case
        >>> w = GainExplorer.from_cases(foptd_case("pid"), foptd_case("first_order"))
        >>> w.dt, w.delay_steps, w.n_steps, w.loops[1]["order"]
        (0.02, 50, 3000, 3)
        """
        delay = unshaped.spread_paper.delay
        if shaped.spread_paper.delay != delay:
            raise ValueError(f"the two cases must have the same dead time, got {delay} and "
                             f"{shaped.spread_paper.delay}")
        if t_final is None:
            t_final = min(unshaped.spread_paper.t_final, shaped.spread_paper.t_final)
        return cls(unshaped.model, shaped.model, delay=delay,
                   nominal=(unshaped.gain, shaped.gain), t_final=t_final, dt=dt, K=K,
                   labels=labels or (unshaped.name, shaped.name), shaper=shaper)

    @t.validate("K")
    def _valid_K(self, proposal):
        return self._clamped(proposal["value"], GAIN_LIMITS["K_min"], GAIN_LIMITS["K_max"], "K")

    # -- fotools side ---------------------------------------------------------
    @property
    def models(self) -> tuple[ct.StateSpace, ct.StateSpace]:
        """The two rational open loops at unit gain (the dead time is ``delay``)."""
        return tuple(self._models)

    @property
    def t_final(self) -> float:
        """Simulation horizon in s."""
        return self._t_final

    def spread(self, i: int, gains=None):
        """:func:`fotools.isodamping.overshoot_spread` of loop ``i`` (0 unshaped, 1 shaped) at
        ``gains``.

        ``gains`` are relative to that loop's nominal gain (default: the 21
        gains of the range); same horizon and step as the widget.
        """
        return _spread(self._models[i], self.loops[i]["nominal"],
                       SPREAD_GAINS if gains is None else gains, self.delay, self._t_final,
                       self.dt)

    def numbers(self) -> GainNumbers:
        """Overshoot of each loop at the current gain, with fotools."""
        res = [self.spread(i, [self.K]) for i in (0, 1)]
        return GainNumbers(float(res[0].overshoot_pct[0]), float(res[1].overshoot_pct[0]),
                           bool(res[0].stable[0]), bool(res[1].stable[0]))

    def kernel_numbers(self) -> dict:
        nums = self.numbers()
        return {"overshoot_pct": [nums.unshaped_pct, nums.shaped_pct],
                "stable": [nums.unshaped_stable, nums.shaped_stable]}

    def plot(self, ax=None):
        """Static view: both step responses at the current gain, faint at the ends of the range.

        For readers without JavaScript; unstable responses are not drawn (the
        legend says so). The time axis ends as the page's does (gain.js's
        ``plotHorizon``): the slowest drawn response's 2 % settling time plus
        10 %, rounded up to a whole number of tick steps, at most ``t_final``.
        Returns the matplotlib Axes.
        """
        import matplotlib.pyplot as plt

        ax = ax if ax is not None else plt.figure(figsize=(6.4, 3.4)).add_subplot()
        ends = (GAIN_LIMITS["K_min"], GAIN_LIMITS["K_max"])
        settled = []
        for i, loop in enumerate(self.loops):
            color = ("C0", "C2")[i]  # as the page (gain.js LOOP_COLORS)
            rels = (ends[0], self.K, ends[1])
            res = self.spread(i, rels)
            sweep = _sweep(self, i, rels)
            faint = [rels[j] for j in (0, 2) if res.stable[j]]
            labels = {j: (f"{loop['label']} at {' and '.join(f'{r:g}' for r in faint)} K_n")
                      for j in (0, 2) if res.stable[j]}
            if res.stable[0] and res.stable[2]:
                labels[2] = None  # one legend entry for both faint traces
            labels[1] = (f"{loop['label']} at {self.K:g} K_n, overshoot "
                         f"{res.overshoot_pct[1]:.1f} %")
            for j, rel in enumerate(rels):
                if not res.stable[j]:
                    ax.plot([], [], color=color, lw=0.8, alpha=0.35,
                            label=f"{loop['label']}: unstable at {rel:g} K_n, not drawn")
                    continue
                ax.plot(sweep.t, sweep.y[j], color=color, lw=1.8 if j == 1 else 0.8,
                        alpha=1.0 if j == 1 else 0.35, label=labels[j])
                settled.append(step_metrics(sweep.t, sweep.y[j], 1.0).settling_time)
        if settled:
            ax.set_xlim(0.0, _plot_horizon(settled, self._t_final))
        ax.set_xlabel("t (s)")
        ax.set_ylabel("output y")
        ax.set_ylim(0, 2)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="x-small")
        return ax


# -- private helpers ---------------------------------------------------------


def _plot_horizon(settling_times, t_final: float) -> float:
    """Where a step plot's time axis ends: the slowest 2 % settling time plus 10 %, rounded
    up to a whole number of tick steps (a step of 1, 2 or 5 times a power of ten, about a
    quarter of it), at most ``t_final``; ``t_final`` if a response never settles (NaN).

    The front end's ``plotHorizon`` (gain.js) applies the same rule to the sampled
    responses, so the live plot and the static figure end at the same time.

    Examples
    --------
    >>> _plot_horizon([12.03, 25.93], 100.0)   # 28.5 s, steps of 10 s
    30.0
    >>> _plot_horizon([3.92], 100.0), _plot_horizon([15.16], 16.0)   # 4.3 s in steps of 2
    (6.0, 16.0)
    >>> _plot_horizon([float("nan")], 60.0)                        # one never settles
    60.0
    """
    times = [float(x) for x in settling_times]
    if not times or not all(math.isfinite(x) for x in times):
        return float(t_final)
    need = 1.1 * max(times)
    if need <= 0:
        return float(t_final)
    mag = 10.0 ** math.floor(math.log10(need / 4))
    step = next(f * mag for f in (1, 2, 5, 10) if f * mag >= need / 4 * (1 - 1e-12))
    return float(min(math.ceil(need / step - 1e-9) * step, t_final))


def _loop_state(A, B, C, D, nominal, label, dt, m, n_steps, delay) -> dict:
    """What the front end needs for one loop: its matrices and its stable gains."""
    n = A.shape[0]
    state = {"label": label, "nominal": float(nominal), "order": int(n), "D": float(D)}
    l0 = dc_gain(ct.ss(A, B, C, D))
    state["dc_gain"] = None if math.isinf(l0) else float(l0)  # null: integrator, y -> 1
    loop = SampledLoop(A, B, C, D, dt, m)  # closed_loop_step's model and stability test
    if m:
        state.update(kind="foh", Phi=_flat(loop.Phi), G0=_flat(loop.G0), G1=_flat(loop.G1),
                     c=_flat(loop.c))
    else:
        state.update(kind="zoh", A=_flat(A), B=_flat(B), C=_flat(C))

    def stable(rel):
        return loop.stable(rel * nominal)

    state["stable_intervals"] = _stable_intervals(stable)
    return state


def _stable_intervals(stable) -> list[list[float]]:
    """Intervals of relative gain in [0.5, 2] where ``stable`` holds (grid, then bisection)."""
    grid = [float(g) for g in np.geomspace(GAIN_LIMITS["K_min"], GAIN_LIMITS["K_max"], _GRID)]
    flags = [bool(stable(g)) for g in grid]

    def boundary(ok, bad):  # the last stable gain between a stable and an unstable one
        while abs(bad - ok) > 1e-12 * bad:
            mid = 0.5 * (ok + bad)
            ok, bad = (mid, bad) if stable(mid) else (ok, mid)
        return ok

    out, k = [], 0
    while k < _GRID:
        if not flags[k]:
            k += 1
            continue
        j = k
        while j + 1 < _GRID and flags[j + 1]:
            j += 1
        lo = grid[0] if k == 0 else boundary(grid[k], grid[k - 1])
        hi = grid[-1] if j == _GRID - 1 else boundary(grid[j], grid[j + 1])
        out.append([lo, hi])
        k = j + 1
    return out


def _spread(model, nominal, rel, delay, t_final, dt):
    gains = np.asarray(rel, dtype=float) * nominal
    return overshoot_spread(model, gains, delay=delay, t_final=t_final, dt=dt,
                            warn=False)  # recorded in .stable


def _sweep(w: GainExplorer, i: int, rel):
    return closed_loop_steps(w.models[i], np.asarray(rel) * w.loops[i]["nominal"],
                             delay=w.delay, t_final=w.t_final, dt=w.dt, warn=False)


def _flat(a) -> list[float]:
    return [float(x) for x in np.asarray(a, dtype=float).ravel()]


def _describe(text: str, shaper_order: int, model_order: int, label: str) -> str:
    # named by the loop it belongs to: when both loops are shaped (the comparison
    # chapter), "the shaped loop" would leave the reader guessing which one
    base = f"{label}: shaper of order {shaper_order}, {model_order} states in its loop"
    return f"{text}; {base}" if text else base
