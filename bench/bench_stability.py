"""Benchmark: the stability test of the sampled delay loop in ``closed_loop_step``.

With a dead time of m = delay/dt samples the sampled loop has n + m states (the
plant and a delay line). The old test solved that dense (n+m) x (n+m)
eigenproblem: cubic time, m**2 memory. The library now counts the roots of the
characteristic polynomial z^m a(z) + K b(z) inside the circle 1 + 1e-9 by the
argument principle (``fotools._delayline.delay_stable``), at a cost independent
of m. Figures, for delay/dt = 100, 1,000 and 10,000:

* the verdict of the new test (target: under 0.5 s at 10,000 steps);
* the spectral radius by bisection on the count (``delay_radius``), for
  information;
* the dense solve it replaces, where it finishes in reasonable time (at 10,000
  steps it needs 0.8 GB and minutes, so it is only extrapolated), and the
  agreement of the two radii.

Loop: the paper's FOPTD plant 1/(s + 1) with delay 1 s under the gain K = 1,
and the same plant behind a Carlson n = 3 shaper of s^(1/2) (14 states).
Run: ``python bench/run.py --only stability``.
"""

from __future__ import annotations

import timeit

import control as ct

import fotools as fo
from fotools._delayline import delay_radius, delay_radius_dense, delay_stable, foh, rational_ss

TARGET_S = 0.5
STEPS = (100, 1_000, 10_000)
DENSE_MAX = 1_000  # the dense solve above this takes minutes


def _best(fn, repeats):
    """Best wall time of ``repeats`` calls, and the result."""
    return min(timeit.repeat(fn, number=1, repeat=repeats)), fn()


def run() -> list[str]:
    s = ct.tf("s")
    loops = {"1/(s + 1)": 1 / (s + 1),
             "Carlson n = 3 (q = 1/2) x 1/(s + 1)": fo.carlson(0.5, 3) * (1 / (s + 1))}
    lines = [
        "## Delay-line stability test (`closed_loop_step`)",
        "",
        "| loop | delay/dt | verdict (new) | radius (new, bisection) | dense solve (old) "
        "| radius difference | target (verdict) | result |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, L in loops.items():
        A, B, C, D, _ = rational_ss(L, 0.0)
        c = C.ravel()
        for m in STEPS:
            args = (*foh(A, B, 1.0 / m), c, D, 1.0, m)
            t_v, stable = _best(lambda args=args: delay_stable(*args), 3)
            t_r, r_new = _best(lambda args=args: delay_radius(*args), 1)
            if m <= DENSE_MAX:
                t_d, r_old = _best(lambda args=args: delay_radius_dense(*args), 1)
                dense = f"{t_d:.3f} s"
                diff = f"{abs(r_new - r_old):.1e}"
            else:
                dense, diff = "not run (cubic: minutes, 0.8 GB)", ""
            ok = "pass" if t_v < TARGET_S else "FAIL"
            lines.append(
                f"| {name} | {m:,} | {t_v * 1e3:.1f} ms ({'stable' if stable else 'unstable'}) "
                f"| {t_r:.3f} s ({r_new:.12f}) | {dense} | {diff} | < {TARGET_S} s | {ok} |")
    return lines
