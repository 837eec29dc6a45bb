r"""The reproduction ledger: every equation, figure and numerical claim of the paper, checked.

Each row of :func:`ledger` is computed here, by one private function per
claim, from the tested functions of :mod:`fotools`. The verdict is not typed
in: each check states the condition under which the claim holds and decides
it from the numbers it computed (the tests inspect this module and refuse a
verdict written as a literal string). A claim that needs something the paper
does not give is decided from ``_PAPER_GIVES``, which records what the
paper states. The numbers themselves travel in :attr:`LedgerRow.values`, so
the book's ledger chapter and the tests read the same figures.

Verdicts are one of :data:`VERDICTS`:

* ``"holds"``: the computation agrees with the paper;
* ``"holds with a correction"``: it agrees once the stated correction is made;
* ``"does not hold"``: it disagrees, and :attr:`LedgerRow.computed` says by how much;
* ``"cannot be checked"``: something the check needs is missing from the paper.

Two thresholds turn the paper's words into numbers: a phase curve is
*flat* at crossover when its slope is below :data:`FLAT_SLOPE_DEG_PER_DECADE`
in magnitude, and a loop is *iso-damped* over a gain range when its
overshoot spread is below :data:`ISO_SPREAD_PCT` percentage points.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field, replace
from fractions import Fraction
from types import MappingProxyType

import control as ct
import numpy as np
import sympy as sp
from scipy.optimize import minimize_scalar

from .. import _validate as _v
from .._carlson import carlson, carlson_eq3_response, carlson_order, carlson_response
from ..alphasearch import alpha_search, characteristic_polynomial, paper_routh_rows, shaped_loop
from ..controllers import closed_loop_modes
from ..firstorder import carlson_first_order, q_from_alpha, valid_band
from ..fractional import fractional_response
from ..isodamping import FLAT_SLOPE_DEG_PER_DECADE, ISO_SPREAD_PCT, phase_slope_deg_per_decade
from ..plants import dc_motor, foptd
from ..routh import routh_array
from ..shapers import (
    offset_peak_frequency,
    offset_shaper,
    shifted_peak_frequency,
    shifted_peak_phase_deg,
    shifted_shaper,
)
from ..stability import gain_crossover_estimate, marginal_gain, stability_ratio
from . import cases

__all__ = [
    "FLAT_SLOPE_DEG_PER_DECADE",
    "ISO_SPREAD_PCT",
    "VERDICTS",
    "LedgerRow",
    "ledger",
]

VERDICTS = ("holds", "holds with a correction", "does not hold", "cannot be checked")

# What the supplied text of the paper states, for the checks that need it (None: not given).
_PAPER_GIVES = MappingProxyType({
    # He et al.'s LQR tuning [6]: the closed-loop damping and natural frequency (rad/s)
    # asked of each case study. Sec. III-A states them; Sec. III-B states none (nor weights).
    "tuning_spec_dc_motor": (0.8, 3.0),
    "tuning_spec_foptd": None,
    # Fig. 2: the loop gains of the step responses
    "fig2_gains": None,
    # the highest citation number in the text, and the entries of its reference list
    "references_cited": 12,
    "references_listed": 0,
})


@dataclass(frozen=True)
class LedgerRow:
    """One checked claim of the paper.

    Attributes
    ----------
    item : str
        Where the claim stands in the paper (``"eq. 3"``, ``"Fig. 4"``).
    paper : str
        What the paper says.
    computed : str
        What fotools computes, with the numbers.
    verdict : str
        One of :data:`VERDICTS`, decided from the numbers.
    correction : str
        The corrected version, or the reason it cannot be checked ('' if none).
    chapter : str
        Document name of the chapter that shows the computation.
    values : Mapping[str, float]
        The numbers behind ``computed``.
    approximation : str
        For a claim judged through a rational realisation of a fractional shaper
        (eq. 21 and eq. 24), whether its verdicts survive the exact loop and every
        approximation of :mod:`fotools.approximations`
        (:func:`fotools.paper.robustness.robustness_note`); '' for the other rows.
    """

    item: str
    paper: str
    computed: str
    verdict: str
    correction: str
    chapter: str
    values: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    approximation: str = ""

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict must be one of {VERDICTS}, got {self.verdict!r}")
        object.__setattr__(self, "values", MappingProxyType(dict(self.values)))


def ledger(*, approximations: bool = True) -> tuple[LedgerRow, ...]:
    """Check every claim of the paper; one :class:`LedgerRow` per claim, in paper order.

    Parameters
    ----------
    approximations : bool, default True
        Also re-run the eq. 21 and eq. 24 verdicts on the exact fractional loop and
        ten rational approximations (:func:`fotools.paper.robustness.verdict_robustness`,
        some 20 s), and say in each row's ``approximation`` whether they hold up.

    Returns
    -------
    tuple of LedgerRow

    See Also
    --------
    LedgerRow : one row; the ledger chapter renders the rows as its table.
    fotools.paper.robustness.verdict_robustness : the approximation check behind
        ``approximations``.

    Examples
    --------
    >>> rows = ledger(approximations=False)
    >>> [r.verdict for r in rows if r.item == "eq. 3"]
    ['does not hold']
    >>> all(r.verdict in VERDICTS for r in rows)
    True
    """
    approximations = _v.flag(approximations, "approximations")
    rows = []
    for check in _CHECKS:
        out = check()
        rows.extend(out if isinstance(out, list) else [out])
    if approximations:
        # late: robustness imports this module's thresholds
        from .robustness import CLAIMS, robustness_note

        claim_of = {item: claim for claim, item in CLAIMS.items()}
        rows = [replace(r, approximation=robustness_note(claim_of[r.item]))
                if r.item in claim_of else r for r in rows]
    return tuple(rows)


# --------------------------------------------------------------------------
# Section II: Carlson's approach and the first-order form (chapter carlson)
# --------------------------------------------------------------------------

def _phase_deg(sys_or_values, w=1.0) -> float:
    if isinstance(sys_or_values, ct.TransferFunction | ct.StateSpace):
        H = complex(sys_or_values(1j * w))
    else:
        H = complex(np.atleast_1d(sys_or_values)[0])
    return math.degrees(math.atan2(H.imag, H.real))


def _eq1_2() -> LedgerRow:
    ph = _phase_deg(carlson(Fraction(1, 3), 3))
    err = abs(ph - 30.0)
    return LedgerRow(
        "eq. 1-2", r"$H = G^q$ with $q = m/p$ is found by Newton's iteration",
        f"the 3-step approximant of $s^{{1/3}}$ has phase {ph:.6f} deg at 1 rad/s "
        f"(exact 30 deg; error {err:.1e} deg)",
        "holds" if err < 1e-3 else "does not hold", "", "carlson", {"phase_deg": ph},
    )


def _eq3() -> LedgerRow:
    printed = _phase_deg(carlson_eq3_response(1, 10, 4, 1.0))
    correct = _phase_deg(carlson_response(Fraction(1, 10), 4, 1.0))
    fails = abs(printed - 9.0) > 1.0 and abs(correct - 9.0) < 0.01
    return LedgerRow(
        "eq. 3", r"$H_i = H_{i-1} \frac{(p-m)H_{i-1}^2 + (p+m)G}{(p+m)H_{i-1}^2 + (p-m)G}$ "
        r"approximates $G^{m/p}$",
        f"for q = 1/10 after 4 steps the printed recurrence has phase {printed:.2f} deg at "
        f"1 rad/s instead of 9 deg (its attracting fixed point is $H^2 = G$, so it tends to "
        f"$\\sqrt{{s}}$); "
        f"Carlson's iteration gives {correct:.4f} deg",
        "does not hold" if fails else "holds",
        r"use $H^p$ and $p \mp 1$ for the $1/p$ root, then raise to the $m$-th power"
        if fails else "",
        "carlson", {"printed_deg": printed, "correct_deg": correct},
    )


def _eq4_5() -> LedgerRow:
    G = carlson_first_order(-0.5)
    alpha = float(G.num[0][0][-1])
    ph = _phase_deg(G)
    return LedgerRow(
        "eq. 4-5", r"$s^{-q} = \frac{s + \alpha}{\alpha s + 1}$ with "
        r"$\alpha = \frac{p+m}{p-m} > 1$",
        f"for q = 1/2, alpha = {alpha:g}: phase {ph:.2f} deg at 1 rad/s against -45 deg",
        "holds with a correction" if ph < 0 and abs(ph + 45) > 1 else "holds",
        "read '=' as a first-order approximation (exact phase only in the limit of a "
        "small order)", "carlson", {"alpha": alpha, "phase_deg": ph},
    )


def _eq6_8() -> LedgerRow:
    q_int, q_diff = q_from_alpha(3.0), q_from_alpha(1 / 3)
    unified = math.isclose(q_int, -0.5) and math.isclose(q_diff, 0.5)
    return LedgerRow(
        "eq. 6, 8", r"$q = \frac{\alpha-1}{\alpha+1}$ for the integrator, "
        r"$\frac{1-\alpha}{1+\alpha}$ for the differentiator",
        f"alpha = 3 gives q = {q_int:g}, alpha = 1/3 gives q = {q_diff:g} from the one formula "
        "q = (1-alpha)/(1+alpha) with a signed q",
        "holds" if unified else "does not hold", "", "carlson",
        {"q_alpha3": q_int, "q_alpha_third": q_diff},
    )


def _eq7() -> LedgerRow:
    ph = _phase_deg(carlson_first_order(0.5))
    return LedgerRow(
        "eq. 7", r"$\frac{s + \alpha}{\alpha s + 1}$ with $\alpha < 1$ is a differentiator $s^q$",
        f"alpha = 1/3: phase {ph:+.2f} deg at 1 rad/s (a lead)",
        "holds" if ph > 0 else "does not hold", "", "carlson", {"phase_deg": ph},
    )


def _sec2b_phase() -> LedgerRow:
    w = np.logspace(-3, 3, 601)
    dev = float(np.max(np.abs(np.degrees(np.angle(fractional_response(0.4, w))) - 36.0)))
    return LedgerRow(
        "Sec. II-B, phase", r"$s^q$ adds the constant phase $q\pi/2$",
        f"$s^{{0.4}}$ over $10^{{-3}}$ to $10^3$ rad/s: phase within {dev:.1e} deg of 36 deg",
        "holds" if dev < 1e-9 else "does not hold", "", "fractional", {"max_dev_deg": dev},
    )


def _sec2b_band() -> LedgerRow:
    q = 0.5
    band = valid_band(q)
    G = carlson_first_order(q)
    edge = _phase_deg(G, band.w_high)
    outside = _phase_deg(G, 10 * band.w_high)
    peak = _phase_deg(G, 1.0)
    return LedgerRow(
        "Sec. II-B, band", r"the first-order form adds its phase over $[\alpha, 1/\alpha]$",
        f"q = 1/2: peak {peak:.1f} deg at 1 rad/s, {edge:.1f} deg at the band edge "
        f"{band.w_high:g} rad/s, {outside:.1f} deg a decade beyond it; $90q$ = 45 deg is "
        "never held constant",
        "holds" if outside < edge / 2 else "does not hold",
        "", "carlson", {"peak_deg": peak, "edge_deg": edge, "outside_deg": outside},
    )


# --------------------------------------------------------------------------
# Section II-C: shifted shapers (chapter shaping)
# --------------------------------------------------------------------------

def _numeric_peak(sys) -> tuple[float, float]:
    """Numerical extremum of the phase of a first-order section (argmax of |phase|)."""
    sign = 1.0 if _phase_deg(sys, 1.0) >= 0 else -1.0
    res = minimize_scalar(lambda x: -sign * _phase_deg(sys, 10.0**x), bounds=(-4, 4),
                          method="bounded", options={"xatol": 1e-10})
    return 10.0 ** res.x, _phase_deg(sys, 10.0**res.x)


def _eq9() -> LedgerRow:
    q, a = 1 / 3, 0.5
    w = np.logspace(-2, 2, 41)
    ours = np.array([complex(offset_shaper(q, a)(1j * x)) for x in w])
    printed = np.array([complex(carlson_first_order(q)(1j * x)) + a for x in w])
    err = float(np.max(np.abs(ours / printed - 1)))
    return LedgerRow(
        "eq. 9", r"$K(s^q + a) = K\frac{(1 + a\alpha)s + (a + \alpha)}{\alpha s + 1}$",
        f"equals the first-order form of $s^q$ plus $a$, to {err:.1e} relative (q = 1/3, a = 0.5)",
        "holds" if err < 1e-12 else "does not hold", "", "shaping", {"rel_err": err},
    )


def _eq10() -> LedgerRow:
    q, a = 1 / 3, 0.5
    w_closed = offset_peak_frequency(q, a)
    w_num, _ = _numeric_peak(offset_shaper(q, a))
    err = abs(w_closed / w_num - 1)
    return LedgerRow(
        "eq. 10", r"the phase peak of eq. 9 is at "
        r"$\omega_r = \sqrt{\frac{\alpha+a}{\alpha(1+\alpha a)}}$",
        f"q = 1/3, a = 0.5: {w_closed:.6f} rad/s; numerical argmax {w_num:.6f} rad/s",
        "holds" if err < 1e-5 else "does not hold", "", "shaping",
        {"w_closed": w_closed, "w_numeric": w_num},
    )


def _eq11() -> LedgerRow:
    q, a = -0.8, 5.8
    w = np.logspace(-2, 3, 41)
    ours = np.array([complex(shifted_shaper(q, a)(1j * x)) for x in w])
    moved = np.array([complex(carlson_first_order(q)(1j * x + a)) for x in w])
    err = float(np.max(np.abs(ours / moved - 1)))
    return LedgerRow(
        "eq. 11", r"$K(s+a)^q = K\frac{s + \alpha + a}{\alpha s + 1 + \alpha a}$",
        f"equals the first-order form of $s^q$ with $s \\to s + a$, to {err:.1e} relative "
        "(q = -0.8, a = 5.8)",
        "holds" if err < 1e-12 else "does not hold", "", "shaping", {"rel_err": err},
    )


def _eq12_13() -> list[LedgerRow]:
    q, a = -0.8, 5.8
    w_closed, ph_closed = shifted_peak_frequency(q, a), shifted_peak_phase_deg(q, a)
    w_num, ph_num = _numeric_peak(shifted_shaper(q, a))
    exact = float(np.degrees(np.angle(fractional_response(q, w_num, a=a)))[0])
    rows = [
        LedgerRow(
            "eq. 12", r"eq. 11 shifts the phase by "
            r"$\tan^{-1}\frac{1 - \alpha^2}{2\alpha\omega_r}$ at its peak",
            f"q = -0.8, a = 5.8: {ph_closed:.4f} deg; numerical peak {ph_num:.4f} deg",
            "holds" if abs(ph_closed - ph_num) < 1e-6 else "does not hold", "", "shaping",
            {"phase_closed_deg": ph_closed, "phase_numeric_deg": ph_num},
        ),
        LedgerRow(
            "eq. 13", r"the peak of eq. 11 is at "
            r"$\omega_r = \sqrt{\frac{(\alpha+a)(1+\alpha a)}{\alpha}}$",
            f"{w_closed:.5f} rad/s; numerical argmax {w_num:.5f} rad/s. The exact (s+a)^q has "
            f"no peak: its phase there is {exact:.1f} deg and keeps falling",
            "holds" if abs(w_closed / w_num - 1) < 1e-5 else "does not hold",
            "", "shaping", {"w_closed": w_closed, "w_numeric": w_num, "exact_deg": exact},
        ),
    ]
    return rows


# --------------------------------------------------------------------------
# Section II-D: Routh (chapter routh)
# --------------------------------------------------------------------------

def _dc_loop(alpha: float) -> ct.TransferFunction:
    return shaped_loop(dc_motor(), cases.dc_motor_controller(), alpha)


def _eq14() -> LedgerRow:
    L = _dc_loop(20.0)
    km = marginal_gain(L).K_m
    gm = ct.stability_margins(L)[0]
    sr = stability_ratio(L, km / 4)
    ok = math.isclose(km, gm, rel_tol=1e-6) and math.isclose(sr, 4.0, rel_tol=1e-12)
    return LedgerRow(
        "eq. 14", r"$SR = K_m/K$, with $K_m$ from the $s^1$ row of the Routh array",
        f"DC-motor loop of eq. 16 with alpha = 20: K_m = {km:.4f} from Routh, gain margin "
        f"{gm:.4f} from python-control; SR at K = K_m/4 is {sr:g}",
        "holds" if ok else "does not hold", "", "routh", {"K_m": km, "gain_margin": gm},
    )


def _s_row(L, K, power) -> list:
    """Row ``s^power`` of Routh's array for :math:`D + K N`, ``L = N/D``."""
    num, den = np.asarray(L.num[0][0], dtype=float), np.asarray(L.den[0][0], dtype=float)
    arr = routh_array(np.polyadd(den, K * num))
    return [float(x) for x in arr.rows[len(arr.rows) - 1 - power]]


@functools.lru_cache(maxsize=1)
def _case_loops() -> tuple:
    """The loops on which Sec. II-D and eq. 15 are tested: (label, L, K, delay).

    The DC-motor loop of eq. 16 at alpha = 20 (the Routh chapter's example, at SR = 4),
    the DC-motor design of eq. 21 (first-order factors, rational) at the gain that keeps
    the PI loop's crossover, and the dead-time loop of eq. 22-23 at its gain, with the
    exact delay. The paper's own alpha = 0.5 loop has no finite K_m, so no crossover pair.
    """
    L20 = _dc_loop(20.0)
    casc = cases.dc_motor_case("cascade_first_order")
    plant = foptd()
    return (
        ("eq. 16, alpha = 20, K = K_m/4", L20, marginal_gain(L20).K_m / 4, None),
        (f"eq. 21 (first order), K = {casc.gain:.0f}",
         cases.dc_motor_loop("cascade_first_order").rational, casc.gain, None),
        ("eq. 22-23, exact delay, K = 1", cases.foptd_controller() * plant.rational, 1.0,
         plant.delay),
    )


@functools.lru_cache(maxsize=1)
def _case_estimates() -> tuple:
    """:func:`marginal_gain` and :func:`gain_crossover_estimate` of each of :func:`_case_loops`."""
    return tuple((marginal_gain(L, delay=delay), gain_crossover_estimate(L, K, delay=delay))
                 for _, L, K, delay in _case_loops())


def _sec2d_rows() -> LedgerRow:
    r"""Sec. II-D, part by part: K_m from the s^1 row, the phase margin from the s^2 row,
    the gain margin from eq. 15 (:math:`K_m/K = (\omega_{pc}/\omega_{gc})^2`)."""
    s1_rel, pm, gm = [], [], []
    for (label, L, K, delay), (m, est) in zip(_case_loops(), _case_estimates(), strict=True):
        gm.append((label, (m.w_pc / est.w_gc) ** 2, m.K_m / K))
        if delay is not None:
            continue  # Routh's array needs a polynomial: the rows are read on rational loops
        s1_rel.append(abs(_s_row(L, m.K_m, 1)[0]) / abs(_s_row(L, m.K_m / 2, 1)[0]))
        A, B = _s_row(L, K, 2)[:2]
        w2 = math.sqrt(B / A)  # the only frequency the s^2 row A s^2 + B gives at gain K
        pm.append((label, 180.0 + _phase_deg(L, w2), 180.0 + _phase_deg(L, est.w_gc), w2))
    parts = {
        "K_m from the s^1 row": max(s1_rel) < 1e-9,
        "phase margin from the s^2 row": max(abs(a - b) for _, a, b, _ in pm) < 1.0,
        "gain margin from eq. 15": max(abs(a / b - 1) for _, a, b in gm) < 0.01,
    }
    pm_text = "; ".join(f"{lab}: {a:.1f} deg at {w:.3f} rad/s, true {b:.1f} deg"
                        for lab, a, b, w in pm)
    gm_text = "; ".join(f"{lab}: {a:.3g} against {b:.3g}" for lab, a, b in gm)
    return LedgerRow(
        "Sec. II-D", r"$K_m$ from the $s^1$ row; the phase margin from the $s^2$ row; the gain "
        "margin from eq. 15",
        f"the $s^1$ row vanishes at $K_m$ (to {max(s1_rel):.0e} relative) on both rational loops "
        f"({'holds' if parts['K_m from the s^1 row'] else 'does not hold'}). The $s^2$ row "
        f"$A s^2 + B$ at the loop's gain, read at $\\sqrt{{B/A}}$, gives the phase margin "
        f"{pm_text} ({'holds' if parts['phase margin from the s^2 row'] else 'does not hold'}; "
        "at $K_m$ the row gives $\\omega_{pc}$, where the margin is 0). Eq. 15 as a gain margin, "
        f"$(\\omega_{{pc}}/\\omega_{{gc}})^2$: {gm_text} "
        f"({'holds' if parts['gain margin from eq. 15'] else 'does not hold'})",
        "holds" if all(parts.values()) else "does not hold",
        "" if all(parts.values()) else
        "only " + ", ".join(k for k, ok in parts.items() if ok) + " holds; the $s^2$ row at "
        r"$K_m$ gives the phase-crossover frequency $\omega_{pc}$, the phase margin needs the "
        r"frequency response at $\omega_{gc}$, and the gain margin is $SR = K_m/K$ itself "
        "(eq. 14)", "routh",
        {"s1_rel_max": max(s1_rel), **{f"pm_s2_{i}": a for i, (_, a, _, _) in enumerate(pm)},
         **{f"pm_true_{i}": b for i, (_, _, b, _) in enumerate(pm)},
         **{f"gm_eq15_{i}": a for i, (_, a, _) in enumerate(gm)},
         **{f"gm_true_{i}": b for i, (_, _, b) in enumerate(gm)},
         **{f"part_{i}": float(ok) for i, ok in enumerate(parts.values())}},
    )


def _eq15() -> LedgerRow:
    errs, texts, slopes = [], [], []
    for (label, *_), (_, est) in zip(_case_loops(), _case_estimates(), strict=True):
        errs.append(est.w_gc_eq15 / est.w_gc - 1)
        slopes.append(est.slope_db_per_decade)
        texts.append(f"{label}: {est.w_gc_eq15:.3f} against the true {est.w_gc:.3f} rad/s "
                     f"({100 * errs[-1]:+.0f} %, mean slope {est.slope_db_per_decade:.1f} "
                     "dB/decade)")
    worst = max(abs(e) for e in errs)
    return LedgerRow(
        "eq. 15", r"$\omega_{gc} = \omega_{pc}\sqrt{K/K_m}$",
        "; ".join(texts),
        "holds" if worst < 0.01 else ("holds with a correction" if worst < 0.1
                                      else "does not hold"),
        "" if worst < 0.01 else
        r"$\omega_{gc} = \omega_{pc}(K/K_m)^{1/n}$ with $n$ = -(mean slope)/20 between "
        r"$\omega_{gc}$ and $\omega_{pc}$; eq. 15 is the case $n = 2$ (-40 dB/decade)",
        "routh",
        {**{f"err_{i}": e for i, e in enumerate(errs)},
         **{f"slope_db_{i}": s for i, s in enumerate(slopes)}, "worst_err": worst},
    )


def _routh_table() -> LedgerRow:
    K, alpha = sp.symbols("K alpha")
    paper = paper_routh_rows(K, alpha)
    rows = {}
    for keep in (False, True):
        poly = characteristic_polynomial(dc_motor(), cases.dc_motor_controller(),
                                         include_inverse_alpha=keep, K=K, alpha=alpha)
        arr = routh_array(poly.all_coeffs())
        rows[keep] = [arr.rows[i] for i in range(2)]
    def same(computed):
        return all(sp.simplify(c - p) == 0 for r, n in zip(computed, (4, 3), strict=True)
                   for c, p in zip(list(r) + [0] * 3, paper[n], strict=False))
    without, with_inv = same(rows[False]), same(rows[True])
    return LedgerRow(
        "Routh table (Sec. III-A)", r"the $s^4$ and $s^3$ rows for the loop of eq. 16",
        f"entry by entry the printed rows {'equal' if without else 'differ from'} the loop "
        f"without eq. 16's 1/alpha and {'equal' if with_inv else 'differ from'} the loop with it",
        "holds with a correction" if without and not with_inv else
        ("holds" if with_inv else "does not hold"),
        "the table drops the 1/alpha factor that eq. 16 writes" if without and not with_inv
        else "", "routh", {"matches_without": float(without), "matches_with": float(with_inv)},
    )


# --------------------------------------------------------------------------
# Section III-A: DC motor (chapter dc_motor)
# --------------------------------------------------------------------------

def _eq17() -> LedgerRow:
    den = np.asarray(dc_motor().den[0][0], dtype=float)
    num = np.asarray(dc_motor().num[0][0], dtype=float)
    err = float(np.max(np.abs(np.r_[den / num[-1] * 0.01 - [0.005, 0.06, 0.1001]])))
    return LedgerRow(
        "eq. 17", r"$J, b, K, R, L$ give $\frac{0.01}{0.005 s^2 + 0.06 s + 0.1001}$",
        f"from the physical parameters the coefficients agree to {err:.1e}",
        "holds" if err < 1e-12 else "does not hold", "", "dc_motor", {"coef_err": err},
    )


def _meets_spec(modes, spec) -> bool:
    """Whether closed-loop modes have an oscillatory pair with the damping and frequency asked."""
    zeta, wn = spec
    complex_pair = np.abs(np.imag(modes.poles)) > 1e-9
    return bool(np.any(complex_pair & np.isclose(modes.zeta, zeta, atol=0.02)
                       & np.isclose(modes.wn, wn, rtol=0.02)))


def _eq18() -> LedgerRow:
    modes = closed_loop_modes(cases.dc_motor_controller() * dc_motor())
    complex_pair = bool(np.any(np.abs(np.imag(modes.poles)) > 1e-9))
    poles = ", ".join(f"{p.real:.3f}" for p in modes.poles)
    holds = _meets_spec(modes, _PAPER_GIVES["tuning_spec_dc_motor"])
    return LedgerRow(
        "eq. 18", r"$K_P = 1.64$, $K_I = 2.64$ give closed-loop damping 0.8 at 3 rad/s",
        f"closed-loop poles {poles}: "
        + ("a complex pair" if complex_pair else "all real, no oscillatory pair at all"),
        "holds" if holds else "does not hold", "", "dc_motor",
        {f"pole_{i}": float(p.real) for i, p in enumerate(modes.poles)},
    )


def _eq19_20() -> LedgerRow:
    alphas = np.logspace(-1, 2, 61)
    res = {keep: alpha_search(dc_motor(), cases.dc_motor_controller(), alphas,
                              include_inverse_alpha=keep) for keep in (False, True)}
    inf_at_half = all(math.isinf(marginal_gain(shaped_loop(
        dc_motor(), cases.dc_motor_controller(), 0.5, include_inverse_alpha=k)).K_m)
        for k in (False, True))
    first_finite = float(alphas[np.argmax(~res[True].unbounded)])
    n_inf = int(np.sum(res[True].unbounded))
    no_max = all(math.isnan(r.alpha_max) for r in res.values())
    return LedgerRow(
        "eq. 19-20", r"$\alpha = 0.5$ maximises $K_m$ under $A, B, C > 0$",
        f"K_m is infinite (the loop is stable for every K > 0) at alpha = 0.5 and at {n_inf} of "
        f"{alphas.size} grid points from 0.1 to 100, every one below alpha = {first_finite:.2f}, "
        "with and without 1/alpha; there is no maximum to pick",
        "does not hold" if inf_at_half and no_max else "holds", "", "dc_motor",
        {"first_finite_alpha": first_finite, "n_unbounded": n_inf},
    )


def _eq20_order() -> LedgerRow:
    q = q_from_alpha(0.5)
    return LedgerRow(
        "eq. 20", r"$\frac{s + 0.5}{0.5 s + 1}$ is $s^{0.33}$",
        f"q = {Fraction(q).limit_denominator(1000)} by eq. 8",
        "holds" if abs(q - 1 / 3) < 1e-12 else "does not hold", "", "dc_motor", {"q": q},
    )


def _flattening(slope_shaped: float, slope_base: float) -> tuple[str, str]:
    """Verdict and correction for "the shaper makes the loop's phase flat at crossover".

    Both slopes are taken at the same frequency, the shaped loop's crossover, so that
    their difference is the shaper's own. Flat means a slope below
    FLAT_SLOPE_DEG_PER_DECADE in magnitude (the rule the ledger chapter states):

    * the shaped loop is not flat: does not hold;
    * it is flat and the loop without the shaper is not: holds, the shaper made it flat;
    * both are flat and the shaper flattens further: holds with a correction (it was
      flat already);
    * both are flat and the shaper does not flatten: does not hold, the shaper is not
      what makes the phase flat.
    """
    flat_shaped = abs(slope_shaped) < FLAT_SLOPE_DEG_PER_DECADE
    flat_base = abs(slope_base) < FLAT_SLOPE_DEG_PER_DECADE
    if not flat_shaped:
        return "does not hold", ""
    if not flat_base:
        return "holds", ""
    if abs(slope_shaped) < abs(slope_base):
        return ("holds with a correction",
                f"the loop is flat without the shaper ({slope_base:+.2g} deg/decade); the "
                f"shaper flattens it further ({slope_shaped:+.2g})")
    return ("does not hold",
            f"the loop is flat without the shaper ({slope_base:+.2g} deg/decade), and the "
            f"shaper makes it less flat ({slope_shaped:+.2g})")


def _eq21_fig1() -> LedgerRow:
    """Decided at the printed gain K = 1 and at the gain that keeps the PI loop's crossover
    (the paper gives none): the claim holds if it holds at either."""
    pi_loop = cases.dc_motor_loop("pi")
    pi_case, cascade = cases.dc_motor_case("pi"), cases.dc_motor_case("cascade_exact")
    printed = cases.dc_motor_case("cascade_exact", crossover=None)
    pi_at_printed = float(phase_slope_deg_per_decade(pi_loop, printed.wgc)[0])
    at_nominal = _flattening(cascade.slope_deg_per_decade, pi_case.slope_deg_per_decade)
    at_printed = _flattening(printed.slope_deg_per_decade, pi_at_printed)
    verdict, correction = min((at_nominal, at_printed), key=lambda v: VERDICTS.index(v[0]))
    return LedgerRow(
        "eq. 21, Fig. 1", r"with the cascade $s^{0.33}(s+5.8)^{-0.8}(s+58)^{-0.99}$ the "
        "loop's phase is flat around crossover",
        f"as printed (K = 1) the crossover moves to {printed.wgc:.2e} rad/s, where the phase "
        f"is flat with the cascade ({printed.slope_deg_per_decade:+.1e} deg/decade) and "
        f"without it ({pi_at_printed:+.1e}). At K = {cascade.gain:.1f}, which keeps the PI "
        f"loop's crossover {pi_case.wgc:.3f} rad/s, the cascade's slope is "
        f"{cascade.slope_deg_per_decade:+.2f} deg/decade, the PI loop alone "
        f"{pi_case.slope_deg_per_decade:+.2f}: the cascade makes the phase less flat",
        verdict, correction, "dc_motor",
        {"wgc_printed": printed.wgc, "slope_cascade": cascade.slope_deg_per_decade,
         "slope_pi": pi_case.slope_deg_per_decade, "gain": cascade.gain,
         "slope_cascade_printed": printed.slope_deg_per_decade,
         "slope_pi_at_printed_wgc": pi_at_printed, "wgc_pi": pi_case.wgc},
    )


def _fig2() -> LedgerRow:
    names = ("pi", "gph1", "cascade_exact", "cascade_first_order")
    spreads = {n: cases.dc_motor_case(n).spread_wide for n in names}
    top = max(float(np.max(s.overshoot_pct)) for s in spreads.values())
    casc = spreads["cascade_exact"].spread_pct
    # no gains given and no overshoot at the gains this book can infer: nothing to compare
    unknown = _PAPER_GIVES["fig2_gains"] is None and top < ISO_SPREAD_PCT
    return LedgerRow(
        "Fig. 2", "iso-damped step responses as the loop gain varies",
        f"with the crossover kept at the PI loop's, the largest overshoot of the four loops "
        f"over 0.5x-2x gain is {top:.2f} %: all are overdamped",
        "cannot be checked" if unknown else
        ("holds" if casc < ISO_SPREAD_PCT else "does not hold"),
        "the gains of Fig. 2 are not given; at the gains this book can infer, there is no "
        "overshoot to keep constant" if unknown else "", "dc_motor",
        {"max_overshoot_pct": top, "spread_cascade": casc},
    )


# --------------------------------------------------------------------------
# Section III-B: dead-time plant (chapter dead_time)
# --------------------------------------------------------------------------

def _eq22_23() -> list[LedgerRow]:
    plant = foptd()
    num, den = plant.rational.num[0][0], plant.rational.den[0][0]
    ok = np.allclose(num, [5.0]) and np.allclose(den, [1.5, 1.0]) and plant.delay == 1.0
    C = cases.foptd_controller()
    L = C * plant.rational
    hf = abs(complex(L(1e9j)))
    exact = marginal_gain(L, delay=plant.delay)
    pade1 = marginal_gain(L, delay=plant.delay, pade_order=1)
    spec = _PAPER_GIVES["tuning_spec_foptd"]
    if spec is None:
        tuned, missing = "cannot be checked", (
            "He et al.'s LQR tuning needs the closed-loop damping and frequency (or the LQR "
            "weights) asked of this plant; the paper gives them for the DC motor only, and "
            "the method's reference is not in the supplied text")
    else:  # the dominant modes of a high-order Pade model of the delay loop
        pn, pd = ct.pade(plant.delay, 10)
        tuned = "holds" if _meets_spec(closed_loop_modes(L * ct.tf(pn, pd)), spec) \
            else "does not hold"
        missing = ""
    return [
        LedgerRow("eq. 22", r"$G = \frac{5 e^{-s}}{1.5 s + 1}$",
                  "plant with an exact 1 s dead time", "holds" if ok else "does not hold", "",
                  "dead_time", {}),
        LedgerRow(
            "eq. 23", r"PID $0.364 + 0.22/s + 0.149 s$ (tuned by He et al.)",
            f"the gains are used as printed. With the ideal derivative the loop is biproper "
            f"(its gain tends to {hf:.3f}), so with the exact delay it is of neutral type: "
            f"marginal gain {exact.K_m:.4f} ({exact.limit} at {exact.w_pc:.4f} rad/s, below "
            f"the neutral limit {1 / hf:.4f}); a first-order Pade and Routh give "
            f"{pade1.K_m:.4f}" + (" (a root through infinity at the neutral limit, missing "
                                  "the crossing)" if pade1.limit == "infinity" else ""),
            tuned, missing, "dead_time",
            {"hf_gain": hf, "gm_exact": exact.K_m, "w_pc_exact": exact.w_pc,
             "km_pade1": pade1.K_m},
        ),
    ]


def _eq24_fig3() -> LedgerRow:
    base, shaped = cases.foptd_case("pid"), cases.foptd_case("exact")
    # the two loops cross over at different frequencies: compare them at the shaped one's
    base_there = float(phase_slope_deg_per_decade(cases.foptd_loop("pid"), shaped.wgc)[0])
    verdict, correction = _flattening(shaped.slope_deg_per_decade, base_there)
    return LedgerRow(
        "eq. 24, Fig. 3", r"with $G_{ph} = \frac{1}{s^{0.66} + 1}$ the loop's phase is flat "
        r"around $\omega_{gc}$",
        f"phase slope at crossover {shaped.slope_deg_per_decade:+.1f} deg/decade with the exact "
        f"shaper (crossover {shaped.wgc:.3f} rad/s), {base.slope_deg_per_decade:+.1f} without it "
        f"(crossover {base.wgc:.3f} rad/s). At {shaped.wgc:.3f} rad/s the loop without the "
        f"shaper falls at {base_there:+.1f}: the shaper adds "
        f"{shaped.slope_deg_per_decade - base_there:+.1f} deg/decade there",
        verdict, correction, "dead_time",
        {"slope_shaped": shaped.slope_deg_per_decade, "slope_pid": base.slope_deg_per_decade,
         "slope_pid_at_shaped_wgc": base_there, "wgc_shaped": shaped.wgc},
    )


def _fig4() -> LedgerRow:
    base, shaped = cases.foptd_case("pid"), cases.foptd_case("carlson3")
    s_sh, s_base = shaped.spread_paper.spread_pct, base.spread_paper.spread_pct
    order = carlson_order(Fraction(2, 3), 3)  # eq. 24's 0.66 read as 2/3, three steps
    iso = s_sh < ISO_SPREAD_PCT
    return LedgerRow(
        "Fig. 4", "constant overshoot for 20 % gain variation with the higher-order shaper",
        f"over 0.8x-1.2x the overshoot spread is {s_sh:.1f} percentage points with the "
        f"order-{order} Carlson shaper and {s_base:.1f} without it",
        "holds" if iso else "does not hold",
        "" if iso else "the shaper narrows the spread but does not make it constant",
        "dead_time", {"spread_shaped": s_sh, "spread_pid": s_base, "order": order},
    )


def _references() -> LedgerRow:
    cited, listed = _PAPER_GIVES["references_cited"], _PAPER_GIVES["references_listed"]
    return LedgerRow(
        "references [1]-[12]", "the sources of the tunings, parameters and methods",
        f"the text cites [1] to [{cited}]; the supplied text lists {listed} of them",
        "cannot be checked" if listed < cited else "holds",
        "the entries in this book's bibliography were identified from the context of each "
        "citation" if listed < cited else "", "bibliography",
        {"cited": cited, "listed": listed},
    )


# every check, in the order of the paper; a check returns one row or a list of rows
_CHECKS = (_eq1_2, _eq3, _eq4_5, _eq6_8, _eq7, _sec2b_phase, _sec2b_band, _eq9, _eq10, _eq11,
           _eq12_13, _eq14, _sec2d_rows, _eq15, _routh_table, _eq17, _eq18, _eq19_20, _eq20_order,
           _eq21_fig1, _fig2, _eq22_23, _eq24_fig3, _fig4, _references)
