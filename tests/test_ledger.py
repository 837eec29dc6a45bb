"""The reproduction ledger (fotools.ledger): every verdict is decided by numbers.

These tests pin the outcome of the reproduction: which claims of the paper
hold and which fail, with the figures behind each verdict checked against
independent references (closed forms, or a second method named in each case).
"""

import math

import numpy as np
import pytest

import fotools as fo
from fotools import ledger as lg


@pytest.fixture(scope="module")
def rows():
    return {r.item: r for r in lg.ledger()}


EXPECTED = {
    "eq. 1-2": "holds",
    "eq. 3": "does not hold",
    "eq. 4-5": "holds with a correction",
    "eq. 6, 8": "holds",
    "eq. 7": "holds",
    "Sec. II-B, phase": "holds",
    "Sec. II-B, band": "holds",
    "eq. 9": "holds",
    "eq. 10": "holds",
    "eq. 11": "holds",
    "eq. 12": "holds",
    "eq. 13": "holds",
    "eq. 14": "holds",
    "Sec. II-D": "holds with a correction",
    "eq. 15": "holds with a correction",
    "Routh table (Sec. III-A)": "holds with a correction",
    "eq. 17": "holds",
    "eq. 18": "does not hold",
    "eq. 19-20": "does not hold",
    "eq. 20": "holds",
    "eq. 21, Fig. 1": "holds with a correction",
    "Fig. 2": "cannot be checked",
    "eq. 22": "holds",
    "eq. 23": "holds with a correction",
    "eq. 24, Fig. 3": "does not hold",
    "Fig. 4": "does not hold",
    "references [1]-[12]": "cannot be checked",
}


@pytest.mark.parametrize("item, verdict", sorted(EXPECTED.items()))
def test_verdicts(rows, item, verdict):
    assert rows[item].verdict == verdict, rows[item].computed


def test_items_are_unique_and_all_pinned():
    items = [r.item for r in lg.ledger()]
    assert len(items) == len(set(items))
    assert set(items) == set(EXPECTED)


def test_every_row_is_well_formed(rows):
    for r in lg.ledger():
        assert r.verdict in lg.VERDICTS
        assert r.paper and r.computed and r.chapter
        if r.verdict in ("holds with a correction", "cannot be checked"):
            assert r.correction, f"{r.item}: a {r.verdict!r} row must say which/why"


def test_eq3_numbers_against_closed_form(rows):
    # reference: the exact phase of s^(1/10) is 9 deg; the printed recurrence converges to
    # sqrt(s) (45 deg), so after 4 steps it must sit between the two, far from 9
    v = rows["eq. 3"].values
    assert v["correct_deg"] == pytest.approx(9.0, abs=1e-4)
    assert 20 < v["printed_deg"] < 45  # on its way to 45 deg, far from 9


def test_eq4_5_phase_is_2_atan_q(rows):
    # closed form: arg (j + alpha)/(alpha j + 1) = -2 atan(q) for alpha = (1-q)/(1+q), q = -1/2
    assert rows["eq. 4-5"].values["phase_deg"] == pytest.approx(-math.degrees(2 * math.atan(0.5)))


def test_eq14_marginal_gain_against_root_locus(rows):
    # independent: sweep K and find where a closed-loop root crosses into the RHP
    L = lg._dc_loop(20.0)
    num, den = np.asarray(L.num[0][0]), np.asarray(L.den[0][0])
    Ks = np.linspace(400, 460, 6001)
    unstable = [np.max(np.roots(np.polyadd(den, K * num)).real) > 0 for K in Ks]
    K_cross = Ks[int(np.argmax(unstable))]
    assert rows["eq. 14"].values["K_m"] == pytest.approx(K_cross, abs=0.02)


def test_eq18_poles_against_numpy(rows):
    # independent: roots of s(0.005 s^2 + 0.06 s + 0.1001) + 0.01 (1.64 s + 2.64)
    char = np.polyadd(np.polymul([1, 0], [0.005, 0.06, 0.1001]), np.polymul([0.01], [1.64, 2.64]))
    poles = np.sort(np.roots(char).real)
    got = np.sort([v for k, v in rows["eq. 18"].values.items() if k.startswith("pole_")])
    np.testing.assert_allclose(got, poles, rtol=1e-9)
    assert np.all(np.abs(np.roots(char).imag) < 1e-9)


def test_fig4_spread_matches_the_case_module(rows):
    v = rows["Fig. 4"].values
    case = fo.cases.foptd_case("carlson3")
    assert v["spread_shaped"] == pytest.approx(case.spread_paper.spread_pct)
    assert v["spread_shaped"] > lg.ISO_SPREAD_PCT
    assert v["order"] == 42  # Carlson n = 3 for 2/3: ((3+1)^3 - 1)/3 * 2


def test_markdown_table(rows):
    md = lg.ledger_markdown(lg.ledger())
    lines = md.splitlines()
    assert len(lines) == len(lg.ledger()) + 2
    assert all(line.count(" | ") >= 4 for line in lines[2:])


def test_bad_rows_are_refused():
    with pytest.raises(ValueError, match="verdict must be one of"):
        lg.LedgerRow("x", "y", "z", "sort of", "", "index")
    with pytest.raises(TypeError, match="LedgerRow"):
        lg.ledger_markdown(["not a row"])


@pytest.mark.parametrize("shaped, base, verdict", [
    (-66.9, -66.8, "does not hold"),            # eq. 24: steep with and without the shaper
    (-3.0, -40.0, "holds"),                     # the shaper made a steep loop flat
    (-1.0, -4.0, "holds"),                      # both flat, the shaper flattened it further
    (-4.91, 0.49, "holds with a correction"),   # eq. 21: flat, but the bare loop was flatter
    (10.0, 0.0, "does not hold"),               # the rule's edge: 10 deg/decade is not flat
])
def test_the_flattening_rule_is_the_chapters(shaped, base, verdict):
    got, correction = lg._flattening(shaped, base)
    assert got == verdict
    assert bool(correction) == (verdict == "holds with a correction")
    assert lg.FLAT_SLOPE_DEG_PER_DECADE == 10.0


def test_eq21_is_flat_only_at_the_unstated_gain(rows):
    v = rows["eq. 21, Fig. 1"].values
    assert abs(v["slope_cascade"]) < lg.FLAT_SLOPE_DEG_PER_DECADE
    assert abs(v["slope_pi"]) < abs(v["slope_cascade"])
    assert v["wgc_printed"] > 100 * 3.0 or v["wgc_printed"] < 3.0 / 100  # K = 1 is far off
    assert f"K = {v['gain']:.1f}" in rows["eq. 21, Fig. 1"].correction


def test_eq24_compares_both_loops_at_the_shaped_crossover(rows):
    """The bare loop's slope at the shaped loop's crossover, by a central difference of the
    exact phase in log10(w) (an independent route to the analytic d phase / d ln w)."""
    v = rows["eq. 24, Fig. 3"].values
    L, w, h = fo.cases.foptd_loop("pid"), v["wgc_shaped"], 1e-4
    fd = (L.phase_deg(w * 10**h)[0] - L.phase_deg(w * 10**-h)[0]) / (2 * h)
    assert math.isclose(v["slope_pid_at_shaped_wgc"], fd, rel_tol=1e-6)
    assert v["wgc_shaped"] < 0.7 * fo.cases.foptd_case("pid").wgc   # the shaper moved it down
    assert abs(v["slope_shaped"]) > abs(v["slope_pid_at_shaped_wgc"]) + 20  # and steepened it
