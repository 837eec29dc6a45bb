"""Timing helper shared by the in-process benchmarks (bench_loops, bench_timeresponse,
bench_approximations)."""

from __future__ import annotations

import math
import time


def best_of(fn, repeats: int = 5) -> float:
    """The shortest of ``repeats`` wall-clock runs of ``fn()``, in seconds."""
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best
