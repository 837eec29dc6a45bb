"""Benchmark: exact step responses of fractional loops (``fotools.timeresponse.fractional_step``).

1. Time for 1,000 time points of the dead-time loop with the exact shaper of
   eq. 24 (``cases.foptd_loop("exact")``, exact 1 s delay, t = 0..30 s) and of
   the DC-motor loop with the exact eq. 21 cascade, by each method. Target:
   under 1 s for the dead-time loop (issue 18), default (auto) method.
2. Agreement of the two methods on the same grids, and their error estimates.

Run: ``python bench/run.py --only timeresponse``.
"""

from __future__ import annotations

import numpy as np
from _timing import best_of

import fotools as fo
from fotools.paper import cases

TARGET_S = 1.0



def run() -> list[str]:
    loops = [
        ("dead-time loop, exact eq. 24 shaper", cases.foptd_loop("exact"), 1.0, 30.0, True),
        ("DC motor, exact eq. 21 cascade", cases.dc_motor_loop("cascade_exact"),
         cases.dc_motor_case("cascade_exact").gain, 200.0, False),
    ]
    rows = ["| loop | method | time for 1000 points (s) | target (s) | pass | max est. error |",
            "|---|---|---|---|---|---|"]
    agree = ["| loop | max difference Talbot vs product integration |", "|---|---|"]
    for name, loop, K, t_max, targeted in loops:
        t = np.linspace(0.0, t_max, 1000)
        results = {}
        for method in ("auto", "talbot", "product-integration"):
            res = fo.timeresponse.fractional_step(loop, K=K, t=t, method=method)
            results[method] = res
            sec = best_of(lambda m=method, L=loop, k=K, tt=t: fo.timeresponse.fractional_step(
                L, K=k, t=tt, method=m), repeats=3)
            target = TARGET_S if (targeted and method == "auto") else None
            verdict = "-" if target is None else ("pass" if sec < target else "FAIL")
            rows.append(f"| {name} | {res.method} (asked: {method}) | {sec:.3f} | "
                        f"{'-' if target is None else target} | {verdict} | "
                        f"{res.error_max:.1e} |")
        diff = float(np.max(np.abs(results["talbot"].y - results["product-integration"].y)))
        agree.append(f"| {name} | {diff:.1e} |")
    return (["## Exact step responses of fractional loops "
             "(`fotools.timeresponse.fractional_step`)", "",
             "### Time for 1,000 points", ""] + rows
            + ["", "### Agreement of the two methods", ""] + agree)
