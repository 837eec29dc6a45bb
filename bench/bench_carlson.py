"""Benchmark: Carlson's iteration in exact integer arithmetic against naive sympy.

Figures, side by side in one run:

* the time to build ``carlson(1/2, 4)`` (order 40) against the same recurrence
  done symbolically with sympy ``cancel`` at each step, then converted to a
  transfer function;
* the time to evaluate that order-40 response at 10,000 frequencies;
* the largest phase error against the exact s^q for n = 1..4, inside the
  valid band of Section II-B, [alpha, 1/alpha] with alpha = (1-q)/(1+q)
  ([1/3, 3] rad/s for q = 1/2). That band is the one the paper defines for
  the first-order form; it is kept fixed for every n, so a larger n must be
  at least as good on it. The band where the error stays below 1 degree,
  which widens with n, is reported beside it.

Run: ``python bench/run.py --only carlson``.
"""

from __future__ import annotations

import time
from fractions import Fraction

import control as ct
import numpy as np
import sympy as sp

import fotools as fo


def _best(fn, repeats):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _naive_sympy(p=2, n=4):
    sp.core.cache.clear_cache()  # no help from sympy's cache between repeats
    s = sp.symbols("s")
    H = sp.Integer(1)
    for _ in range(n):
        H = sp.cancel(H * ((p - 1) * H**p + (p + 1) * s) / ((p + 1) * H**p + (p - 1) * s))
    num, den = sp.fraction(H)
    return ct.tf([float(c) for c in sp.Poly(num, s).all_coeffs()],
                 [float(c) for c in sp.Poly(den, s).all_coeffs()])


def _max_phase_error_deg(q, n, w):
    if fo.approximations.carlson_order(q, n) <= fo.approximations.CARLSON_MAX_ORDER:
        H = fo.carlson(q, n)(1j * w)
    else:
        H = fo.carlson_response(q, n, w)
    return float(np.max(np.abs(np.degrees(np.angle(H)) - 90 * float(q))))


def _one_degree_band(q, n):
    w = np.logspace(-6, 6, 12001)
    ok = np.abs(np.degrees(np.angle(fo.carlson_response(q, n, w))) - 90 * float(q)) < 1
    i0 = w.size // 2
    if not ok[i0]:
        return None
    lo, hi = i0, i0
    while lo > 0 and ok[lo - 1]:
        lo -= 1
    while hi < w.size - 1 and ok[hi + 1]:
        hi += 1
    return w[lo], w[hi]


def run() -> list[str]:
    q = Fraction(1, 2)
    t_fast = _best(lambda: fo.carlson(q, 4), 20)
    t_sym = _best(_naive_sympy, 3)
    H_fast, H_sym = fo.carlson(q, 4), _naive_sympy()
    w_chk = np.logspace(-3, 3, 301)
    agree = float(np.max(np.abs(H_fast(1j * w_chk) / H_sym(1j * w_chk) - 1)))

    w = np.logspace(-3, 3, 10_000)
    t_eval = _best(lambda: H_fast(1j * w), 50)
    t_frd = _best(lambda: ct.frequency_response(H_fast, w), 20)
    t_iter = _best(lambda: fo.carlson_response(q, 4, w), 50)

    band = fo.firstorder.valid_band(q)
    w_band = np.logspace(np.log10(band.w_low), np.log10(band.w_high), 2001)
    errs = {n: _max_phase_error_deg(q, n, w_band) for n in (1, 2, 3, 4)}

    # all q = m/p with p <= 10 at n = 3, each in its own valid band
    worst_q, worst = None, 0.0
    for p in range(2, 11):
        for m in range(1, p):
            f = Fraction(m, p)
            if f.denominator != p:
                continue
            b = fo.firstorder.valid_band(f)
            e = _max_phase_error_deg(f, 3, np.logspace(np.log10(b.w_low), np.log10(b.w_high), 801))
            if e > worst:
                worst_q, worst = f, e

    def ok(flag):
        return "pass" if flag else "FAIL"

    lines = [
        "## Carlson's iteration (`fotools.carlson`)",
        "",
        "| figure | measured | target | result |",
        "| --- | --- | --- | --- |",
        f"| `carlson(1/2, 4)` (order 40), exact integers, best of 20 | {t_fast * 1e3:.3f} ms "
        f"| >= 5x faster than sympy | {ok(t_sym / t_fast >= 5)} |",
        f"| same recurrence with sympy `cancel`, best of 3 | {t_sym * 1e3:.1f} ms "
        f"| (reference) | speed-up {t_sym / t_fast:.0f}x |",
        f"| both results agree (max relative difference on 1e-3..1e3 rad/s) | {agree:.1e} | "
        f"< 1e-9 | {ok(agree < 1e-9)} |",
        f"| order-40 response at 10,000 frequencies, `H(1j*w)`, best of 50 | {t_eval * 1e3:.2f} ms "
        f"| < 5 ms | {ok(t_eval < 5e-3)} |",
        f"| same through `ct.frequency_response`, best of 20 | {t_frd * 1e3:.2f} ms "
        f"| (information) | |",
        f"| same by `carlson_response` (iteration per frequency), best of 50 | "
        f"{t_iter * 1e3:.2f} ms | < 5 ms | {ok(t_iter < 5e-3)} |",
    ]
    for n, e in errs.items():
        target = "< 0.01 deg" if n == 3 else "(information)"
        res = ok(e < 0.01) if n == 3 else ""
        lines.append(
            f"| max phase error, q = 1/2, n = {n} (order {fo.approximations.carlson_order(q, n)}), "
            f"valid band [{band.w_low:.3g}, {band.w_high:.3g}] rad/s | {e:.2e} deg | {target} "
            f"| {res} |"
        )
    for n in (1, 2, 3, 4):
        b1 = _one_degree_band(q, n)
        text = "none (error at the centre > 1 deg)" if b1 is None else (
            f"[{b1[0]:.3g}, {b1[1]:.3g}] rad/s")
        lines.append(f"| band with phase error < 1 deg, q = 1/2, n = {n} | {text} "
                     "| widens with n | |")
    lines += [
        f"| worst max phase error at n = 3 over all m/p, p <= 10, each in its own valid band "
        f"| {worst:.2e} deg at q = {worst_q} | (information) "
        f"| {'within' if worst < 0.01 else 'above'} 0.01 deg |",
        "",
        "The valid band is Section II-B's [min(alpha, 1/alpha), max(alpha, 1/alpha)], "
        "alpha = (1-q)/(1+q), held fixed for every n. Orders above "
        f"{fo.approximations.CARLSON_MAX_ORDER} are evaluated with `carlson_response`.",
    ]
    return lines


if __name__ == "__main__":
    print("\n".join(run()))
