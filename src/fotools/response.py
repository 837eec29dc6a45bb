r"""One step response and one stability verdict for any loop: :func:`step` and :func:`stable`.

Both take anything :func:`fotools.as_loop` takes and choose the engine from the loop, so
that a caller never picks among the library's engines by the loop's kind:

* :func:`step` returns one result type, :class:`StepResponse` (python-control's
  ``TimeResponseData`` with the left limits, an error estimate and the method riding
  along). A rational loop, with or without an exact delay, on a uniform time grid from 0
  is marched by the delay line (:func:`fotools.simulate.closed_loop_step`: exact at the samples
  without delay, where the input is the step; with a delay the delayed error is held
  over each step, an error of order dt); every other loop or grid is inverted exactly by
  :func:`fotools.timeresponse.fractional_step` (Talbot's contour, or product integration).
* :func:`stable` returns one :class:`Stability` verdict and names its method: the Routh
  array of the closed-loop polynomial for a rational loop without delay given as a
  transfer function, the eigenvalues of the closed-loop state matrix for a rational loop
  in zero-pole form, and the argument principle on the exact loop
  (:func:`fotools.matignon.loop_stable`) for a loop with a delay or fractional factors.
"""

from __future__ import annotations

from typing import NamedTuple

import control as ct
import numpy as np

from . import _validate as _v
from .loops import Loop, as_loop
from .matignon import loop_stable
from .routh import routh_array
from .simulate import closed_loop_step
from .timeresponse import fractional_step

__all__ = ["StepResponse", "Stability", "step", "stable"]

#: the methods :func:`step` takes
STEP_METHODS = ("auto", "march", "talbot", "product-integration")
_T_MAX_S = 1e6  # the longest horizon, s (fractional_step's, and the march's)


class StepResponse(ct.TimeResponseData):
    """A closed-loop unit-step response: python-control's ``TimeResponseData`` and more.

    ``time`` and ``outputs`` are python-control's: ``resp.time`` and ``resp.outputs`` are
    1-D arrays (right limits at jumps), and ``resp.plot()`` works.

    Attributes
    ----------
    y_left : numpy.ndarray
        Left limits :math:`y(t^-)` at the times: equal to ``y`` where the response is
        continuous, different before a jump (at t = 0, and at multiples of the delay for
        a biproper loop with delay). A peak can sit at a left limit.
    error : numpy.ndarray
        Estimated error at each time (NaN for the march, which does not estimate it: it
        is exact at the samples without delay, of order dt with one).
    method : str
        The engine used: ``"march"``, ``"talbot"``, ``"product-integration"`` or both
        of the last two joined by ``"+"`` when ``"auto"`` used each at some times.
    K : float
        The loop gain.
    """

    def __init__(self, t, y, *, y_left, error, method, K):
        super().__init__(np.asarray(t, dtype=float), np.asarray(y, dtype=float),
                         inputs=np.ones(np.size(t)), issiso=True,
                         title=f"Closed-loop step response, K = {K:g} ({method})")
        self.y_left = np.asarray(y_left, dtype=float)
        self.error = np.asarray(error, dtype=float)
        self.method = method
        self.K = float(K)


class Stability(NamedTuple):
    """The closed loop's stability verdict, and how it was reached."""

    stable: bool
    """True if every closed-loop pole lies in the open left half-plane."""
    rhp_poles: int
    """Closed-loop poles with Re s > 0 (or on the axis, for the Routh array)."""
    method: str
    """``"routh"``, ``"eigenvalues"`` or ``"argument principle"``."""


def step(loop, *, K=1.0, t, method="auto") -> StepResponse:
    r"""Unit-step response of :math:`KL/(1 + KL)`, for any loop.

    Parameters
    ----------
    loop : Loop, control.TransferFunction, control.StateSpace, DeadTimePlant or a factor
        The open loop (:func:`fotools.as_loop`); fractional factors and the delay exact.
    K : float, optional
        Loop gain, not 0.
    t : array_like
        Times in s: 1-D, increasing, >= 0, at most 1e6 s.
    method : {"auto", "march", "talbot", "product-integration"}, optional
        ``"march"``: the delay line of :func:`fotools.simulate.closed_loop_step` (a rational loop,
        ``t`` uniform from 0, the delay a whole number of steps). ``"talbot"`` and
        ``"product-integration"``: :func:`fotools.timeresponse.fractional_step`. ``"auto"`` marches
        when it can, and inverts otherwise.

    Returns
    -------
    StepResponse

    Raises
    ------
    ValueError
        For a bad ``K``, ``t`` or ``method``, or ``"march"`` on a loop or grid it does
        not apply to (the message says which).

    See Also
    --------
    stable : the verdict on the same closed loop.
    fotools.report.measure : the step's overshoot as a supremum, with the loop's other numbers.

    Examples
    --------
    The delay-free loop :math:`1/(s(s + 1))` (damping 0.5) by both engines:

    >>> import numpy as np, control as ct, fotools as fo
    >>> L = ct.tf([1], [1, 1, 0])
    >>> t = np.linspace(0.0, 10.0, 1001)
    >>> a, b = fo.step(L, t=t), fo.step(L, t=t, method="talbot")
    >>> a.method, b.method, bool(np.max(np.abs(a.outputs - b.outputs)) < 1e-6)
    ('march', 'talbot', True)
    >>> round(float(a.outputs.max() - 1) * 100, 1)               # 16.3 % overshoot
    16.3
    """
    lp = as_loop(loop, "loop")
    K = _v.nonzero(K, "K")
    if not isinstance(method, str) or method not in STEP_METHODS:
        raise ValueError(f"method must be one of {STEP_METHODS}, got {method!r}")
    t = np.atleast_1d(_v.real_array(t, "t", what="times in s"))
    if t.size and not np.max(np.abs(t)) <= _T_MAX_S:  # NaN and inf too, before any work
        raise ValueError(f"t must hold finite times of at most {_T_MAX_S:g} s, got "
                         f"{_v.show(float(t[~(np.abs(t) <= _T_MAX_S)][0]))}")
    why = _why_not_march(lp, t)
    if method == "march" and why:
        raise ValueError(f"method='march' needs {why}")
    if method == "march" or (method == "auto" and not why):
        return _march(lp, K, t)
    res = fractional_step(lp, K=K, t=t, method=method)
    y_left = np.array(res.y, dtype=float)
    if t[0] == 0.0:
        y_left[0] = 0.0  # before the step
    if lp.delay:  # at n tau the response jumps by (-1)^(n+1) (K L(inf))^n, exactly
        n = t / lp.delay
        at = np.nonzero((t > 0) & (np.abs(n - np.round(n)) <= 1e-12 * np.maximum(1.0, n)))[0]
        if at.size:
            y_left[at] = res.y[at] - lp.delay_jumps(K, np.round(n[at]))
    used = "+".join(m for m in ("talbot", "product-integration") if m in set(res.methods))
    return StepResponse(t, res.y, y_left=y_left, error=res.error, method=used, K=K)


def stable(loop, *, K=1.0) -> Stability:
    r"""Whether :math:`1 + KL(s)` has all its zeros in the open left half-plane, and how.

    Parameters
    ----------
    loop : Loop, control.TransferFunction, control.StateSpace, DeadTimePlant or a factor
        The open loop (:func:`fotools.as_loop`).
    K : float, optional
        Loop gain, not 0.

    Returns
    -------
    Stability

    See Also
    --------
    step : the step response of the same closed loop.
    fotools.stability.marginal_gain : the gain at which a rational loop with delay loses
        stability.

    Examples
    --------
    :math:`e^{-s}/s` is stable for :math:`K < \pi/2`; :math:`1/(s+1)^3` for :math:`K < 8`:

    >>> import control as ct, fotools as fo
    >>> fo.stable(fo.fractional.exact_loop(ct.tf([1], [1, 0]), delay=1.0), K=1.5)
    Stability(stable=True, rhp_poles=0, method='argument principle')
    >>> fo.stable(ct.tf([1], [1, 3, 3, 1]), K=9.0)
    Stability(stable=False, rhp_poles=2, method='routh')
    """
    lp = as_loop(loop, "loop")
    K = _v.nonzero(K, "K")
    if lp.delay or not lp.is_rational:
        v = loop_stable(lp, K=K)
        return Stability(bool(v.stable), int(v.rhp_poles), "argument principle")
    lp.high_frequency_gain()  # refuses an improper loop, as the other methods do
    if not lp.factors:
        num, den = lp.num, lp.den
        char = np.polyadd(den, K * num)
        r = routh_array(char)
        return Stability(bool(r.is_stable()), int(r.n_rhp + r.n_imaginary), "routh")
    closed = ct.feedback(K * lp.system, 1)
    poles = np.linalg.eigvals(np.asarray(closed.A, dtype=float))
    n = int(np.sum(poles.real >= 0))
    return Stability(n == 0, n, "eigenvalues")


def _why_not_march(lp: Loop, t) -> str | None:
    """Why the delay line cannot march this loop on this grid, or None."""
    if not lp.is_rational:
        return f"a rational loop, got {len(lp.fractional())} fractional factor(s)"
    if t.ndim != 1 or t.size < 2 or t[0] != 0.0:
        return "t uniform from 0 with at least two times"
    dt = (t[-1] - t[0]) / (t.size - 1)
    if dt <= 0 or np.max(np.abs(np.diff(t) - dt)) > 1e-9 * max(dt, t[-1] * 1e-6):
        return "t uniform from 0 with at least two times"
    if lp.delay and (round(lp.delay / dt) < 1 or abs(lp.delay / dt - round(lp.delay / dt)) > 1e-9):
        return (f"the delay {lp.delay:g} s to be a whole number of steps of t "
                f"(dt = {dt:g} s)")
    return None


def _march(lp: Loop, K, t) -> StepResponse:
    dt = (t[-1] - t[0]) / (t.size - 1)
    res = closed_loop_step(lp, K=K, t_final=float(t[-1]), dt=dt, warn=False)
    n = t.size
    y, y_left = res.y[:n], res.y_left[:n]
    return StepResponse(t, y, y_left=y_left, error=np.full(n, np.nan), method="march", K=K)
