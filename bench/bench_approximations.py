"""Benchmark: the five approximations of s^q (``fotools.approximate``).

For q = 1/2 over [1e-2, 1e2] rad/s: the time to build each approximant at two
orders (best of 5), its degree, and its largest phase and gain error one decade
inside the band. No target: the figures go into the chapter
"Does the approximation matter?" as the methods' cost.

Run: ``python bench/run.py --only approximations``.
"""

from __future__ import annotations

from _timing import best_of

import fotools as fo

Q, BAND, INNER = 0.5, (1e-2, 1e2), (1e-1, 1e1)
ORDERS = {"carlson": (2, 3), "oustaloup": (2, 4), "refined-oustaloup": (4, 8),
          "matsuda": (4, 8), "cfe": (4, 8)}


def run() -> list[str]:
    rows = ["| method | order | degree | build zpk (ms) | build system (ms) "
            "| phase err. inner (deg) | gain err. inner (dB) |",
            "|---|---|---|---|---|---|---|"]
    for method, orders in ORDERS.items():
        for n in orders:
            h = fo.approximation_zpk(Q, method=method, band=BAND, order=n)
            t_zpk = best_of(lambda m=method, k=n: fo.approximation_zpk(Q, method=m, band=BAND,
                                                                        order=k))
            t_sys = best_of(lambda m=method, k=n: fo.approximate(Q, method=m, band=BAND,
                                                                  order=k))
            e = fo.approximation_error(Q, h, band=INNER)
            rows.append(f"| {method} | {n} | {h.degree} | {1e3 * t_zpk:.2f} | "
                        f"{1e3 * t_sys:.2f} | {e.phase_deg:.3f} | {e.gain_db:.3f} |")
    return ["## Approximations of s^q (`fotools.approximate`)", "",
            f"q = {Q}, band {BAND} rad/s, errors on {INNER} rad/s.", ""] + rows
