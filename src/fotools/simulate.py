r"""Closed-loop step responses with an exact dead time.

The loop is unity feedback around :math:`K L(s) e^{-s\tau}`:

.. math:: y = K L(s)\, e^{-s\tau}\,(r - y), \qquad r(t) = 1 \ (t > 0).

The rational part :math:`L` is put in state space and discretised *exactly*
for a piecewise-linear input (first-order hold, by one matrix exponential);
the dead time is a delay line of exactly :math:`m = \tau/\Delta t` samples, so
it is never replaced by a Pade approximation. The only approximation is the
linear interpolation of the error signal between samples, which makes the
method second order in :math:`\Delta t`: halving the step divides the error
by about four. Jumps of the error (at :math:`t = 0` and, for a biproper
:math:`L`, at multiples of :math:`\tau`) fall on grid points and are carried
exactly as left and right limits.

Without delay the closed loop is an ordinary LTI system and its step response
is computed exactly at the samples (zero-order hold of a constant input).

A stable loop is marched many samples at a time: without delay its input is
constant, and with a delay of m samples the input of the next m steps is already
known, so a block of steps is a few matrix products. An unstable loop is marched
one step at a time, where rounding does not move its growing mode (``_block_maps``).

:func:`closed_loop_step_pade` gives the same loop with the delay replaced by
a Pade approximant of a given order, for comparison only.
"""

from __future__ import annotations

import math
import warnings
from typing import NamedTuple

import control as ct
import numpy as np
import scipy.linalg as sla

from . import _validate as _v
from ._delayline import DEFAULT_STEPS, SampledLoop, as_rational, rational_ss, step_size

__all__ = [
    "closed_loop_step",
    "closed_loop_steps",
    "closed_loop_step_pade",
    "StepResult",
    "StepSweep",
    "UnstableLoopWarning",
]

#: Largest number of time steps simulated (t_final/dt), checked before any work.
_MAX_STEPS = 200_000


class UnstableLoopWarning(RuntimeWarning):
    """The simulated closed loop is unstable; its step response grows without bound."""


class StepResult(NamedTuple):
    """Closed-loop unit-step response."""

    t: np.ndarray
    y: np.ndarray
    e: np.ndarray
    dt: float
    delay_steps: int
    stable: bool
    y_left: np.ndarray


StepResult.t.__doc__ = 'Sample times in s, ``t[k] = k * dt`` (numpy.ndarray).'
StepResult.y.__doc__ = 'Output (right limits at jumps) (numpy.ndarray).'
StepResult.e.__doc__ = 'Error ``r - y`` (right limits) (numpy.ndarray).'
StepResult.dt.__doc__ = 'Step size used, in s (float).'
StepResult.delay_steps.__doc__ = 'Dead time in samples (``delay = delay_steps * dt``) (int).'
StepResult.stable.__doc__ = (
    'Whether the simulated loop is asymptotically stable (see Notes of '
    ':func:`closed_loop_step`) (bool).'
)
StepResult.y_left.__doc__ = (
    'Output left limits at the samples (numpy.ndarray): equal to ``y`` where the output is '
    'continuous, different just before a jump (at t = 0 and, for a biproper loop with '
    'delay, at multiples of the delay). A peak can sit at a left limit.'
)


class StepSweep(NamedTuple):
    """Step responses of one loop at several gains (rows follow ``gains``)."""

    gains: np.ndarray
    t: np.ndarray
    y: np.ndarray
    dt: float
    delay_steps: int
    stable: np.ndarray
    y_left: np.ndarray


StepSweep.gains.__doc__ = 'Loop gains K (numpy.ndarray).'
StepSweep.t.__doc__ = 'Sample times in s (numpy.ndarray).'
StepSweep.y.__doc__ = 'Outputs, shape ``(len(gains), len(t))`` (numpy.ndarray).'
StepSweep.dt.__doc__ = 'Step size in s (float).'
StepSweep.delay_steps.__doc__ = 'Dead time in samples (int).'
StepSweep.stable.__doc__ = 'One bool per gain (numpy.ndarray).'
StepSweep.y_left.__doc__ = 'Output left limits, like ``y`` (see ``StepResult.y_left``).'


def closed_loop_step(L, *, K=1.0, delay=0.0, t_final, dt=None, warn=True) -> StepResult:
    r"""Unit-step response of the loop :math:`K L e^{-s\,\mathrm{delay}}` under unity feedback.

    Parameters
    ----------
    L : control.TransferFunction, control.StateSpace, Loop or DeadTimePlant
        Proper rational open loop (controller, plant, realised shaper). A
        :class:`~fotools.Loop` is accepted if it has no
        fractional factors (realise them first, e.g. with
        :func:`fotools.realisation.realise`); its own delay is added to
        ``delay``.
    K : float, optional
        Loop gain, not 0.
    delay : float, optional
        Dead time in s, >= 0, held exactly.
    t_final : float
        End time in s, > 0.
    dt : float, optional
        Step size in s. With a delay, ``delay/dt`` must be an integer and
        ``dt <= delay``. Default: about ``t_final/3000``, adjusted so that the
        delay is a whole number of steps. ``t_final/dt`` may be at most
        200,000 steps (refused before any work).
    warn : bool, optional
        Warn when the loop is unstable (default). ``warn=False`` for sweeps that
        read ``stable`` instead (no warning filter needed).

    Returns
    -------
    StepResult
        ``t``, ``y`` (right limits), ``e``, ``dt``, ``delay_steps``, ``stable``
        and ``y_left`` (left limits: a response with jumps can peak just
        before one).

    Raises
    ------
    ValueError
        If ``t_final <= 0``, ``dt <= 0``, ``dt > delay``, ``delay/dt`` is not an
        integer, L is improper, or the loop is ill-posed (``1 + K D = 0``); if the
        delay exceeds ``1e9 * t_final``; or if, with no ``dt`` given, the delay is so far
        below the time step that ``t_final/delay`` exceeds 200,000 steps (the message
        says what to do instead: :func:`fotools.step` takes such a delay in closed form).
    TypeError
        If L is not a rational SISO system (or has fractional factors).

    Warns
    -----
    UnstableLoopWarning
        If the simulated loop is unstable and ``warn`` is True. The response is
        still returned (with ``stable=False``), so that gain sweeps can record it.

    See Also
    --------
    closed_loop_steps : several gains at once.
    closed_loop_step_pade : the same loop with a Pade delay, for comparison.
    fotools.isodamping.step_metrics : overshoot, settling and peak time of the result.
    fotools.timeresponse.fractional_step : the exact step of a loop with fractional factors.

    Notes
    -----
    Stability is decided exactly for the simulated system: with delay, the
    sampled loop (plant state plus a delay line of ``delay_steps`` error
    samples) is a finite linear recursion, and the loop is called unstable
    when its spectral radius exceeds :math:`1 + 10^{-9}`. The roots of its
    characteristic polynomial :math:`z^m a(z) + K b(z)` inside that circle are
    counted by the argument principle, at a cost independent of ``delay_steps``
    (no :math:`m \times m` eigenproblem). As ``dt`` shrinks this
    converges to the stability of the continuous delay loop. Without delay
    the continuous closed-loop eigenvalues are used.

    The accuracy is second order in ``dt`` (first-order hold of the error
    signal); the rational part and the delay add no error of their own.
    This is what eq. 22-24 and Fig. 4 of the paper need: a loop with the
    dead time kept exact.

    Examples
    --------
    Integrator with delay, :math:`y' = 1 - y(t - 1)`: exactly
    :math:`y = t - 1` for :math:`1 \le t \le 2`.

    >>> import control as ct
    >>> res = closed_loop_step(ct.tf([1], [1, 0]), delay=1.0, t_final=3.0, dt=0.01)
    >>> res.delay_steps, round(float(res.y[150]), 6)     # t = 1.5
    (100, 0.5)
    >>> res.stable
    True
    """
    K = _v.nonzero(K, "K")
    sweep = closed_loop_steps(L, [K], delay=delay, t_final=t_final, dt=dt, warn=warn)
    y = sweep.y[0]
    return StepResult(sweep.t, y, 1.0 - y, sweep.dt, sweep.delay_steps, bool(sweep.stable[0]),
                      sweep.y_left[0])


def closed_loop_steps(L, gains, *, delay=0.0, t_final, dt=None, warn=True) -> StepSweep:
    """Step responses of the same loop at several gains, simulated together.

    Parameters
    ----------
    L, delay, t_final, dt, warn
        As in :func:`closed_loop_step`.
    gains : array_like
        Loop gains K (1-D, nonzero, finite).

    Returns
    -------
    StepSweep

    Raises
    ------
    ValueError, TypeError
        As in :func:`closed_loop_step`; also for an empty ``gains``.

    Warns
    -----
    UnstableLoopWarning
        Once, naming the unstable gains (unless ``warn=False``).

    See Also
    --------
    closed_loop_step : one gain.
    fotools.isodamping.overshoot_spread : the overshoot spread over the gains.

    Examples
    --------
    >>> import control as ct
    >>> sw = closed_loop_steps(ct.tf([1], [1, 0]), [0.5, 1.0], t_final=2.0, dt=0.5)
    >>> [round(float(v), 6) for v in sw.y[:, -1]]          # 1 - exp(-K t) at t = 2
    [0.632121, 0.864665]
    """
    warn = _v.flag(warn, "warn")
    A, B, C, D, delay = rational_ss(L, delay)
    gains = np.atleast_1d(_v.real_array(gains, "gains", what="loop gains"))
    if gains.ndim != 1 or gains.size == 0:
        raise ValueError(f"gains must be a non-empty 1-D array, got shape {gains.shape}")
    for g in gains:
        _v.nonzero(g, "gains")
    t_final = _v.positive(t_final, "t_final")
    _v.at_most(delay / t_final, "delay/t_final", 1e9, ": the delay is beyond any horizon "
               "this simulates (the response is 0 up to t = delay)")
    chosen = dt is None
    dt, m = step_size(dt, delay, t_final)
    if dt > t_final:
        raise ValueError(f"dt must be at most t_final = {_v.show(t_final)} s, got "
                         f"{_v.show(dt)}")
    if chosen and t_final / dt > _MAX_STEPS:
        raise ValueError(_tiny_delay_message(delay, t_final))
    _v.at_most(t_final / dt, "t_final/dt", _MAX_STEPS,
               " time steps; raise dt or shorten t_final")
    n_steps = max(int(math.ceil(t_final / dt - 1e-9)), 1)
    t = np.arange(n_steps + 1) * dt
    if np.any(np.isclose(1.0 + gains * D, 0.0)):
        raise ValueError(f"loop is ill-posed: 1 + K*D = 0 for D={D} and gains={gains}")
    loop = SampledLoop(A, B, C, D, dt, m)
    try:
        if m == 0:
            y, stable = _no_delay(loop, gains, n_steps)
            y_left = y.copy()
            y_left[:, 0] = 0.0  # y(0-) = 0; y(0+) = D K/(1 + D K)
        else:
            y, y_left, stable = _with_delay(loop, gains, n_steps)
    except np.linalg.LinAlgError as err:  # K B C overflowed: the gain, not the method
        raise ValueError(f"gains: the closed loop at K up to {_v.show(float(np.abs(gains).max()))}"
                         f" leaves floating point ({err}); lower the gain") from err
    lost = np.asarray(stable) & ~np.all(np.isfinite(y), axis=1)
    if np.any(lost):  # a stable loop whose samples left floating point: far too fast for dt
        raise ValueError(f"gains: the response at K = {_v.show(float(gains[lost][0]))} leaves "
                         f"floating point although the sampled loop is stable (dt = "
                         f"{_v.show(dt)} s): lower the gain, or dt")
    if warn and not np.all(stable):
        warnings.warn(
            f"closed loop is unstable for gains {gains[~stable].tolist()}"
            f" (delay={delay} s); the response grows without bound",
            UnstableLoopWarning,
            stacklevel=2,
        )
    return StepSweep(gains, t, y, dt, m, stable, y_left)


def closed_loop_step_pade(L, *, K=1.0, delay, order, t_final, dt=None) -> StepResult:
    """The same step response with the delay replaced by a Pade approximant.

    For comparison with :func:`closed_loop_step` only (the book shows how
    the Pade answer converges to the exact one as ``order`` grows). The
    closed loop with the Pade delay is rational, so its step response is
    computed exactly at the samples.

    Parameters
    ----------
    L, K, t_final, dt
        As in :func:`closed_loop_step` (``dt`` default ``t_final/3000``; it
        need not divide the delay).
    delay : float
        Dead time in s, > 0.
    order : int
        Pade order, 1 to 20.

    Returns
    -------
    StepResult
        ``delay_steps`` is 0 (the delay is inside the rational model).

    See Also
    --------
    closed_loop_step : the same loop with the delay held exactly.

    Examples
    --------
    >>> import control as ct
    >>> L = ct.tf([1], [1, 0])
    >>> exact = closed_loop_step(L, delay=1.0, t_final=3.0, dt=0.01)
    >>> pade = closed_loop_step_pade(L, delay=1.0, order=8, t_final=3.0, dt=0.01)
    >>> round(float(abs(pade.y - exact.y).max()), 3)    # slow: the corner at t = 1
    0.02
    """
    K = _v.nonzero(K, "K")
    order = _v.integer(order, "order", minimum=1, maximum=20)
    delay = _v.pade_delay(delay, order, "delay")
    num, den = ct.pade(delay, order)
    G = _v.siso_tf(as_rational(L), "L") * ct.tf(num, den)
    t_final = _v.positive(t_final, "t_final")
    dt = t_final / DEFAULT_STEPS if dt is None else _v.positive(dt, "dt")
    sweep = closed_loop_steps(G, [K], t_final=t_final, dt=dt)
    y = sweep.y[0]
    return StepResult(sweep.t, y, 1.0 - y, sweep.dt, 0, bool(sweep.stable[0]), sweep.y_left[0])


# -- private helpers ---------------------------------------------------------


def _tiny_delay_message(delay, t_final):
    """What to do when no ``dt`` is given and the delay is far below the time step."""
    show = _v.show
    return (
        f"delay = {show(delay)} s is far below the time step t_final = {show(t_final)} s "
        f"needs (about t_final/{DEFAULT_STEPS} = {show(t_final / DEFAULT_STEPS)} s): the delay "
        "line holds the delay as a whole number of steps, so dt would be the delay itself and "
        f"t_final/dt = {show(t_final / delay)}, above the limit of {_MAX_STEPS} time steps. "
        "Use fotools.step(loop, K=K, t=t), which takes a delay far below the time step in "
        "closed form; or leave the delay out (delay=0); or shorten t_final to at most "
        f"{show(_MAX_STEPS * delay)} s")


def _no_delay(loop: SampledLoop, gains, n_steps):
    """Exact sampled step response of K L/(1 + K L) (constant input)."""
    A, B, C, D, dt, n = loop.A, loop.B, loop.C, loop.D, loop.dt, loop.n
    y = np.empty((gains.size, n_steps + 1))
    stable = np.empty(gains.size, dtype=bool)
    for i, K in enumerate(gains):
        g = K / (1.0 + K * D)  # u = g (r - C x)
        Acl = A - g * B @ C
        Bcl = g * B
        Ccl = C - D * g * C  # y = C x + D u
        Dcl = D * g
        stable[i] = loop.stable(K)
        if n == 0:
            y[i] = Dcl
            continue
        Phi, Gam = _zoh(Acl, Bcl, dt)
        b = max(math.isqrt(n_steps), 1) if stable[i] else 1  # see _block_maps
        y[i] = _constant_input_states(Phi, Gam, n_steps, b) @ Ccl.ravel() + Dcl
        y[i, 0] = Dcl  # right limit at t = 0+
    return y, stable


def _constant_input_states(Phi, Gam, n_steps, b):
    """States x_0 = 0, x_{k+1} = Phi x_k + Gam for k < n_steps, as rows.

    The first b steps are taken one by one; after them, as the input is constant,
    x_{k+b} = Phi^b x_k + x_b, b rows at a time.
    """
    xs = np.empty((n_steps + 1, Phi.shape[0]))
    xs[0] = 0.0
    for k in range(min(b, n_steps)):
        xs[k + 1] = Phi @ xs[k] + Gam
    if n_steps > b:
        step_b = np.linalg.matrix_power(Phi, b).T
        for lo in range(b + 1, n_steps + 1, b):
            hi = min(lo + b, n_steps + 1)
            xs[lo:hi] = xs[lo - b:hi - b] @ step_b + xs[b]
    return xs


def _zoh(A, B, dt):
    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n] = A * dt
    M[:n, n:] = B * dt
    E = sla.expm(M)
    return E[:n, :n], E[:n, n]


# a block of the delay recursion is at most this many steps (its maps are b x b)
_MAX_BLOCK = 256


def _with_delay(loop: SampledLoop, gains, n_steps):
    """Delay line of m samples; error interpolated linearly between samples."""
    stable = np.array([loop.stable(K) for K in gains])  # one DelayChar for every gain
    y = np.empty((gains.size, n_steps + 1))
    y_left = np.empty((gains.size, n_steps + 1))
    # the stable gains b steps at a time, the unstable ones step by step (_block_maps)
    for group, march in ((stable, _delay_blocks), (~stable, _delay_steps)):
        if np.any(group):
            y[group], y_left[group] = march(loop, gains[group], n_steps)
    return y, y_left, stable


def _delay_signals(n_steps, n_gains):
    """e_plus, e_minus (the right and left limits of the error at t_k) and y, each
    steps x gains, before the march: r jumps to 1 at t = 0, and y(0) = 0 because
    u(t) = 0 for t < delay."""
    e_plus, e_minus, y = (np.zeros((n_steps + 1, n_gains)) for _ in range(3))
    e_plus[0] = 1.0
    return e_plus, e_minus, y


def _limits(y, e_minus):
    """y(t_k+) and y(t_k-), gains x steps; e(0-) = 0 as r(0-) = 0, so y(0-) = 0."""
    y_left = 1.0 - e_minus
    y_left[0] = 0.0
    return y.T, y_left.T


def _delay_steps(loop: SampledLoop, gains, n_steps):
    """y(t_k+) and y(t_k-) (gains x steps) of the delay loop, one step at a time."""
    n, m, D, c = loop.n, loop.m, loop.D, loop.c
    G = gains.size
    Phi, G0, G1 = loop.Phi, loop.G0, loop.G1
    e_plus, e_minus, y = _delay_signals(n_steps, G)
    x = np.zeros((n, G))
    zero = np.zeros(G)
    G0c, G1c = G0[:, None], G1[:, None]
    for k in range(n_steps):
        j = k - m
        u0 = gains * e_plus[j] if j >= 0 else zero
        u1 = gains * e_minus[j + 1] if j + 1 >= 0 else zero
        x = Phi @ x + G0c * u0 + G1c * u1
        cx = c @ x
        e_minus[k + 1] = 1.0 - (cx + D * u1)
        u1p = gains * e_plus[j + 1] if j + 1 >= 0 else zero
        yk = cx + D * u1p
        y[k + 1] = yk
        e_plus[k + 1] = 1.0 - yk
    return _limits(y, e_minus)


def _delay_blocks(loop: SampledLoop, gains, n_steps):
    """As :func:`_delay_steps`, b = min(m, 256) steps at a time.

    The input over steps k0 .. k0 + b - 1 is made of errors at k0 and before
    (b <= m), so a block of b steps is known in advance: the state moves by the
    maps of :func:`_block_maps`.
    """
    m, D = loop.m, loop.D
    b = min(m, _MAX_BLOCK, n_steps)
    e_plus, e_minus, y = _delay_signals(n_steps, gains.size)
    x = np.zeros((loop.n, gains.size))
    free, T0, T1, Phi_b, R0, R1 = _block_maps(loop.Phi, loop.G0, loop.G1, loop.c, b)
    for k0 in range(0, n_steps, b):
        ks = np.arange(k0, min(k0 + b, n_steps))
        nb = ks.size
        # inputs at step k: u0 from e(t_{k-m}+), u1 from e(t_{k-m+1}-); u1p for y(t_{k+1}+)
        u0 = _delayed(e_plus, ks - m) * gains
        u1 = _delayed(e_minus, ks - m + 1) * gains
        u1p = _delayed(e_plus, ks - m + 1) * gains
        cx = free[:nb] @ x + T0[:nb, :nb] @ u0 + T1[:nb, :nb] @ u1  # c x_{k+1}
        e_minus[ks + 1] = 1.0 - (cx + D * u1)
        y[ks + 1] = cx + D * u1p
        e_plus[ks + 1] = 1.0 - y[ks + 1]
        if nb == b:
            x = Phi_b @ x + R0 @ u0 + R1 @ u1
    return _limits(y, e_minus)


def _block_maps(Phi, G0, G1, c, b):
    """The maps of b steps of x_{k+1} = Phi x_k + G0 u0_k + G1 u1_k, y_k = c x_k.

    Each block applies the same rounded maps, a perturbation of Phi^b of a few ulps
    made again at every block: harmless while the loop is stable (the blocks agree
    with the step-by-step recursion to 1e-12), but it moves an unstable mode's growth
    rate, so an unstable loop is marched step by step.

    Returns ``free`` (b x n; row i-1 is c Phi^i), the lower-triangular Toeplitz
    ``T0``, ``T1`` (b x b; T[i-1, l] = c Phi^(i-1-l) G for l < i), ``Phi_b`` = Phi^b,
    and ``R0``, ``R1`` (n x b; column l is Phi^(b-1-l) G): then
    c x_{k0+i} = free[i-1] x_{k0} + (T0 u0 + T1 u1)[i-1] and
    x_{k0+b} = Phi_b x_{k0} + R0 u0 + R1 u1 over the block's inputs.
    """
    n = Phi.shape[0]
    free = np.empty((b, n))
    row = c
    for i in range(b):
        row = row @ Phi
        free[i] = row
    Q0, Q1 = np.empty((b, n)), np.empty((b, n))  # row j: Phi^j G0, Phi^j G1
    g0, g1 = G0, G1
    for j in range(b):
        Q0[j], Q1[j] = g0, g1
        g0, g1 = Phi @ g0, Phi @ g1
    lag = np.arange(b)[:, None] - np.arange(b)[None, :]  # i - 1 - l for row i - 1
    T0, T1 = (np.where(lag >= 0, np.array([c @ q for q in Q])[np.clip(lag, 0, None)], 0.0)
              for Q in (Q0, Q1))
    # n x b, column l = Phi^(b-1-l) G, stored column by column
    R0, R1 = (np.ascontiguousarray(Q[::-1]).T for Q in (Q0, Q1))
    return free, T0, T1, np.linalg.matrix_power(Phi, b), R0, R1


def _delayed(e, idx):
    """Rows idx of e, and zeros for negative idx (the error before t = 0 is 0)."""
    out = e[np.clip(idx, 0, None)]
    out[idx < 0] = 0.0
    return out


