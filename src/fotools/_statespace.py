"""Well-conditioned state-space cascades of rational parts (shared by the loops and metrics).

A high-order rational part expanded into one polynomial pair is inaccurate in floating
point (see the book's notes on Carlson's iteration); these builders keep it as a series of
first- and second-order sections instead. Private: :mod:`fotools.loops`,
:mod:`fotools.isodamping`, :mod:`fotools._oustaloup` and :mod:`fotools.approximations`
import them from here; :func:`dc_gain` is the DC gain that
:func:`fotools.isodamping.overshoot_spread` and :class:`fotools.widgets.GainExplorer` take as
the final value.
"""

from __future__ import annotations

import math

import control as ct
import numpy as np

from . import _validate as _v


def _groups(roots):
    """Monic real polynomials of degree <= 2, in order of root magnitude.

    Conjugate pairs stay together; real roots are paired with their
    neighbour in magnitude, so that matching pole and zero groups nearly
    cancel and every section of the cascade stays close to unit gain.
    """
    roots = np.asarray(roots, dtype=complex)
    items = sorted([(abs(r), np.array([1.0, -2 * r.real, abs(r) ** 2])) for r in roots
                    if r.imag > 0] + [(abs(r.real), np.array([1.0, -r.real])) for r in roots
                                      if r.imag == 0], key=lambda x: x[0])
    out, pending = [], None
    for _, poly in items:
        if len(poly) == 3:
            out.append(poly)
        elif pending is None:
            pending = poly
        else:
            out.append(np.polymul(pending, poly))
            pending = None
    if pending is not None:
        out.append(pending)
    return out


def zpk_ss(zeros, poles, gain) -> ct.StateSpace:
    """Well-conditioned cascade of first/second-order sections for a proper zpk."""
    dens = _groups(poles)
    nums = [np.array([1.0]) for _ in dens]
    room = [len(d) - 1 for d in dens]
    for zg in _groups(zeros):  # in magnitude order: each group goes to the first free section
        deg = len(zg) - 1
        for i in range(len(dens)):
            if room[i] >= deg:
                nums[i] = np.polymul(nums[i], zg)
                room[i] -= deg
                break
        else:
            raise ValueError("cannot fit the zeros into proper sections (more zeros than poles?)")
    parts = [tf_ss(ct.tf(nu, de)) for nu, de in zip(nums, dens, strict=True)]
    if not parts:
        return ct.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[gain]])
    parts[-1] = parts[-1] * gain
    return series(parts)


def tf_ss(sys):
    return sys if isinstance(sys, ct.StateSpace) else ct.ss(_v.proper_tf(sys, "L"))


def series(parts):
    """Series connection u -> parts[0] -> parts[1] -> ... (plain matrices, no naming)."""
    A = np.zeros((0, 0))
    B = np.zeros((0, 1))
    C = np.zeros((1, 0))
    D = np.ones((1, 1))
    for s in parts:
        A2, B2, C2, D2 = (np.atleast_2d(np.asarray(m, dtype=float))
                          for m in (s.A, s.B, s.C, s.D))
        n1, n2 = A.shape[0], A2.shape[0] if A2.size else 0
        if n2 == 0:
            C, D = D2 @ C, D2 @ D
            continue
        A = np.block([[A, np.zeros((n1, n2))], [B2.reshape(n2, 1) @ C, A2]])
        B = np.vstack([B, B2.reshape(n2, 1) @ D])
        C = np.hstack([D2 @ C, C2.reshape(1, n2)])
        D = D2 @ D
    return ct.ss(A, B, C, D)


def dc_gain(system) -> float:
    """L(0) of a SISO TransferFunction or StateSpace; inf for a pole at the origin."""
    if isinstance(system, ct.StateSpace):
        A, B, C, D = (np.asarray(m, dtype=float) for m in (system.A, system.B, system.C, system.D))
        if A.size == 0:
            return float(D[0, 0])
        if np.min(np.abs(np.linalg.eigvals(A))) < 1e-12 * max(1.0, np.abs(A).max()):
            return math.inf
        return float(D[0, 0] - (C @ np.linalg.solve(A, B))[0, 0])
    num = np.asarray(system.num[0][0], dtype=float)
    den = np.asarray(system.den[0][0], dtype=float)
    if abs(den[-1]) < 1e-14 * np.max(np.abs(den)):
        return math.inf
    return float(num[-1] / den[-1])
