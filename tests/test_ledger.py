"""The reproduction ledger (fotools.paper.ledger): every verdict is decided by numbers.

These tests pin the outcome of the reproduction: which claims of the paper
hold and which fail, with the figures behind each verdict checked against
independent references (closed forms, or a second method named in each case).
"""

import ast
import inspect
import math
import re

import control as ct
import numpy as np
import pytest

import fotools as fo
from fotools.paper import ledger as lg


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
    "Sec. II-D": "does not hold",
    "eq. 15": "does not hold",
    "Routh table (Sec. III-A)": "holds with a correction",
    "eq. 17": "holds",
    "eq. 18": "does not hold",
    "eq. 19-20": "does not hold",
    "eq. 20": "holds",
    "eq. 21, Fig. 1": "does not hold",
    "Fig. 2": "cannot be checked",
    "eq. 22": "holds",
    "eq. 23": "cannot be checked",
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
    case = fo.paper.cases.foptd_case("carlson3")
    assert v["spread_shaped"] == pytest.approx(case.spread_paper.spread_pct)
    assert v["spread_shaped"] > lg.ISO_SPREAD_PCT
    assert v["order"] == 42  # Carlson n = 3 for 2/3: ((3+1)^3 - 1)/3 * 2


def test_the_ledger_is_data_and_renders_no_markup(rows):
    # the rows are data: the chapter renders them; no cell holds a MyST role or bold markup
    # (math in $...$ is the cells' content)
    assert len(rows) == len(lg.ledger(approximations=False)) >= 25
    for r in rows.values():
        for cell in (r.item, r.paper, r.computed, r.correction, r.approximation):
            assert not re.search(r"\{\w+\}`", cell) and "**" not in cell, cell
    assert not hasattr(lg, "ledger_markdown")


def test_bad_rows_are_refused():
    with pytest.raises(ValueError, match="verdict must be one of"):
        lg.LedgerRow("x", "y", "z", "sort of", "", "index")


@pytest.mark.parametrize("shaped, base, verdict, corrected", [
    (-66.9, -42.7, "does not hold", False),          # eq. 24: steeper with the shaper
    (-3.0, -40.0, "holds", False),                   # the shaper made a steep loop flat
    (-1.0, -4.0, "holds with a correction", True),   # flat already, the shaper flattens more
    (-4.91, 0.49, "does not hold", True),            # eq. 21: flat already, shaper steepens it
    (10.0, 0.0, "does not hold", False),             # the rule's edge: 10 deg/decade is not flat
])
def test_the_flattening_rule_is_the_chapters(shaped, base, verdict, corrected):
    got, correction = lg._flattening(shaped, base)
    assert got == verdict
    assert bool(correction) == corrected
    assert lg.FLAT_SLOPE_DEG_PER_DECADE == 10.0


def _central_slope(L, w, h=1e-4):
    """Phase slope in deg/decade by a central difference in log10(w) (independent of the
    analytic d phase / d ln w the library uses)."""
    return (L.phase_deg(w * 10**h)[0] - L.phase_deg(w * 10**-h)[0]) / (2 * h)


def test_eq21_the_cascade_is_not_what_makes_the_phase_flat(rows):
    v = rows["eq. 21, Fig. 1"].values
    pi, casc = fo.paper.cases.dc_motor_loop("pi"), fo.paper.cases.dc_motor_loop("cascade_exact")
    # as printed (K = 1): the crossover is about 4e-5 rad/s, where both loops are flat
    assert 3e-5 < v["wgc_printed"] < 5e-5
    assert abs(casc.magnitude(v["wgc_printed"])[0] - 1) < 1e-9
    assert v["slope_pi_at_printed_wgc"] == pytest.approx(_central_slope(pi, v["wgc_printed"]),
                                                         rel=1e-4, abs=1e-9)
    assert v["slope_cascade_printed"] == pytest.approx(
        _central_slope(casc, v["wgc_printed"]), rel=1e-4, abs=1e-9)
    assert abs(v["slope_pi_at_printed_wgc"]) <= abs(v["slope_cascade_printed"])
    # at the PI loop's crossover (K = 352.6) the cascade makes the phase less flat
    assert v["slope_cascade"] == pytest.approx(_central_slope(casc, v["wgc_pi"]), rel=1e-5)
    assert v["slope_pi"] == pytest.approx(_central_slope(pi, v["wgc_pi"]), rel=1e-5)
    assert abs(v["slope_pi"]) < abs(v["slope_cascade"]) < lg.FLAT_SLOPE_DEG_PER_DECADE
    assert "less flat" in rows["eq. 21, Fig. 1"].correction


def test_sec2d_parts_against_python_control(rows):
    """The s^2-row reading of the phase margin and eq. 15's gain margin, against the margins
    python-control computes (rational loops; the exact-delay loop through exact_frd)."""
    v = rows["Sec. II-D"].values
    loops = lg._case_loops()
    for i, (_, L, K, delay) in enumerate(loops):
        if delay is None:
            gm, pm, _, wpc, wgc, _ = ct.stability_margins(K * L)
            assert v[f"pm_true_{i}"] == pytest.approx(pm, abs=1e-6)
        else:
            # python-control refines the crossings between grid points: on this grid
            # they agree with the ledger's to 3e-14 (the assertions allow 1e-5 and 1e-4)
            data = fo.fractional.exact_frd(K * L, omega=np.logspace(-2, 2, 10001), delay=delay)
            gm, _, _, wpc, wgc, _ = ct.stability_margins(data)
        assert v[f"gm_true_{i}"] == pytest.approx(gm, rel=1e-5)
        assert v[f"gm_eq15_{i}"] == pytest.approx((wpc / wgc) ** 2, rel=1e-4)
    # part by part: the s^1 row holds, the s^2 row's phase margin and eq. 15's do not
    assert (v["part_0"], v["part_1"], v["part_2"]) == (1.0, 0.0, 0.0)
    assert abs(v["pm_s2_1"] - v["pm_true_1"]) > 1.0
    assert abs(v["gm_eq15_2"] / v["gm_true_2"] - 1) > 0.01


def test_eq15_is_tested_on_both_case_studies(rows):
    v = rows["eq. 15"].values
    labels = [lab for lab, *_ in lg._case_loops()]
    assert any("eq. 21" in lab for lab in labels) and any("exact delay" in lab for lab in labels)
    for i, (_, L, K, delay) in enumerate(lg._case_loops()):
        m = fo.marginal_gain(L, delay=delay)
        w = np.logspace(-3, 3, 60001)
        mag = np.abs(K * fo.fractional.exact_frd(L, omega=w, delay=0.0 if delay is None else delay)
                     .complex.ravel())
        wgc = w[np.argmax(mag < 1)]   # independent: first 0 dB crossing on a fine grid
        eq15 = m.w_pc * math.sqrt(K / m.K_m)
        assert v[f"err_{i}"] == pytest.approx(eq15 / wgc - 1, abs=2e-3)
    assert v["worst_err"] > 0.1   # the dead-time and the eq. 21 loops are far from -40 dB/dec


def test_eq23_verdict_follows_what_the_paper_gives(rows, monkeypatch):
    r = rows["eq. 23"]
    assert r.verdict == "cannot be checked" and "damping and frequency" in r.correction
    assert r.values["gm_exact"] < 1 / r.values["hf_gain"]        # a crossing, not the limit
    assert r.values["km_pade1"] == pytest.approx(1 / r.values["hf_gain"], rel=1e-9)
    # given a specification, the same check decides it from the closed-loop modes
    monkeypatch.setattr(lg, "_PAPER_GIVES", {**lg._PAPER_GIVES, "tuning_spec_foptd": (0.8, 3.0)})
    assert lg._eq22_23()[1].verdict in ("holds", "does not hold")


def _literal_verdict(node, assigned):
    """Whether a verdict expression is a fixed string, whatever the numbers."""
    if isinstance(node, ast.Constant):
        return True
    if isinstance(node, ast.IfExp):
        if isinstance(node.test, ast.Constant):
            return True
        leaves = [node.body, node.orelse]
        return all(_literal_verdict(x, assigned) for x in leaves) and len(
            {ast.unparse(x) for x in leaves}) == 1
    if isinstance(node, ast.Name) and node.id in assigned:
        values = assigned[node.id]
        return all(_literal_verdict(x, {}) for x in values) and len(
            {ast.unparse(x) for x in values}) == 1
    return False


def test_no_verdict_is_a_literal_string():
    """Every LedgerRow(...) in fotools.paper.ledger decides its verdict by a condition."""
    tree = ast.parse(inspect.getsource(lg))
    n_rows = 0
    for fn in (f for f in tree.body if isinstance(f, ast.FunctionDef)):
        assigned = {}
        for node in ast.walk(fn):
            if isinstance(node, ast.Assign):
                for tgt in node.targets:
                    names = tgt.elts if isinstance(tgt, ast.Tuple) else [tgt]
                    vals = node.value.elts if isinstance(node.value, ast.Tuple) else None
                    for j, nm in enumerate(names):
                        if isinstance(nm, ast.Name):
                            assigned.setdefault(nm.id, []).append(
                                vals[j] if vals is not None else node.value)
        for node in ast.walk(fn):
            if isinstance(node, ast.Call) and getattr(node.func, "id", "") == "LedgerRow":
                n_rows += 1
                kw = {k.arg: k.value for k in node.keywords}
                verdict = node.args[3] if len(node.args) > 3 else kw["verdict"]
                assert not _literal_verdict(verdict, assigned), \
                    f"{fn.name}: verdict {ast.unparse(verdict)} is a literal"
    assert n_rows == len(EXPECTED)


def test_the_literal_check_can_fail():
    src = 'def f():\n    v = "holds"\n    return LedgerRow("a", "b", "c", v, "", "d")\n'
    fn = ast.parse(src).body[0]
    call = fn.body[1].value
    assert _literal_verdict(call.args[3], {"v": [fn.body[0].value]})
    assert _literal_verdict(ast.parse('"holds" if True else "x"').body[0].value, {})
    assert not _literal_verdict(ast.parse('"holds" if ok else "x"').body[0].value, {})


def test_eq24_compares_both_loops_at_the_shaped_crossover(rows):
    """The bare loop's slope at the shaped loop's crossover, by a central difference of the
    exact phase in log10(w) (an independent route to the analytic d phase / d ln w)."""
    v = rows["eq. 24, Fig. 3"].values
    L, w, h = fo.paper.cases.foptd_loop("pid"), v["wgc_shaped"], 1e-4
    fd = (L.phase_deg(w * 10**h)[0] - L.phase_deg(w * 10**-h)[0]) / (2 * h)
    assert math.isclose(v["slope_pid_at_shaped_wgc"], fd, rel_tol=1e-6)
    assert v["wgc_shaped"] < 0.7 * fo.paper.cases.foptd_case("pid").wgc   # the shaper moved it down
    assert abs(v["slope_shaped"]) > abs(v["slope_pid_at_shaped_wgc"]) + 20  # and steepened it


def test_shaper_rows_say_whether_the_approximation_matters(rows):
    # exactly the two claims judged through a realised fractional shaper carry a note
    from fotools.paper.robustness import CLAIMS

    noted = {item for item, r in rows.items() if r.approximation}
    assert noted == set(CLAIMS.values())
    for item in CLAIMS.values():
        assert "robust" in rows[item].approximation, rows[item]
    assert not any(r.approximation for r in lg.ledger(approximations=False))
    with pytest.raises(TypeError, match="approximations"):
        lg.ledger(approximations="yes")


def test_the_exact_loop_of_the_note_is_the_ledgers_own(rows):
    # two code paths to the same exact loop: fotools.paper.cases (the ledger's verdict) and
    # fotools.paper.robustness (its note) must measure the same slope at the same crossover
    from fotools.paper.robustness import verdict_robustness

    eq21, eq24 = verdict_robustness("eq21").exact, verdict_robustness("eq24").exact
    assert eq21.slope_deg_per_decade == pytest.approx(
        rows["eq. 21, Fig. 1"].values["slope_cascade"], rel=1e-6)
    assert eq24.slope_deg_per_decade == pytest.approx(
        rows["eq. 24, Fig. 3"].values["slope_shaped"], rel=1e-6)
    assert eq24.wgc == pytest.approx(rows["eq. 24, Fig. 3"].values["wgc_shaped"], rel=1e-9)
