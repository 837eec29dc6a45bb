"""Benchmark: run time of the flat-phase designer (`fotools.flat_phase`), per case and stages.

For each case study the target is the crossover and phase margin of the paper's
own shaped loop (DC motor: the eq. 21 cascade normalised to the PI crossover;
dead-time plant: the exact eq. 24 loop), the comparison of
``book/comparison.md``. Two figures per design, best of 3:

* the design alone (``spread=False``): solver, independent metrics, Oustaloup
  realisation; target < 2 s on 2 cores;
* with the overshoot spread over 0.5x-2x (21 step responses of the realised loop).

Run: ``python bench/run.py --only design``.
"""

from __future__ import annotations

import time
import warnings

import fotools as fo


def _best(fn, repeats):
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _cases():
    dc = fo.paper.cases.dc_motor_case("cascade_exact")
    ft = fo.paper.cases.foptd_case("exact")
    return [
        ("DC motor", fo.dc_motor(), fo.paper.cases.dc_motor_controller(), dc.wgc, dc.pm_deg),
        ("dead-time plant", fo.foptd(), fo.paper.cases.foptd_controller(), ft.wgc, ft.pm_deg),
    ]


def run() -> list[str]:
    lines = [
        "## Flat-phase designer (`fotools.flat_phase`)",
        "",
        "| case | wgc (rad/s) | PM target (deg) | stages | met | design, best of 3 "
        "| with 0.5x-2x spread | target | result |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fo.DesignWarning)
        for name, plant, ctrl, wgc, pm in _cases():
            for n in (1, 2, 3):
                t_design, d = _best(lambda p=plant, c=ctrl, w=wgc, m=pm, k=n: fo.flat_phase(
                    p, c, wgc=w, pm_deg=m, stages=k, spread=False), 3)
                t_full, _ = _best(lambda p=plant, c=ctrl, w=wgc, m=pm, k=n: fo.flat_phase(
                    p, c, wgc=w, pm_deg=m, stages=k, spread=True), 3)
                lines.append(
                    f"| {name} | {wgc:.4f} | {pm:.2f} | {n} | {'yes' if d.met else 'no'} "
                    f"| {t_design:.3f} s | {t_full:.3f} s | < 2 s (design) "
                    f"| {'pass' if t_design < 2.0 else 'FAIL'} |")
    lines += ["", "A design that is not met (one stage on both cases) is the least-squares "
              "compromise with its stated misses; its time is measured all the same."]
    return lines
