"""Tests for fotools.stability: marginal gain, stability ratio, eq. 15."""

import math

import control as ct
import numpy as np
import pytest
from scipy.optimize import brentq

import fotools as fo

s = ct.tf("s")
PLANT = ct.tf([0.01], [0.005, 0.06, 0.1001])  # eq. 17
PI = ct.tf([1.64, 2.64], [1, 0])  # eq. 18


def _stable(L, K):
    return bool(_stable_at(L, np.array([K]))[0])


def _stable_at(L, ks):
    """Are the roots of den + K num all in the left half-plane, for each K of ``ks``?
    (eigenvalues of the companion matrices, all gains in one call; numpy.roots' method)"""
    num, den = np.atleast_1d(L.num[0][0]), np.atleast_1d(L.den[0][0])
    n = max(num.size, den.size)
    num, den = np.pad(num, (n - num.size, 0)), np.pad(den, (n - den.size, 0))
    if np.any(den[0] + ks * num[0] == 0):  # the degree drops: one gain at a time
        return np.array([np.all(np.roots(np.trim_zeros(den + k * num, "f")).real < 0)
                         for k in ks])
    p = den[None, :] + ks[:, None] * num[None, :]
    comp = np.zeros((ks.size, n - 1, n - 1))
    comp[:, 0, :] = -p[:, 1:] / p[:, :1]
    comp[:, np.arange(1, n - 1), np.arange(n - 2)] = 1.0
    return np.all(np.linalg.eigvals(comp).real < 0, axis=1)


def _sweep_marginal(L, k_lo=1e-3, k_hi=1e5, n=4000):
    """Independent root-locus sweep: first stable -> unstable K on a grid, then bisection."""
    ks = np.geomspace(k_lo, k_hi, n)
    st = _stable_at(L, ks)
    for i in range(1, n):
        if st[i - 1] and not st[i]:
            a, b = ks[i - 1], ks[i]
            for _ in range(60):
                m = math.sqrt(a * b)
                a, b = (m, b) if _stable(L, m) else (a, m)
            return b
    return math.inf if st[-1] else 0.0


RATIONAL = {
    "three poles": 1 / (s * (s + 1) * (s + 2)),        # closed form K_m = 6, w = sqrt(2)
    "triple pole": 1 / (s + 1) ** 3,                    # closed form K_m = 8, w = sqrt(3)
    "dc motor PI": PI * PLANT,                          # stable for every K > 0
    "unstable open loop": (s + 1) / ((s - 1) * (s + 2) * (s + 3)),  # stable for K > 6 only
    "unstable, then lost": (s + 3) / ((s - 1) * (s + 2) * (s + 4) * (s + 5)),
    "biproper": (s - 1) / (s + 2),                     # root through infinity at K = 2
    "double integrator": 1 / s**2,                      # never asymptotically stable
    "lead shaper alpha=20": (ct.tf([1, 20], [20, 1]) * PI * PLANT),
    "nonminimum phase": (1 - s) / (s * (s + 2)),
    "four poles": 1 / ((s + 1) * (s + 2) * (s + 3) * (s + 4)),
    # triple integrator: unstable at small K; the first -180 deg crossing (rising) stabilises
    # at K = 0.83, the second (falling) destabilises
    "conditionally stable": 100 * (s + 1) ** 2 / (s**3 * (s + 10) ** 2),
    "three crossings": (s + 1) ** 2 / (s * (s + 0.1) ** 2 * (s + 10) ** 2),
}


@pytest.mark.parametrize("name", list(RATIONAL))
def test_rational_against_root_locus_sweep(name):
    L = RATIONAL[name]
    m = fo.marginal_gain(L)
    ref = _sweep_marginal(L)
    if math.isinf(ref) or ref == 0.0:
        assert m.K_m == ref
    else:
        assert m.K_m == pytest.approx(ref, rel=1e-6)  # sweep bisected to ~1e-15


@pytest.mark.parametrize("name", [n for n in RATIONAL if n not in
                                  ("dc motor PI", "double integrator")])
def test_rational_against_stability_margins(name):
    L = RATIONAL[name]
    m = fo.marginal_gain(L)
    gms, _, _, wpcs, _, _ = ct.stability_margins(L, returnall=True)
    if math.isinf(m.K_m):
        return
    # K_m is one of the gain crossings python-control lists, with its frequency
    i = int(np.argmin(np.abs(np.asarray(gms) - m.K_m)))
    assert gms[i] == pytest.approx(m.K_m, rel=1e-8)
    if math.isfinite(m.w_pc):
        assert wpcs[i] == pytest.approx(m.w_pc, rel=1e-6)


@pytest.mark.parametrize(("L", "K_m", "w_pc"), [
    (1 / (s * (s + 1) * (s + 2)), 6.0, math.sqrt(2)),
    (1 / (s + 1) ** 3, 8.0, math.sqrt(3)),
    (1 / ((s + 1) * (s + 2) * (s + 3)), 60.0, math.sqrt(11)),  # Routh: 6*11 > 6 + K
])
def test_closed_forms_and_s2_row_auxiliary(L, K_m, w_pc):
    m = fo.marginal_gain(L)
    assert m.K_m == pytest.approx(K_m, rel=1e-10)
    assert m.w_pc == pytest.approx(w_pc, rel=1e-10)
    # at K_m the s^1 row vanishes and A s^2 + B of the s^2 row has roots +- j w_pc
    num, den = np.atleast_1d(L.num[0][0]), np.atleast_1d(L.den[0][0])
    p = den + K_m * np.pad(num, (den.size - num.size, 0))
    arr = fo.routh_array([float(round(c, 12)) for c in p])
    A, B = arr.row(2)[:2]
    assert arr.auxiliary and arr.auxiliary[0][0] == 2
    assert math.sqrt(float(B / A)) == pytest.approx(w_pc, rel=1e-12)


def test_first_crossing_stabilising():
    L = RATIONAL["conditionally stable"]
    gms = ct.stability_margins(L, returnall=True)[0]
    m = fo.marginal_gain(L)
    assert m.K_m == pytest.approx(max(gms), rel=1e-9)  # not the first (stabilising) crossing
    assert not _stable(L, 0.9 * min(gms)) and _stable(L, 1.1 * min(gms))


def test_conditionally_stable_loop_upper_limit():
    L = RATIONAL["unstable, then lost"]
    m = fo.marginal_gain(L)
    assert not _stable(L, 0.5 * m.K_m / 100)  # unstable at small K
    assert _stable(L, 0.99 * m.K_m) and not _stable(L, 1.01 * m.K_m)


# -- dead time ----------------------------------------------------------------------------


def _first_order_delay_reference(T):
    # 1/(s+1) e^{-sT}: phase -atan(w) - w T = -pi, K_m = sqrt(1 + w^2)
    w = brentq(lambda x: math.atan(x) + x * T - math.pi, 1e-9, 1e3)
    return math.sqrt(1 + w * w), w


@pytest.mark.parametrize("T", [0.1, 1.0, 5.0])
def test_exact_delay_closed_forms(T):
    k, w = _first_order_delay_reference(T)
    m = fo.marginal_gain(1 / (s + 1), delay=T)
    assert m.K_m == pytest.approx(k, rel=1e-10)
    assert m.w_pc == pytest.approx(w, rel=1e-10)
    # integrator with dead time: phase -pi/2 - w T = -pi at w = pi/(2T), K_m = w
    m = fo.marginal_gain(1 / s, delay=T)
    assert m.K_m == pytest.approx(math.pi / (2 * T), rel=1e-10)


DELAYED = {
    "dc motor PI": (PI * PLANT, 0.1),
    "three poles": (1 / (s * (s + 1) * (s + 2)), 0.5),
    "unstable open loop": (1 / (s - 1), 0.1),          # unstable at K = 0+, stable on (1, ~15)
    "unstable 3rd order": ((s + 1) / ((s - 1) * (s + 2) * (s + 3)), 0.1),
    "double integrator + zero": ((s + 1) / s**2, 0.5),  # small-K stable iff T < 1
    "foptd PID": (ct.tf([0.149, 0.364, 0.22], [1, 0]) * ct.tf([5], [1.5, 1]) / (0.01 * s + 1),
                  1.0),
    "conditionally stable": (100 * (s + 1) ** 2 / (s**3 * (s + 10) ** 2), 0.02),
}


@pytest.mark.parametrize("name", list(DELAYED))
def test_exact_delay_matches_high_order_pade(name):
    L, T = DELAYED[name]
    exact = fo.marginal_gain(L, delay=T)
    pade = fo.marginal_gain(L, delay=T, pade_order=10)
    assert exact.K_m == pytest.approx(pade.K_m, rel=1e-7)
    assert exact.w_pc == pytest.approx(pade.w_pc, rel=1e-7)
    # the Pade loop is rational: its K_m agrees with an independent root-locus sweep
    pn, pd = ct.pade(T, 10)
    assert pade.K_m == pytest.approx(_sweep_marginal(L * ct.tf(pn, pd)), rel=1e-6)


@pytest.mark.parametrize("name", list(DELAYED))
def test_exact_delay_matches_stability_margins_on_exact_frd(name):
    L, T = DELAYED[name]
    m = fo.marginal_gain(L, delay=T)
    data = fo.fractional.exact_frd(L, omega=np.geomspace(1e-3, 1e3, 5001), delay=T)
    gms, _, _, wpcs, _, _ = ct.stability_margins(data, returnall=True)
    # K_m is one of the -180 deg crossings python-control finds on the exact response
    # (it refines the crossing between grid points: 5e-12 apart at worst on this grid)
    i = int(np.argmin(np.abs(np.asarray(gms) - m.K_m)))
    assert gms[i] == pytest.approx(m.K_m, rel=1e-9)
    assert wpcs[i] == pytest.approx(m.w_pc, rel=1e-9)


def test_unstable_at_small_gain_with_delay():
    L, T = DELAYED["unstable open loop"]
    m = fo.marginal_gain(L, delay=T)
    # real root through s = 0 at K = 1 (stabilising), then -180 deg falling at atan(w) = wT
    w = brentq(lambda x: math.atan(x) - x * T, 1.0, 100.0)
    assert m.K_m == pytest.approx(math.sqrt(1 + w * w), rel=1e-10)


def test_double_integrator_delay_small_gain_rule():
    assert fo.marginal_gain((s + 1) / s**2, delay=2.0).K_m == 0.0   # T > 1: never stable
    assert fo.marginal_gain((s + 1) / s**2, delay=0.5).K_m > 0       # T < 1: stable at 0+


def test_pade_converges_to_exact():
    L, T = PI * PLANT, 0.1
    exact = fo.marginal_gain(L, delay=T).K_m
    errs = [abs(fo.marginal_gain(L, delay=T, pade_order=n).K_m - exact) for n in (1, 2, 3, 4)]
    assert all(b < a for a, b in zip(errs, errs[1:], strict=False))


@pytest.mark.parametrize("L, limit, oscillates", [
    (1 / (s * (s + 1) * (s + 2)), "crossing", True),   # a pair through +-j sqrt(2) at K = 6
    ((s - 1) / (s + 2), "crossing", False),            # a real root through s = 0 at K = 2
    (-(s + 1) / (s + 2), "infinity", False),           # 1 + K L(inf) = 0 at K = 1
    (PI * PLANT, "none", False),                       # stable for every K > 0
    (1 / s**2, "none", False),                         # never stable
])
def test_which_limit_the_rational_marginal_gain_is(L, limit, oscillates):
    m = fo.marginal_gain(L)
    assert m.limit == limit
    assert math.isfinite(m.w_pc) == oscillates
    if limit == "infinity":   # the root leaves through infinity where D + K N drops degree
        assert m.K_m == pytest.approx(1.0, rel=1e-12)


# -- neutral loops: biproper L with an exact delay --------------------------------------------


def _rhp_zero_count(L, K, T, *, sigma=40.0, height=200.0, step=2e-3):
    """Zeros of D(s) + K N(s) exp(-sT) in the box 0 <= Re s <= sigma, |Im s| <= height.

    Argument principle on the box's boundary (counter-clockwise): an independent
    root count of the delay equation, not through the -180 deg crossings. For K below
    the neutral limit the right-half-plane zeros lie in a bounded region inside the box.
    """
    num, den = np.atleast_1d(L.num[0][0]), np.atleast_1d(L.den[0][0])

    def f(z):
        return np.polyval(den, z) + K * np.polyval(num, z) * np.exp(-z * T)

    y = np.arange(-height, height + step, step)
    x = np.arange(0.0, sigma + step, step)
    path = np.concatenate([x - 1j * height, sigma + 1j * y, x[::-1] + 1j * height,
                           1j * y[::-1]])
    turns = np.sum(np.diff(np.unwrap(np.angle(f(path))))) / (2 * np.pi)
    return int(round(turns))


NEUTRAL = {
    # the paper's eq. 22-23: ideal-derivative PID, |L(j inf)| = 0.149 * 5 / 1.5
    "paper's dead-time loop": (fo.pid(0.364, 0.22, 0.149) * ct.tf([5.0], [1.5, 1.0]),
                               "crossing"),
    "lag, |L| rises to 1": ((s + 1) / (s + 2), "neutral"),       # K_m = 1/|L(j inf)| = 1
    "lead, |L| falls to 1": ((s + 2) / (s + 1), "crossing"),     # a crossing below 1
}


@pytest.mark.parametrize("name", list(NEUTRAL))
def test_neutral_loop_against_the_argument_principle(name):
    L, limit = NEUTRAL[name]
    m = fo.marginal_gain(L, delay=1.0)
    g_inf = abs(L.num[0][0][0] / L.den[0][0][0])
    assert m.limit == limit
    assert m.K_m <= 1 / g_inf * (1 + 1e-12)   # never above the neutral limit
    if limit == "neutral":
        assert m.K_m == pytest.approx(1 / g_inf, rel=1e-12) and math.isnan(m.w_pc)
    # stable just below K_m, unstable just above (two roots through +-j w_pc, or the chain)
    assert _rhp_zero_count(L, 0.97 * m.K_m, 1.0) == 0
    above = _rhp_zero_count(L, 1.03 * m.K_m, 1.0)
    assert above == 2 if limit == "crossing" else above > 10


def test_neutral_lead_loop_closed_form():
    # (s+2)/(s+1) e^{-s}: phase atan(w/2) - atan(w) - w = -pi, K = sqrt((w^2+1)/(w^2+4)) < 1
    w = brentq(lambda x: math.atan(x / 2) - math.atan(x) - x + math.pi, 1.0, 5.0)
    m = fo.marginal_gain((s + 2) / (s + 1), delay=1.0)
    assert m.w_pc == pytest.approx(w, rel=1e-10)
    assert m.K_m == pytest.approx(math.sqrt((w * w + 1) / (w * w + 4)), rel=1e-10)


@pytest.mark.parametrize("name", list(NEUTRAL))
def test_neutral_loop_pade_orders_converge(name):
    L, _ = NEUTRAL[name]
    exact = fo.marginal_gain(L, delay=1.0).K_m
    pade = [fo.marginal_gain(L, delay=1.0, pade_order=n) for n in range(1, 11)]
    err = np.array([abs(p.K_m / exact - 1) for p in pade])
    # odd orders: ct.pade(1, n)(inf) = -1, so L_pade(inf) = -L(inf) and a root passes
    # through infinity at exactly the neutral limit
    for n, p in enumerate(pade, start=1):
        if n % 2 and p.limit == "infinity":
            assert p.K_m == pytest.approx(1 / abs(complex(L(1e9j))), rel=1e-6)
    # the even orders approach K_m monotonically, and order 10 is close
    even = err[1::2]
    assert np.all(np.diff(even) < 0)
    assert even[-1] < (1e-6 if name == "paper's dead-time loop" else 1e-3)


def test_the_paper_dead_time_loop_directly():
    """The loop of the dead-time chapter: no need for exact_frd + ct.stability_margins."""
    L = NEUTRAL["paper's dead-time loop"][0]
    m = fo.marginal_gain(L, delay=1.0)
    data = fo.fractional.exact_frd(L, omega=np.logspace(-2, 2, 20001), delay=1.0)
    gm, _, _, wpc, _, _ = ct.stability_margins(data)
    assert m.K_m == pytest.approx(gm, rel=1e-6) and m.w_pc == pytest.approx(wpc, rel=1e-6)
    assert m.K_m < 1 / 0.4966666666666667   # below the neutral limit 2.013


# -- stability ratio and eq. 15 --------------------------------------------------------------


@pytest.mark.parametrize("K", [0.5, 2.0, 6.0])
def test_stability_ratio(K):
    L = 1 / (s * (s + 1) * (s + 2))
    assert fo.stability_ratio(L, K) == pytest.approx(6.0 / K, rel=1e-12)
    gm = ct.stability_margins(K * L)[0]
    assert fo.stability_ratio(L, K) == pytest.approx(gm, rel=1e-8)


@pytest.mark.parametrize("K", [2.0, 20.0, 60.0])
def test_eq15_exact_on_a_minus_40_db_slope(K):
    # poles at 0, 0.01, 100: |L| ~ 1/(100 w^2) between 0.01 and 100 rad/s, w_pc = 1
    L = 1 / (s * (s + 0.01) * (s + 100))
    e = fo.stability.gain_crossover_estimate(L, K)
    wgc = ct.stability_margins(K * L)[4]   # independent gain crossover
    assert e.w_gc == pytest.approx(wgc, rel=1e-6)
    assert e.slope_db_per_decade == pytest.approx(-40, abs=0.5)
    assert e.w_gc_eq15 == pytest.approx(e.w_gc, rel=0.02)


def test_eq15_fails_on_other_slopes():
    # 1/(s+1)^3 at K = 2: mean slope between w_gc and w_pc is shallower than -40 dB/dec,
    # so eq. 15 overestimates w_gc
    e = fo.stability.gain_crossover_estimate(1 / (s + 1) ** 3, 2.0)
    assert -40 < e.slope_db_per_decade < -20
    assert e.w_gc_eq15 > 1.1 * e.w_gc
    # general law: w_gc = w_pc (K/K_m)^(1/n) with n = -slope/20
    n = -e.slope_db_per_decade / 20
    assert e.w_pc * (2.0 / e.K_m) ** (1 / n) == pytest.approx(e.w_gc, rel=1e-9)
    # a resonance between the crossovers makes the slope steeper: eq. 15 underestimates
    e2 = fo.stability.gain_crossover_estimate(1 / ((s**2 + 0.2 * s + 1) * (s + 3)), 1.0)
    assert e2.slope_db_per_decade < -40 and e2.w_gc_eq15 < 0.9 * e2.w_gc


def test_eq15_with_exact_delay():
    e = fo.stability.gain_crossover_estimate(PI * PLANT, 5.0, delay=0.1)
    data = fo.fractional.exact_frd(5.0 * PI * PLANT, omega=np.geomspace(1e-2, 1e3, 20001),
                                   delay=0.1)
    assert e.w_gc == pytest.approx(ct.stability_margins(data)[4], rel=1e-4)


# -- bad input ----------------------------------------------------------------------------------


def test_bad_input():
    with pytest.raises(ValueError, match="proper"):
        fo.marginal_gain(ct.tf([1, 0, 0], [1, 1]))
    with pytest.raises(TypeError, match="L must be"):
        fo.marginal_gain("L")
    with pytest.raises(ValueError, match="pade_order needs a delay"):
        fo.marginal_gain(1 / (s + 1), pade_order=3)
    with pytest.raises(ValueError, match=r"pade_order must be an integer in \[1, 20\]"):
        fo.marginal_gain(1 / (s + 1), delay=1.0, pade_order=0)
    with pytest.raises(ValueError, match="delay must be >= 0"):
        fo.marginal_gain(1 / (s + 1), delay=-1.0)
    with pytest.raises(ValueError, match="at least one pole"):
        fo.marginal_gain(ct.tf([2.0], [1.0]))
    with pytest.raises(ValueError, match="K must be > 0"):
        fo.stability_ratio(1 / (s + 1), 0.0)
    with pytest.raises(ValueError, match="eq. 15 does not apply"):
        fo.stability.gain_crossover_estimate(1 / (s + 1), 1.0)
