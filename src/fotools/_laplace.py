"""A loop as a function of complex s, for the time responses and stability counts.

The :class:`~fotools.loops.Loop` interface evaluates a loop on the imaginary axis only;
the exact step response (:func:`fotools.fractional_step`), :func:`fotools.loop_at`,
:func:`fotools.rhp_zero_count` and :func:`fotools.loop_stable` need it off the axis, and
its poles, relative degree and leading gain. Each loop class that can give them has a
``laplace_parts()`` method returning a :class:`LaplaceParts`; :func:`parts_of` asks a
loop for it.

Private: :mod:`fotools.fractional` and :mod:`fotools.loops` build the parts,
:mod:`fotools.timeresponse` and :mod:`fotools.matignon` read them.
"""

from __future__ import annotations

import copy

import numpy as np

from . import _validate as _v


def parts_of(loop) -> LaplaceParts:
    """``loop.laplace_parts()``, or TypeError naming the loops that have it."""
    get = getattr(loop, "laplace_parts", None)
    if not callable(get):
        raise TypeError("loop must be a loop that can be evaluated off the imaginary axis "
                        "(ExactLoop, OffsetShapedLoop, ZpkShapedLoop, OffsetStagesLoop or "
                        "FopidLoop: a "
                        f"laplace_parts() method), got {type(loop).__name__}")
    return get()


class LaplaceParts:
    """A loop reduced to the pieces that are evaluated at complex s.

    R(s) prod K_k (s + a_k)^q_k / prod K_j (s^q_j + a_j) * prod (s^q_i + a_i) * zpk shapers
    * FO-PID factors * e^{-s delay}. The offset factors s^q + a with |q| < 1 and a >= 0 have
    no zeros on the principal sheet. A loop class builds its own (``laplace_parts()``):
    an exact loop gives its rational part, factors and delay, and each loop on one adds
    its pieces with :meth:`times`.
    """

    def __init__(self, rational, factors=(), offsets=(), zpks=(), delay=0.0, pids=(),
                 stages=()):
        self.num, self.den = _v.tf_coefficients(rational, "rational part")
        self.pids = tuple(pids)  # (Kp, Ki, lam, Kd, mu): Kp + Ki s^-lam + Kd s^mu
        self.factors = tuple(factors)
        self.offsets = tuple(offsets)
        self.zpks = tuple(zpks)
        self.delay = float(delay)
        self.stages = tuple(stages)  # (q, a): times s^q + a

    def times(self, *, offset=None, zpk=None, pid=None, stage=None) -> LaplaceParts:
        """These parts times one more piece: an offset factor ``(q, a, K)`` (divides by
        K (s^q + a)), a zpk shaper ``(zeros, poles, gain)``, an FO-PID factor
        ``(Kp, Ki, lam, Kd, mu)`` or an offset stage ``(q, a)`` (multiplies by s^q + a)."""
        out = copy.copy(self)
        out.stages = self.stages + ((stage,) if stage is not None else ())
        out.offsets = self.offsets + ((offset,) if offset is not None else ())
        out.zpks = self.zpks + ((zpk,) if zpk is not None else ())
        out.pids = self.pids + ((pid,) if pid is not None else ())
        return out

    def poles(self):
        out = list(np.roots(self.den))
        for _, p, _ in self.zpks:
            out += list(p)
        return out

    def relative_degree(self):
        rho = (self.den.size - self.num.size) - sum(f.q for f in self.factors)
        rho += sum(max(q, 0.0) for q, _, _ in self.offsets)
        rho += sum(len(p) - len(z) for z, p, _ in self.zpks)
        for Kp, _, lam, Kd, mu in self.pids:
            rho += -mu if Kd else (0.0 if Kp else lam)
        rho -= sum(q if (q > 0 or a == 0) else 0.0 for q, a in self.stages)
        return rho

    def leading_gain(self):
        g = self.num[0] / self.den[0] * np.prod([f.K for f in self.factors])
        for q, a, k in self.offsets:
            g = g / (k * a) if q < 0 else g / k
        for _, _, k in self.zpks:
            g = g * k
        for Kp, Ki, _, Kd, _ in self.pids:
            g = g * (Kd if Kd else (Kp if Kp else Ki))
        for q, a in self.stages:  # s^q + a tends to s^q (q > 0 or a = 0), else to a
            g = g * (1.0 if (q > 0 or a == 0) else a)
        return float(np.real(g))

    def log_derivative(self, s):
        """d ln L / ds (without the delay's -delay term)."""
        d = (np.polyval(np.polyder(self.num), s) / np.polyval(self.num, s)
             - np.polyval(np.polyder(self.den), s) / np.polyval(self.den, s))
        for f in self.factors:
            d = d + f.q / (s + f.a)
        for q, a, _ in self.offsets:
            sq = np.exp(q * np.log(s))
            d = d - q * sq / (s * (sq + a))
        for z, p, _ in self.zpks:
            d = d + sum(1.0 / (s - zi) for zi in z) - sum(1.0 / (s - pi) for pi in p)
        for Kp, Ki, lam, Kd, mu in self.pids:
            si, sd = Ki * np.exp(-lam * np.log(s)), Kd * np.exp(mu * np.log(s))
            d = d + (-lam * si + mu * sd) / (s * (Kp + si + sd))
        for q, a in self.stages:
            sq = np.exp(q * np.log(s))
            d = d + q * sq / (s * (sq + a))
        return d

    def __call__(self, s, *, with_delay):
        H = np.polyval(self.num, s) / np.polyval(self.den, s)
        for f in self.factors:
            H = H * (f.K * np.exp(f.q * np.log(s + f.a)))
        for q, a, k in self.offsets:
            H = H / (k * (np.exp(q * np.log(s)) + a))
        for z, p, k in self.zpks:
            zs = np.prod([s - zi for zi in z], axis=0)
            H = H * k * zs / np.prod([s - pi for pi in p], axis=0)
        for Kp, Ki, lam, Kd, mu in self.pids:
            H = H * (Kp + Ki * np.exp(-lam * np.log(s)) + Kd * np.exp(mu * np.log(s)))
        for q, a in self.stages:
            H = H * (np.exp(q * np.log(s)) + a)
        if with_delay and self.delay:
            H = H * np.exp(-s * self.delay)
        return H


def high_frequency_gain(loop: LaplaceParts) -> float:
    """L(inf) without delay: 0 if strictly proper, the limit if of degree 0."""
    rho = loop.relative_degree()
    if rho < -1e-12:
        raise ValueError(f"loop must be proper (relative degree >= 0), got relative degree {rho}")
    if rho > 1e-12:
        return 0.0
    return loop.leading_gain()
