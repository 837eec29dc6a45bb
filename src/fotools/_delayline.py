r"""The sampled delay loop: what :func:`fotools.simulate.closed_loop_step` simulates, and its
stability.

Unity feedback around :math:`K L(s) e^{-s\tau}` with a rational :math:`L` in state space,
sampled at a step :math:`\Delta t` that divides the delay into :math:`m` whole steps:
the first-order-hold matrices of :math:`L` (:func:`foh`), a delay line of :math:`m`
error samples, and the exact stability test of that finite recursion
(:class:`DelayChar`, an argument-principle count whose cost does not depend on
:math:`m`); without a delay, the continuous closed-loop eigenvalues.

Private: :mod:`fotools.simulate` runs the recursion, and
:class:`fotools.widgets.GainExplorer` ships the same matrices to the page together with
the gains at which the same test finds the loop stable (:class:`SampledLoop`).
"""

from __future__ import annotations

import math

import control as ct
import numpy as np
import scipy.linalg as sla
from scipy.optimize import brentq, minimize_scalar

from . import _validate as _v
from ._angles import wrap
from .loops import as_loop

#: Default number of time steps (t_final/dt) when no step is given.
DEFAULT_STEPS = 3000


def _split(L):
    """A rational system and the loop's own delay: a python-control system as it is, any
    other loop (:func:`fotools.as_loop`) as its state-space system (:attr:`Loop.system`)."""
    if isinstance(L, ct.TransferFunction | ct.StateSpace):
        return L, 0.0
    try:
        loop = as_loop(L, "L")
    except TypeError:
        raise TypeError("L must be a control.TransferFunction or StateSpace, a fotools.Loop "
                        f"or a DeadTimePlant, got {type(L).__name__}") from None
    return loop.rational_model("L")


def as_rational(L):
    """The rational system of a loop without fractional factors (its delay is not included)."""
    return _split(L)[0]


def rational_ss(L, delay):
    """State-space matrices of the rational part, and the total delay."""
    delay = _v.nonnegative(delay, "delay")
    L, own = _split(L)
    delay += own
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


def step_size(dt, delay, t_final):
    """Step size and delay in samples; the delay must be a whole number of steps."""
    if dt is None:
        target = t_final / DEFAULT_STEPS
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


def foh(A, B, dt):
    """x_{k+1} = Phi x_k + G0 u_k + G1 u_{k+1}, exact for u linear on the step."""
    n = A.shape[0]
    M = np.zeros((n + 2, n + 2))
    M[:n, :n] = A * dt
    M[:n, n] = B.ravel() * dt
    M[n, n + 1] = 1.0
    E = sla.expm(M)
    Phi, G1, G2 = E[:n, :n], E[:n, n], E[:n, n + 1]
    return Phi, G1 - G2, G2


class SampledLoop:
    r"""Unity feedback around :math:`K L e^{-s m \Delta t}`, sampled as closed_loop_step does.

    ``A, B, C, D`` is the rational part :math:`L` (:func:`rational_ss`), ``dt`` the step
    and ``m`` the delay in steps. With a delay, the first-order-hold matrices ``Phi, G0,
    G1`` of :math:`L` and ``c = C`` (the delay line's recursion) and one
    :class:`DelayChar` that serves every gain; without, :meth:`stable` reads the
    continuous closed-loop eigenvalues.
    """

    def __init__(self, A, B, C, D, dt, m):
        self.A, self.B, self.C, self.D = A, B, C, float(D)
        self.dt, self.m = dt, m
        self.n = n = A.shape[0]
        self.c = C.ravel()
        if m:
            self.Phi, self.G0, self.G1 = (foh(A, B, dt) if n else
                                          (np.zeros((0, 0)), np.zeros(0), np.zeros(0)))
            self._char = DelayChar(self.Phi, self.G0, self.G1, self.c, self.D, m)

    def stable(self, K) -> bool:
        """Whether the loop at gain ``K`` is asymptotically stable, as closed_loop_step decides.

        With a delay: every root of the sampled loop has modulus <= 1 + 1e-9
        (:meth:`DelayChar.stable`); without: every closed-loop eigenvalue of
        ``A - g B C``, ``g = K/(1 + K D)``, has a negative real part.
        """
        if self.m:
            return self._char.stable(K)
        if self.n == 0:
            return True
        g = K / (1.0 + K * self.D)  # u = g (r - C x)
        return bool(np.all(np.linalg.eigvals(self.A - g * self.B @ self.C).real < 0))


STABLE_RADIUS = 1.0 + 1e-9


def delay_stable(Phi, G0, G1, c, D, K, m) -> bool:
    """Whether every root of the sampled delay loop has modulus <= 1 + 1e-9.

    One argument-principle count on the circle (:class:`DelayChar`); its cost is
    independent of m. Falls back to the dense solve in the (measure-zero) case that the
    count cannot be decided on the circle.
    """
    return DelayChar(Phi, G0, G1, c, D, m).stable(K)


def delay_radius(Phi, G0, G1, c, D, K, m, *, rtol=1e-12) -> float:
    """Spectral radius of the homogeneous sampled delay loop (bisection on the count).

    Same value as :func:`delay_radius_dense` (to ``rtol``), at a cost independent of
    the number of delay steps m.
    """
    ch = DelayChar(Phi, G0, G1, c, D, m)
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


class DelayChar:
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

    H is evaluated through the complex Schur form Phi = Z T Z^H, computed once:
    (zI - Phi)^{-1} = Z (zI - T)^{-1} Z^H, a triangular solve per point (O(n^2), not
    the O(n^3) of a dense solve), done for all the points of a circle at once.
    """

    def __init__(self, Phi, G0, G1, c, D, m):
        self.Phi, self.G0, self.G1, self.c, self.D, self.m = Phi, G0, G1, c, D, m
        self._circles = {}  # radius -> (t, log H(r e^{it})) or None (not decidable)
        n = Phi.shape[0]
        self.n = n
        self.lam = np.linalg.eigvals(Phi) if n else np.zeros(0, complex)
        if n:
            # H through the Schur form (see H)
            T, Z = sla.schur(np.asarray(Phi, dtype=complex), output="complex")
            self._T, self._cZ = T, np.asarray(c, dtype=complex) @ Z
            self._b0, self._b1 = Z.conj().T @ G0, Z.conj().T @ G1
            # zeros of H (finite eigenvalues of the Rosenbrock pencil): to place grid points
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
        # (zI - T) y = Z^H (G0 + z G1), H = D + (c Z) y: LAPACK's triangular solve for a
        # few points, else back substitution over every point at once. At an eigenvalue
        # of Phi the value is not finite.
        T = self._T
        y = self._b0[None, :] + z[:, None] * self._b1[None, :]
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            if z.size <= 8:
                for k, zk in enumerate(z):
                    try:
                        y[k] = sla.solve_triangular(zk * np.eye(self.n) - T, y[k],
                                                    check_finite=False)
                    except np.linalg.LinAlgError:  # exactly singular
                        y[k] = np.inf
            else:
                for i in range(self.n - 1, -1, -1):
                    y[:, i] = (y[:, i] + y[:, i + 1:] @ T[i, i + 1:]) / (z - T[i, i])
            out = self.D + y @ self._cZ
        out[~np.isfinite(out)] = complex(np.inf)
        return out

    def stable(self, K) -> bool:
        """Whether every root for gain K has modulus <= 1 + 1e-9 (see delay_stable)."""
        for r in (STABLE_RADIUS, 1.0 + 2e-9, 1.0 + 5e-10):
            k = self.count_inside(r, K)
            if k is not None:
                return k == self.n + self.m
        return delay_radius_dense(self.Phi, self.G0, self.G1, self.c, self.D, K,
                                   self.m) <= STABLE_RADIUS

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
            total = 2 * np.pi * np.sum(np.abs(lam) < r) + np.sum(wrap(np.diff(np.imag(lh))))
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
            da = darg(lam, r, ta, tb)
            if not starts_big[j]:
                total += m * (tb - ta) + da + float(np.angle(1 + Lb) - np.angle(1 + La))
            else:
                phs = np.concatenate([[np.imag(lc[j])], ph[idx[j] + 1: idx[j + 1] + 1],
                                      [np.imag(lc[j + 1])]])
                dH = float(np.sum(wrap(np.diff(phs))))
                total += da + dH + float(np.angle(1 + 1 / Lb) - np.angle(1 + 1 / La))
        k = total / (2 * np.pi)
        if not math.isfinite(k) or abs(k - round(k)) > 1e-3:
            return None
        return int(round(k))


def darg(alpha, r, ta, tb):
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


def delay_radius_dense(Phi, G0, G1, c, D, K, m):
    """Spectral radius of the homogeneous sampled delay loop, by a dense eigensolve.

    Cubic in m and memory m**2: kept as the reference for the tests and the benchmark
    (``bench/bench_stability.py``); the library uses :func:`delay_stable`.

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
