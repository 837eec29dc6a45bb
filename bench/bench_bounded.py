"""Benchmark: bounded, near-linear time of the time-domain entries (issue 29, item 3).

Each row is a case that ran for seconds to forever before, timed now. The "before"
column is the figure recorded in the issue, on the same cases:

1. Product integration (``fractional_step(method="product-integration")``) on the
   dead-time loop with the exact eq. 24 shaper up to t = 10 s at dt = 0.0025 and
   0.00125 s (4,000 and 8,000 steps, each run again at dt/2): O(N^2) before, now an
   online FFT solver. The ratio of the two times shows the growth in N.
2. ``fractional_step`` on 5/(1.5 s + 1) 0.1 s^-0.5 with a delay of 1e-12 s and of
   0.003 s, 201 points up to 10 s: the delay series had t/tau terms.
3. ``ideal_step`` on 10,000 points (gamma = 1.5, wc t up to 60): mpmath's 40-digit
   series, about 1 ms a point, before; the integral representation in double now.
4. ``carlson_eq3_response(1, 3, 10**400, [1.0])``: it never returned; it now stops at
   the fixed point. And the refusal of ``(1, 10**6, 10**400)``, which cannot converge.

Run: ``python bench/run.py --only bounded``.
"""

from __future__ import annotations

import control as ct
import numpy as np
from _timing import best_of

import fotools as fo
from fotools.paper import cases

TARGET_S = 1.0  # each case, on this 2-core machine


def run() -> list[str]:
    S = ct.tf("s")
    dead_time = cases.foptd_loop("exact")
    t10 = np.linspace(0.0, 10.0, 201)

    def short_delay(tau):
        return fo.fractional.exact_loop(5 / (1.5 * S + 1), fo.FractionalFactor(-0.5, K=0.1),
                                        delay=tau)

    def refused():
        try:
            fo.approximations.carlson_eq3_response(1, 10**6, 10**400, [1.0])
        except ValueError:
            return
        raise AssertionError("carlson_eq3_response(1, 10**6, 10**400) was not refused")

    timed = [
        ("product integration, dt = 0.0025 s (4,000 + 8,000 steps)", "0.9",
         lambda: fo.timeresponse.fractional_step(dead_time, t=t10, method="product-integration",
                                    dt=0.0025)),
        ("product integration, dt = 0.00125 s (8,000 + 16,000 steps)", "10",
         lambda: fo.timeresponse.fractional_step(dead_time, t=t10, method="product-integration",
                                    dt=0.00125)),
        ("fractional_step, delay 1e-12 s", "> 30 (never returned)",
         lambda: fo.timeresponse.fractional_step(short_delay(1e-12), t=t10)),
        ("fractional_step, delay 0.003 s", "6",
         lambda: fo.timeresponse.fractional_step(short_delay(0.003), t=t10)),
        ("ideal_step, 10,000 points", "about 10 (1 ms a point)",
         lambda: fo.bodeideal.ideal_step(1.5, np.linspace(0.0, 60.0, 10_000))),
        ("carlson_eq3_response(1, 3, 10**400, [1.0])", "never returned",
         lambda: fo.approximations.carlson_eq3_response(1, 3, 10**400, [1.0])),
        ("carlson_eq3_response(1, 10**6, 10**400, [1.0]): refused", "never returned",
         refused),
    ]
    rows = ["| case | before (s) | after (s) | target (s) | pass |", "|---|---|---|---|---|"]
    seconds = []
    for name, before, fn in timed:
        sec = best_of(fn, repeats=3)
        seconds.append(sec)
        rows.append(f"| {name} | {before} | {sec:.3f} | {TARGET_S:g} | "
                    f"{'pass' if sec < TARGET_S else 'FAIL'} |")
    ratio = seconds[1] / seconds[0]
    lines = ["## Bounded, near-linear time (issue 29, item 3)", "",
             "### Time per case", ""] + rows
    lines += ["", "### Growth of product integration in the number of steps", "",
              "| halving dt: time ratio before | after | linear in N would give |",
              "|---|---|---|",
              f"| about 11 | {ratio:.2f} | 2 |", ""]
    # the accuracy the faster runs keep: the step-halving estimates of the two runs
    pi = [fo.timeresponse.fractional_step(dead_time, t=t10, method="product-integration", dt=dt)
          for dt in (0.0025, 0.00125)]
    auto = fo.timeresponse.fractional_step(dead_time, t=t10)
    lines += ["### Accuracy kept", "",
              "| run | max est. error | max difference from Talbot |", "|---|---|---|"]
    for dt, res in zip((0.0025, 0.00125), pi, strict=True):
        lines.append(f"| product integration, dt = {dt} s | {res.error_max:.1e} | "
                     f"{float(np.max(np.abs(res.y - auto.y))):.1e} |")
    return lines
