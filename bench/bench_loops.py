"""Benchmark: exact-delay closed-loop step responses (fotools.simulate).

1. A gain sweep of 21 step responses of the dead-time loop (eq. 22-24) with the
   dead time held exactly: the PID loop, and the loop with the order-42 Carlson
   model of the eq. 24 shaper. Target: under 2 s each.
2. The error of the exact-delay simulation, side by side with the same loop with
   the delay replaced by Pade approximants of order 1-10, all at the same step
   size. References: the closed form of the method of steps (integrator with
   delay), and the exact-delay simulation at a ten times smaller step (dead-time
   loop of eq. 22-24 with the first-order shaper).
"""

from __future__ import annotations

import math

import control as ct
import numpy as np
from _timing import best_of

import fotools as fo
from fotools.paper import cases

TARGET_SWEEP_S = 2.0


def run() -> list[str]:
    lines = ["## Loops with exact dead time (`fotools.simulate`)", ""]
    lines += _sweep_section()
    lines += [""]
    lines += _pade_section()
    return lines


def _sweep_section():
    gains = np.linspace(0.8, 1.2, 21)
    rows = [
        "| loop | states | steps | delay steps | time for 21 gains (s) | target (s) | pass |",
        "|---|---|---|---|---|---|---|",
    ]
    pid = cases.foptd_loop("pid")
    shaped = cases.foptd_loop("carlson3")
    for name, system in (("PID eq. 23 + plant eq. 22", pid.rational),
                         ("with Carlson n=3 shaper (eq. 24)", shaped.system)):
        sweep = fo.simulate.closed_loop_steps(system, gains, delay=1.0, t_final=60.0, dt=0.01)
        t = best_of(lambda s=system: fo.simulate.closed_loop_steps(s, gains, delay=1.0,
                                                                   t_final=60.0,
                                                             dt=0.01))
        states = ct.ss(system).nstates
        rows.append(f"| {name} | {states} | {sweep.t.size - 1} | {sweep.delay_steps} | "
                    f"{t:.3f} | {TARGET_SWEEP_S} | {'pass' if t < TARGET_SWEEP_S else 'FAIL'} |")
    return ["### Gain sweep: 21 step responses, exact delay, t = 0..60 s, dt = 0.01 s", ""] + rows


def _method_of_steps(t, K, tau):
    total = np.zeros_like(t)
    for n in range(1, int(t.max() / tau) + 1):
        total += (-K) ** n * np.clip(t - n * tau, 0, None) ** n / math.factorial(n)
    return -total


def _pade_section():
    dt = 0.01
    integ = ct.tf([1.0], [1.0, 0.0])
    # case A: integrator with delay, closed form
    exact_a = fo.simulate.closed_loop_step(integ, delay=1.0, t_final=10.0, dt=dt)
    ref_a = _method_of_steps(exact_a.t, 1.0, 1.0)
    # case B: dead-time loop with the first-order eq. 24 shaper, reference at dt/10
    L_b = cases.foptd_loop("first_order").rational
    exact_b = fo.simulate.closed_loop_step(L_b, delay=1.0, t_final=60.0, dt=dt)
    ref_b = fo.simulate.closed_loop_step(L_b, delay=1.0, t_final=60.0, dt=dt / 10).y[::10]
    rows = [
        "| model | max error, 1/s e^{-s} | RMS error, 1/s e^{-s} | max error, eq. 22-24 loop "
        "| RMS error, eq. 22-24 loop |",
        "|---|---|---|---|---|",
        _row("exact delay (this module)", exact_a.y - ref_a, exact_b.y - ref_b),
    ]
    for n in range(1, 11):
        ya = fo.simulate.closed_loop_step_pade(integ, delay=1.0, order=n, t_final=10.0, dt=dt).y
        yb = fo.simulate.closed_loop_step_pade(L_b, delay=1.0, order=n, t_final=60.0, dt=dt).y
        rows.append(_row(f"Pade order {n}", ya - ref_a, yb - ref_b))
    best_pade = min(abs(fo.simulate.closed_loop_step_pade(integ, delay=1.0, order=n, t_final=10.0,
                                                 dt=dt).y - ref_a).max() for n in range(1, 11))
    ratio = best_pade / abs(exact_a.y - ref_a).max()
    return [f"### Step-response error at equal step size dt = {dt} s", "",
            "References: closed form by the method of steps for 1/s with a 1 s delay (unit "
            "gain, t = 0..10 s); the exact-delay simulation at dt/10 for the eq. 22-24 loop "
            "with the first-order shaper (t = 0..60 s).", ""] + rows + [
        "", "| figure | measured | target | pass |", "|---|---|---|---|",
        f"| best Pade max error / exact-delay max error (1/s e^-s) | {ratio:.0f} | > 1 | "
        f"{'pass' if ratio > 1 else 'FAIL'} |"]


def _row(name, da, db):
    def fmt(x):
        return f"{x:.2e}"

    return (f"| {name} | {fmt(np.abs(da).max())} | {fmt(np.sqrt(np.mean(da**2)))} | "
            f"{fmt(np.abs(db).max())} | {fmt(np.sqrt(np.mean(db**2)))} |")
