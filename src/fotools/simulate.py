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
from scipy.optimize import brentq, minimize_scalar

from . import _validate as _v
from .fractional import ExactLoop

__all__ = [
    "closed_loop_step",
    "closed_loop_steps",
    "closed_loop_step_pade",
    "StepResult",
    "StepSweep",
    "UnstableLoopWarning",
]

_DEFAULT_STEPS = 3000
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
    L : control.TransferFunction, control.StateSpace or ExactLoop
        Proper rational open loop (controller, plant, realised shaper). An
        :class:`~fotools.fractional.ExactLoop` is accepted if it has no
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
        integer, L is improper, or the loop is ill-posed (``1 + K D = 0``).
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
    A, B, C, D, delay = _rational_ss(L, delay)
    gains = np.atleast_1d(np.asarray(gains, dtype=float))
    if gains.ndim != 1 or gains.size == 0:
        raise ValueError(f"gains must be a non-empty 1-D array, got shape {gains.shape}")
    for g in gains:
        _v.nonzero(g, "gains")
    t_final = _v.positive(t_final, "t_final")
    dt, m = _step_size(dt, delay, t_final)
    _v.at_most(t_final / dt, "t_final/dt", _MAX_STEPS,
               " time steps; raise dt or shorten t_final")
    n_steps = max(int(math.ceil(t_final / dt - 1e-9)), 1)
    t = np.arange(n_steps + 1) * dt
    if np.any(np.isclose(1.0 + gains * D, 0.0)):
        raise ValueError(f"loop is ill-posed: 1 + K*D = 0 for D={D} and gains={gains}")
    if m == 0:
        y, stable = _no_delay(A, B, C, D, gains, dt, n_steps)
        y_left = y.copy()
        y_left[:, 0] = 0.0  # y(0-) = 0; y(0+) = D K/(1 + D K)
    else:
        y, y_left, stable = _with_delay(A, B, C, D, gains, dt, m, n_steps)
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
    delay = _v.positive(delay, "delay")
    order = _v.integer(order, "order", minimum=1, maximum=20)
    num, den = ct.pade(delay, order)
    G = _v.siso_tf(_as_rational(L), "L") * ct.tf(num, den)
    t_final = _v.positive(t_final, "t_final")
    dt = t_final / _DEFAULT_STEPS if dt is None else _v.positive(dt, "dt")
    sweep = closed_loop_steps(G, [K], t_final=t_final, dt=dt)
    y = sweep.y[0]
    return StepResult(sweep.t, y, 1.0 - y, sweep.dt, 0, bool(sweep.stable[0]), sweep.y_left[0])


# -- private helpers ---------------------------------------------------------


def _as_rational(L):
    if isinstance(L, ExactLoop):
        if L.factors:
            raise TypeError(
                "L has fractional factors; realise them as rational functions first "
                "(fotools.realisation.realise), got an ExactLoop with "
                f"{len(L.factors)} factor(s)"
            )
        return L.rational
    if not isinstance(L, ct.TransferFunction | ct.StateSpace):
        raise TypeError(
            f"L must be a control.TransferFunction, StateSpace or ExactLoop, got {type(L).__name__}"
        )
    return L


def _rational_ss(L, delay):
    """State-space matrices of the rational part, and the total delay."""
    delay = _v.nonnegative(delay, "delay")
    if isinstance(L, ExactLoop):
        delay += L.delay
    L = _as_rational(L)
    if isinstance(L, ct.StateSpace):
        if L.ninputs != 1 or L.noutputs != 1 or not L.isctime():
            raise ValueError("L must be a SISO continuous-time system")
        sys = L
    else:
        sys = ct.ss(_v.proper_tf(L, "L"))
    A = np.asarray(sys.A, dtype=float)
    B = np.asarray(sys.B, dtype=float).reshape(-1, 1)
    C = np.asarray(sys.C, dtype=float).reshape(1, -1)
    D = float(np.asarray(sys.D, dtype=float).reshape(-1)[0])
    return A, B, C, D, delay


def _step_size(dt, delay, t_final):
    """Step size and delay in samples; the delay must be a whole number of steps."""
    if dt is None:
        target = t_final / _DEFAULT_STEPS
        if delay == 0:
            return target, 0
        m = max(int(round(delay / target)), 1)
        return delay / m, m
    dt = _v.positive(dt, "dt")
    if delay == 0:
        return dt, 0
    if dt > delay * (1 + 1e-12):
        raise ValueError(f"dt must be <= delay ({delay} s), got dt={dt}")
    ratio = delay / dt
    m = int(round(ratio))
    if abs(ratio - m) > 1e-9 * max(1.0, ratio):
        raise ValueError(
            f"delay/dt must be an integer so the dead time is held exactly, got "
            f"delay/dt = {ratio!r}; use dt = delay/m, e.g. {delay / max(m, 1)!r}"
        )
    return delay / m, m


def _no_delay(A, B, C, D, gains, dt, n_steps):
    """Exact sampled step response of K L/(1 + K L) (constant input)."""
    n = A.shape[0]
    y = np.empty((gains.size, n_steps + 1))
    stable = np.empty(gains.size, dtype=bool)
    for i, K in enumerate(gains):
        g = K / (1.0 + K * D)  # u = g (r - C x)
        Acl = A - g * B @ C
        Bcl = g * B
        Ccl = C - D * g * C  # y = C x + D u
        Dcl = D * g
        if n == 0:
            y[i] = Dcl
            stable[i] = True
            continue
        stable[i] = bool(np.all(np.linalg.eigvals(Acl).real < 0))
        Phi, Gam = _zoh(Acl, Bcl, dt)
        x = np.zeros(n)
        y[i, 0] = Dcl  # right limit at t = 0+
        xs = np.empty((n_steps + 1, n))
        xs[0] = x
        for k in range(n_steps):
            x = Phi @ x + Gam
            xs[k + 1] = x
        y[i] = xs @ Ccl.ravel() + Dcl
    return y, stable


def _zoh(A, B, dt):
    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n] = A * dt
    M[:n, n:] = B * dt
    E = sla.expm(M)
    return E[:n, :n], E[:n, n]


def _foh(A, B, dt):
    """x_{k+1} = Phi x_k + G0 u_k + G1 u_{k+1}, exact for u linear on the step."""
    n = A.shape[0]
    M = np.zeros((n + 2, n + 2))
    M[:n, :n] = A * dt
    M[:n, n] = B.ravel() * dt
    M[n, n + 1] = 1.0
    E = sla.expm(M)
    Phi, G1, G2 = E[:n, :n], E[:n, n], E[:n, n + 1]
    return Phi, G1 - G2, G2


def _with_delay(A, B, C, D, gains, dt, m, n_steps):
    """Delay line of m samples; error interpolated linearly between samples."""
    n = A.shape[0]
    G = gains.size
    Phi, G0, G1 = _foh(A, B, dt) if n else (np.zeros((0, 0)), np.zeros(0), np.zeros(0))
    c = C.ravel()
    # e_plus[k], e_minus[k]: right/left limits of the error at t_k (shape steps x gains)
    e_plus = np.zeros((n_steps + 1, G))
    e_minus = np.zeros((n_steps + 1, G))
    y = np.zeros((n_steps + 1, G))
    e_plus[0] = 1.0  # r jumps to 1 at t = 0; y(0) = 0 because u(t) = 0 for t < delay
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
    char = _DelayChar(Phi, G0, G1, c, D, m)  # one for every gain: log H is shared
    stable = np.array([char.stable(K) for K in gains])
    y_left = 1.0 - e_minus
    y_left[0] = 0.0  # e(0-) = 0 as r(0-) = 0, so y(0-) = 0
    return y.T.copy(), y_left.T.copy(), stable


_STABLE_RADIUS = 1.0 + 1e-9


def _delay_stable(Phi, G0, G1, c, D, K, m) -> bool:
    """Whether every root of the sampled delay loop has modulus <= 1 + 1e-9.

    One argument-principle count on the circle (:class:`_DelayChar`); its cost is
    independent of m. Falls back to the dense solve in the (measure-zero) case that the
    count cannot be decided on the circle.
    """
    return _DelayChar(Phi, G0, G1, c, D, m).stable(K)


def _delay_radius(Phi, G0, G1, c, D, K, m, *, rtol=1e-12) -> float:
    """Spectral radius of the homogeneous sampled delay loop (bisection on the count).

    Same value as :func:`_delay_radius_dense` (to ``rtol``), at a cost independent of
    the number of delay steps m.
    """
    ch = _DelayChar(Phi, G0, G1, c, D, m)
    total = ch.n + m

    def full(r):
        return ch.count_inside(r, K) == total

    lo, hi = 0.5, 1.0 + 2.0 ** -20
    for _ in range(60):
        if full(hi):
            break
        lo, hi = hi, hi * 2
    for _ in range(1100):
        if not full(lo):
            break
        hi, lo = lo, lo / 2
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        if full(mid):
            hi = mid
        else:
            lo = mid
    return hi


class _DelayChar:
    r"""The characteristic function of the sampled delay loop on circles |z| = r.

    The homogeneous loop has characteristic polynomial p(z) = z^m a(z) + K b(z), with
    a(z) = det(zI - Phi) and b(z)/a(z) = H(z) = D + c (zI - Phi)^{-1} (G0 + z G1); so
    p = z^m a (1 + L) with L = K H(z) / z^m. The number of roots inside |z| < r follows
    from the argument principle without expanding p: on arcs where |L| < 1 the change of
    arg(1 + L) is a principal value; where |L| > 1, arg(1 + L) = arg(K H) - m t +
    arg(1 + 1/L), again a principal value plus the slowly varying phase of H. The cost
    does not depend on m.

    H does not depend on the gain K, so one object serves every gain of a sweep: the
    samples of log H on each circle (the grid refined until the phase of H moves less
    than pi/4 between samples) are computed once per radius and reused; only the
    points that depend on K (the crossings |L| = 1 and the polished extrema) are
    evaluated per gain.
    """

    def __init__(self, Phi, G0, G1, c, D, m):
        self.Phi, self.G0, self.G1, self.c, self.D, self.m = Phi, G0, G1, c, D, m
        self._circles = {}  # radius -> (t, log H(r e^{it})) or None (not decidable)
        n = Phi.shape[0]
        self.n = n
        self.lam = np.linalg.eigvals(Phi) if n else np.zeros(0, complex)
        # zeros of H (finite eigenvalues of the Rosenbrock pencil): only to place grid points
        if n:
            M = np.zeros((n + 1, n + 1))
            N = np.zeros((n + 1, n + 1))
            M[:n, :n], M[:n, n], M[n, :n], M[n, n] = Phi, G0, -c, -D
            N[:n, :n], N[:n, n] = np.eye(n), -G1
            al, be = sla.eig(M, N, right=False, homogeneous_eigvals=True)
            fin = np.abs(be) > 1e-10 * np.abs(al)
            self.zeta = al[fin] / be[fin]
        else:
            self.zeta = np.zeros(0, complex)

    def H(self, z):
        z = np.atleast_1d(np.asarray(z, dtype=complex))
        if self.n == 0:
            return np.full(z.shape, complex(self.D))
        A = z[:, None, None] * np.eye(self.n) - self.Phi[None]
        rhs = (self.G0[None, :] + z[:, None] * self.G1[None, :])[..., None]
        try:
            x = np.linalg.solve(A, rhs)[..., 0]
        except np.linalg.LinAlgError:  # z is an eigenvalue of Phi
            return np.full(z.shape, complex(np.inf))
        return self.D + x @ self.c

    def stable(self, K) -> bool:
        """Whether every root for gain K has modulus <= 1 + 1e-9 (see _delay_stable)."""
        for r in (_STABLE_RADIUS, 1.0 + 2e-9, 1.0 + 5e-10):
            k = self.count_inside(r, K)
            if k is not None:
                return k == self.n + self.m
        return _delay_radius_dense(self.Phi, self.G0, self.G1, self.c, self.D, K,
                                   self.m) <= _STABLE_RADIUS

    def _log_h(self, r, t):
        return np.log(self.H(r * np.exp(1j * np.asarray(t, dtype=float))) + 0j)

    def _circle(self, r, grid):
        """Samples (t, log H) on |z| = r, refined until arg H moves < pi/4 between them."""
        key = (r, grid)
        if key in self._circles:
            return self._circles[key]
        lam = self.lam
        roots = np.concatenate([lam, self.zeta])
        t0 = 0.12345678901234  # start off the real axis, where roots often sit
        near = np.maximum(np.abs(1.0 - np.abs(roots) / r), 1e-12)
        fine = np.geomspace(1e-2, 1e2, 13)
        extra = (((np.angle(roots) - t0) % (2 * np.pi) + t0)[:, None]
                 + np.concatenate([fine, -fine, [0.0]])[None, :] * near[:, None]).ravel()
        t = np.unique(np.concatenate([t0 + np.linspace(0.0, 2 * np.pi, grid + 1), extra]))
        t = t[(t >= t0) & (t <= t0 + 2 * np.pi)]
        out = None
        for _ in range(8):  # refine until the phase of H moves < pi/4 between samples
            lh = self._log_h(r, t)
            if not np.all(np.isfinite(lh)):
                break
            jump = np.abs(np.diff(np.imag(lh)))
            jump = np.minimum(jump, 2 * np.pi - jump)
            bad = np.nonzero(jump > np.pi / 4)[0]
            if bad.size == 0:
                out = (t, lh)
                break
            t = np.unique(np.concatenate([t, 0.5 * (t[bad] + t[bad + 1])]))
        self._circles[key] = out
        return out

    def count_inside(self, r, K, grid=1024):
        """Roots of p in |z| < r for gain K, or None if it cannot be decided (a root on
        the circle)."""
        m, lam = self.m, self.lam
        logr = math.log(r)
        logK = np.log(complex(K))

        def logKH(t):
            return logK + self._log_h(r, t)

        def g(t):  # log|L|
            return float(np.real(logKH([t])[0])) - m * logr

        circle = self._circle(r, grid)
        if circle is None:
            return None
        t, lh = circle
        lh = logK + lh
        if not np.all(np.isfinite(lh)):
            return None
        gv = np.real(lh) - m * logr
        # a pair of crossings between two samples shows as an extremum that stays on
        # one side on the grid: polish it
        d = np.diff(gv)
        add = []
        for i in np.nonzero(d[:-1] * d[1:] < 0)[0] + 1:
            sgn = 1.0 if d[i - 1] > 0 else -1.0
            if sgn * gv[i] > 0:
                continue
            res = minimize_scalar(lambda x, sgn=sgn: -sgn * g(x), bounds=(t[i - 1], t[i + 1]),
                                  method="bounded", options={"xatol": 1e-15})
            if sgn * g(res.x) > 0:
                add.append(res.x)
        if add:  # only the new points are evaluated; the circle's samples are kept
            t, first = np.unique(np.concatenate([t, add]), return_index=True)
            lh = np.concatenate([lh, logKH(add)])[first]
            gv = np.real(lh) - m * logr
        big = gv > 0  # |L| > 1
        idx = np.nonzero(big[:-1] != big[1:])[0]
        if idx.size == 0:
            if not big[0]:  # Rouche: p has the roots of z^m a
                return m + int(np.sum(np.abs(lam) < r))
            # |L| > 1 on the whole circle: arg p changes as arg(a) + arg(K H)
            total = 2 * np.pi * np.sum(np.abs(lam) < r) + np.sum(_wrap(np.diff(np.imag(lh))))
            k = total / (2 * np.pi)
            return int(round(k)) if abs(k - round(k)) < 1e-3 else None
        else:
            cross = np.array([brentq(g, t[i], t[i + 1], xtol=1e-15, rtol=1e-15) for i in idx])
            starts_big = [bool(big[i + 1]) for i in idx]
            cross = np.append(cross, cross[0] + 2 * np.pi)
            idx = np.append(idx, idx[0] + t.size - 1)
        # samples of arg(K H) unwrapped along the (cyclically extended) grid
        ph = np.unwrap(np.imag(np.concatenate([lh, lh[1:]])))
        lc = logKH(cross)
        total = 0.0
        for j in range(cross.size - 1):
            ta, tb = cross[j], cross[j + 1]
            La, Lb = np.exp(lc[j] - m * (logr + 1j * ta)), np.exp(lc[j + 1] - m * (logr + 1j * tb))
            da = _darg(lam, r, ta, tb)
            if not starts_big[j]:
                total += m * (tb - ta) + da + float(np.angle(1 + Lb) - np.angle(1 + La))
            else:
                phs = np.concatenate([[np.imag(lc[j])], ph[idx[j] + 1: idx[j + 1] + 1],
                                      [np.imag(lc[j + 1])]])
                dH = float(np.sum(_wrap(np.diff(phs))))
                total += da + dH + float(np.angle(1 + 1 / Lb) - np.angle(1 + 1 / La))
        k = total / (2 * np.pi)
        if not math.isfinite(k) or abs(k - round(k)) > 1e-3:
            return None
        return int(round(k))


def _wrap(x):
    return (x + np.pi) % (2 * np.pi) - np.pi


def _darg(alpha, r, ta, tb):
    """Continuous change of arg(r e^{it} - alpha) for t from ta to tb (alpha off the circle)."""
    if alpha.size == 0:
        return 0.0
    inside = np.abs(alpha) < r
    a_in, a_out = alpha[inside], alpha[~inside]
    out = a_in.size * (tb - ta)
    ea, eb = np.exp(1j * ta), np.exp(1j * tb)
    out += np.sum(np.angle(1 - a_in / (r * eb)) - np.angle(1 - a_in / (r * ea)))
    out += np.sum(np.angle(1 - r * eb / a_out) - np.angle(1 - r * ea / a_out))
    return float(out)



def _delay_radius_dense(Phi, G0, G1, c, D, K, m):
    """Spectral radius of the homogeneous sampled delay loop, by a dense eigensolve.

    Cubic in m and memory m**2: kept as the reference for the tests and the benchmark
    (``bench/bench_stability.py``); the library uses :func:`_delay_stable`.

    State z_k = [x_k, e_{k-1}, ..., e_{k-m}], with e_k = -c x_k - D K e_{k-m} and
    x_{k+1} = Phi x_k + K G0 e_{k-m} + K G1 e_{k+1-m}.
    """
    n = Phi.shape[0]
    N = n + m
    F = np.zeros((N, N))
    ek = np.zeros(N)  # e_k as a row in z_k
    ek[:n] = -c
    ek[n + m - 1] += -D * K
    e_next = ek if m == 1 else np.eye(N)[n + m - 2]  # e_{k+1-m}
    F[:n, :n] = Phi
    F[:n, n + m - 1] += K * G0
    F[:n] += K * np.outer(G1, e_next)
    F[n] = ek  # new e_{k}
    if m > 1:
        F[n + 1 :, n : n + m - 1] = np.eye(m - 1)
    return float(np.max(np.abs(np.linalg.eigvals(F))))
