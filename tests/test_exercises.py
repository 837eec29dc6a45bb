"""fotools.paper.exercises: worked solutions pass, typical mistakes get their specific hint.

The worked answers are computed by the registries with fotools; the tests
below also pin them against independent closed forms (sources in comments),
so a registry that computes the wrong "solution" fails here.
"""

from __future__ import annotations

import re
from fractions import Fraction
from pathlib import Path

import control as ct
import numpy as np
import pytest
import sympy as sp
from conftest import load_script
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import fotools as fo
from fotools.paper import exercises as E

ROOT = Path(__file__).resolve().parents[1]
BOOK = sorted((ROOT / "book").glob("*.md"))
LABELS = E.labels()
_student = load_script(ROOT / "tools" / "student.py")  # its solution-block parser
WRONG_VALUE_MISTAKES = [
    (lab, i) for lab in LABELS for i, m in enumerate(E.exercise(lab).mistakes) if m.wrong
]


# -- every worked solution passes ------------------------------------------------------


@pytest.mark.parametrize("label", LABELS)
def test_worked_solution_passes(label):
    ex = E.exercise(label)
    res = E.check(label, ex.solution())
    assert res.passed, res.message
    assert res and isinstance(res.message, str) and res.message


@pytest.mark.parametrize(("label", "i"), WRONG_VALUE_MISTAKES)
def test_each_typical_mistake_gets_its_hint(label, i):
    m = E.exercise(label).mistakes[i]
    res = E.check(label, m.wrong())
    assert not res.passed
    assert m.hint in res.message, res.message


# -- the worked answers agree with independent closed forms ---------------------------

def _alpha(q):
    return (1 - q) / (1 + q)


def test_reference_values_match_closed_forms():
    # s^q: 20 q dB/decade, q*90 degrees (Section II-B); q = -0.66
    assert np.allclose(E.exercise("ex-fractional-1").solution(), [20 * -0.66, 90 * -0.66])
    # Bode's ideal loop: 180 - 90 gamma = 60 -> gamma = 4/3
    assert E.exercise("ex-fractional-2").solution()[0] == pytest.approx(4 / 3, rel=1e-9)
    # lead (s + 1/3)/(s/3 + 1): phase peak at sqrt(1/3 * 3) = 1 rad/s
    assert E.exercise("ex-fractional-3").solution() == pytest.approx(1.0, rel=1e-6)
    # eq. 8: alpha = (1 - q)/(1 + q)
    assert np.allclose(E.exercise("ex-carlson-1").solution(), [_alpha(-0.66), _alpha(0.25)])
    # the printed eq. 3 has fixed point H^2 = G (issue 2's note)
    G = sp.Symbol("G", positive=True)
    assert sp.simplify(E.exercise("ex-carlson-2").solution() - sp.sqrt(G)) == 0
    # the order formula agrees with the exact polynomials of fotools.carlson for p = 2..5
    n, p = sp.symbols("n p", positive=True, integer=True)
    order = E.exercise("ex-carlson-3").solution()
    for pp in range(2, 6):
        for nn in range(1, 4):
            degree = len(fo.carlson_polynomials(Fraction(1, pp), nn).den) - 1
            assert order.subs({n: nn, p: pp}) == degree == ((pp + 1) ** nn - 1) // pp
    # Section II-B: band [1/alpha, alpha] for an integrator; alpha(-1/2) = 3
    assert np.allclose(E.exercise("ex-carlson-4").solution(), [1 / 3, 3], rtol=1e-12)
    # one Carlson step for 1/3: ((p-1) + (p+1) s)/((p+1) + (p-1) s) = (2 + 4 s)/(4 + 2 s)
    w = np.logspace(-2, 2, 9)
    h1 = E.exercise("ex-carlson-5").solution()
    assert np.allclose(h1(1j * w), (2 + 4j * w) / (4 + 2j * w), rtol=1e-10)
    # s^1 entry of s^3 + 2 s^2 + 3 s + K: (2*3 - 1*K)/2
    K = sp.Symbol("K")
    assert sp.simplify(E.exercise("ex-routh-4").solution() - (6 - K) / 2) == 0
    # s^4 + s^3 + 2 s^2 + 2 s + 3: two roots with Re > 0 (numpy.roots)
    assert E.exercise("ex-routh-2").solution() == np.sum(np.roots([1, 1, 2, 2, 3]).real > 0) == 2
    # 2/(s+1)^4: |L| = 1 at w = sqrt(sqrt(2) - 1); phase -180 at w = 1, K_m = |(1+j)^4| = 4,
    # eq. 15: 1 * sqrt(2/4) = 0.707 > 0.644, an overestimate
    assert np.sqrt(2 / 4) > np.sqrt(np.sqrt(2) - 1)
    assert E.exercise("ex-routh-3").solution() == "over"
    # eq. 17 from the parameters of Section III-A
    gp = E.exercise("ex-dc-1").solution()
    assert np.allclose(gp(1j * w), 0.01 / (0.005 * (1j * w) ** 2 + 0.06j * w + 0.1001))


def _eq13_a(alpha, wr):
    """eq. 13 squared, solved for a: alpha a^2 + (1 + alpha^2) a + alpha (1 - w_r^2) = 0."""
    return (-(1 + alpha**2) + np.sqrt((1 + alpha**2) ** 2 - 4 * alpha**2 * (1 - wr**2))) \
        / (2 * alpha)


def _eq12_deg(alpha, wr):
    return np.degrees(np.arctan((1 - alpha**2) / (2 * alpha * wr)))


def test_shaping_references_match_eq10_eq12_eq13():
    al = _alpha(-0.5)
    a, ph = E.exercise("ex-shaping-1").solution()
    assert a == pytest.approx(_eq13_a(al, 10.0), rel=1e-6)
    assert ph == pytest.approx(_eq12_deg(al, 10.0), rel=1e-6)
    # eq. 10 for large a tends to 1/alpha: compare with fotools' closed form at a = 1e8
    lim = E.exercise("ex-shaping-2").solution()
    numeric = fo.shapers.offset_peak_frequency(1 / 3, 1e8)  # alpha(1/3) = 0.5
    assert float(lim.subs({x: 0.5 for x in lim.free_symbols})) == pytest.approx(numeric, rel=1e-6)
    # G_ph3: peak at sqrt((alpha + a)(1 + alpha a)/alpha) (eq. 13), exact phase q atan(w/a)
    al3, a3 = _alpha(-0.99), 58.0
    w_r = np.sqrt((al3 + a3) * (1 + al3 * a3) / al3)
    assert np.allclose(E.exercise("ex-shaping-3").solution(),
                       [w_r, _eq12_deg(al3, w_r), np.degrees(-0.99 * np.arctan(w_r / a3))],
                       rtol=1e-6)
    # the design reference of ex-shaping-4 peaks at 5 rad/s
    assert E.check("ex-shaping-4", E.exercise("ex-shaping-4").solution()).passed


def _km_root_sweep(alpha, *, k_max=1e7):
    """K_m of eq. 16 (DC motor, 1/alpha included): the smallest K > 0 where a root of
    den + K num reaches Re s >= 0, by bisection on numpy.roots (independent of the Routh
    code); inf if none up to k_max. Returns (K_m, den + K_m num)."""
    L = (ct.tf([1, alpha], [alpha, 1]) * fo.pid(1.64, 2.64, 0) * fo.dc_motor()) * (1 / alpha)
    num, den = L.num[0][0], L.den[0][0]

    def unstable(K):
        return np.max(np.roots(np.polyadd(den, K * num)).real) > 0

    lo, hi = 0.0, 1.0
    while not unstable(hi):
        hi *= 2
        if hi > k_max:
            return np.inf, None
    for _ in range(80):
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if unstable(mid) else (mid, hi)
    return hi, np.polyadd(den, hi * num)


def test_routh_references_match_a_root_sweep():
    # ex-routh-1 leaves out 1/alpha: K_m(without) = K_m(with 1/alpha) / alpha
    k_m, char = _km_root_sweep(20.0)
    assert E.exercise("ex-routh-1").solution() == pytest.approx(k_m / 20.0, rel=1e-6)
    roots = np.roots(char)
    w_pc = np.max(np.abs(roots[np.abs(roots.real) < 1e-4 * np.abs(roots)].imag))
    assert fo.marginal_gain(fo.alphasearch.shaped_loop(fo.dc_motor(), fo.pid(1.64, 2.64, 0), 20.0,
                                           include_inverse_alpha=False)).w_pc == \
        pytest.approx(w_pc, rel=1e-4)
    # the paper's alpha = 0.5: no K up to 1e7 destabilises the loop
    assert _km_root_sweep(0.5)[0] == np.inf
    assert E.exercise("ex-dc-5").solution() == np.inf
    # alpha* of ex-dc-4: K_m infinite just below it, finite just above
    a_star = E.exercise("ex-dc-4").solution()
    assert _km_root_sweep(0.97 * a_star, k_max=1e9)[0] == np.inf
    assert np.isfinite(_km_root_sweep(1.03 * a_star, k_max=1e9)[0])


def test_dc_pi_gains_place_the_pair():
    # ex-dc-3's loop: the PI gains put a pole pair at zeta = 0.8, wn = 3 (roots of den + num)
    from fotools.paper.exercises._dc_motor import pi_for_pair

    L = fo.pid(*pi_for_pair(0.8, 3.0), 0.0) * fo.dc_motor()
    roots = np.roots(np.polyadd(L.den[0][0], L.num[0][0]))
    pair = roots[np.argmin(np.abs(np.abs(roots) - 3.0))]
    assert abs(pair) == pytest.approx(3.0, rel=1e-9)
    assert -pair.real / abs(pair) == pytest.approx(0.8, rel=1e-9)


def test_single_stage_and_comparison_references():
    import math

    # u/(1+u^2) peaks at u = 1, where atan(1/u) = pi/4
    assert np.allclose(E.exercise("ex-single-stage-2").solution(), [1.0, math.pi / 4])
    # the smallest single-stage margin: fotools.flat_phase meets it just above, not below
    pm_min = E.exercise("ex-single-stage-1").solution()
    P, C = fo.dc_motor(), fo.paper.cases.dc_motor_controller()
    assert fo.flat_phase(P, C, wgc=3.0, pm_deg=pm_min + 0.5, spread=False).met
    assert not fo.flat_phase(P, C, wgc=3.0, pm_deg=pm_min - 0.5, spread=False, warn=False).met
    # Oustaloup: 2N + 1 pairs, odd; N - 1 misses the 1 degree tolerance on [0.1, 10]
    pairs = E.exercise("ex-comparison-2").solution()
    n = int((pairs - 1) / 2)
    assert pairs == 2 * n + 1
    w = np.geomspace(0.1, 10.0, 801)
    h = fo.approximations.oustaloup_zpk(-0.8, w_low=1e-3, w_high=1e3, order=n - 1)
    assert np.max(np.abs(np.degrees(np.angle(h.response(w))) + 72.0)) >= 1.0
    # Bode's ideal overshoot at gamma = (180 - PM)/90 (fotools.bodeideal, Mittag-Leffler)
    pm = fo.paper.cases.foptd_case("exact").pm_deg
    ideal = E.exercise("ex-comparison-3").solution()[0]
    assert ideal == pytest.approx(fo.bodeideal.ideal_overshoot_pct((180 - pm) / 90), rel=1e-12)


def test_dead_time_references_match_sampled_phase():
    # phase margin and phase slope from a dense sampled, numpy-unwrapped exact response
    C, P = fo.pid(0.364, 0.22, 0.149), fo.foptd()
    w = np.logspace(-2, 1, 200001)
    L = (C * P.rational)(1j * w) * np.exp(-1j * w * P.delay)
    k = np.argmin(np.abs(np.log(np.abs(L))))
    ph = np.degrees(np.unwrap(np.angle(L)))
    ph -= 360 * np.round((ph[0] - np.degrees(np.angle(L[0]))) / 360)
    assert E.exercise("ex-dead-time-1").solution() == pytest.approx(180 + ph[k], abs=0.01)
    slope = np.gradient(ph, np.log10(w))[k]
    assert E.exercise("ex-dead-time-2").solution() == pytest.approx(slope, rel=1e-3)
    # closed-loop poles of the PI loop: roots of den + num
    Lm = fo.pid(1.64, 2.64, 0) * fo.dc_motor()
    poles = np.sort(np.roots(np.polyadd(Lm.den[0][0], Lm.num[0][0])).real)
    assert np.allclose(np.sort(np.real(E.exercise("ex-dc-2").solution())), poles)


# -- specific feedback, in the words --------------------------------------------


def test_sign_convention_feedback_names_q_and_eq8():
    res = E.check("ex-carlson-1", [fo.alpha_from_q(0.66), fo.alpha_from_q(-0.25)])  # eq. 6
    assert not res.passed
    assert "your alphas give q = 0.66, q = -0.25" in res.message
    assert "the targets were q = -0.66, q = 0.25" in res.message
    assert "sign convention of eq. 8" in res.message


@pytest.mark.parametrize(
    ("label", "answer", "words"),
    [
        ("ex-carlson-1", [5.0, 0.6], "give q = -0.6667, q = 0.25"),  # generic, in q terms
        ("ex-fractional-1", [-13.2, np.radians(-59.4)], "radians"),
        ("ex-fractional-2", [2 / 3, 15.9], "180 - 90 gamma"),
        ("ex-fractional-3", 3.0, "geometric mean"),
        ("ex-routh-1", None, None),  # replaced below by the 1/alpha answer
        ("ex-carlson-2", [sp.sqrt(sp.Symbol("G"))], "matches"),  # sympy.solve's list
        ("ex-carlson-2", sp.Symbol("G") ** (sp.Symbol("m") / sp.Symbol("p")), "H**p"),
        ("ex-carlson-2", -sp.sqrt(sp.Symbol("G")), "positive root"),
        ("ex-carlson-2", sp.Symbol("G") ** 3, "neither"),
        ("ex-carlson-3", 2 ** sp.Symbol("n"), "not equal"),
        ("ex-carlson-3", (sp.Symbol("p") + 1) ** sp.Symbol("x"), "it uses x"),
        ("ex-carlson-5", ct.tf([2, 1], [1, 2]) * ct.tf([1], [1, 1]), "largest relative gap"),
        ("ex-shaping-1", [_eq13_a(3.0, np.sqrt(10.0)), -7.59], "sqrt(w_r)"),
        ("ex-shaping-1", [-1.0, -7.59], "negative"),
        ("ex-dc-2", np.array([-2.4 + 1.8j, -2.4 - 1.8j]), "paper's claim implies"),
        ("ex-dc-2", [1.0, 2.0, 3.0], "not the closed-loop poles"),
        ("ex-dc-5", 21.64, "really change sign"),
        ("ex-routh-1", np.inf, "1/alpha in place of alpha"),
        ("ex-routh-3", "under", "more gently than -40"),
        ("ex-routh-3", "maybe", "'over' or 'under'"),
        ("ex-routh-3", 0.9, "not the ratio"),
        ("ex-single-stage-3", "the slope condition", "what fails is the roll-off"),
        ("ex-single-stage-3", "Roll-off", "right"),
        ("ex-single-stage-3", 2, "right"),
        ("ex-shaping-4", ct.tf([1, 2], [1, 12.5]), "peaks at 5 rad/s"),
        ("ex-shaping-4", ct.tf([1, 1 / 10], [1, 1 / 2.5]), "1/w_r"),
        ("ex-shaping-4", ct.tf([1, 12.5], [1, 2]), "lag"),
        ("ex-shaping-4", ct.tf([1, 2], [1, 3, 2]), "one zero and one pole"),
        ("ex-dead-time-3", ct.tf([1], [1]), "make the phase flat"),
        ("ex-dead-time-3", ct.tf([0.3], [1]), "overdamped"),
        ("ex-dead-time-3", ct.tf([1], [1, -1]), "right half-plane"),
    ],
)
def test_specific_feedback(label, answer, words):
    if answer is None:  # ex-routh-1 without the 1/alpha factor of eq. 16
        answer = E.exercise(label).mistakes[0].wrong()
        words = "1/alpha factor of eq. 16"
    res = E.check(label, answer)
    assert words in res.message, res.message
    if words in ("matches", "right") or words.startswith("peaks at 5"):
        assert res.passed, res.message  # zero 2, pole 12.5: peak at sqrt(25) = 5 rad/s
    else:
        assert not res.passed, res.message


def test_eq24_first_order_shaper_gets_its_hint():
    res = E.check("ex-dead-time-3", 1 / fo.offset_shaper(0.66, 1.0))
    assert not res.passed
    assert "eq. 24" in res.message, res.message


def test_design_check_measures_the_spread():
    res = E.check("ex-dead-time-3", E.exercise("ex-dead-time-3").solution())
    spread = float(re.search(r"spread ([0-9.]+) points", res.message).group(1))
    assert res.passed and spread <= 2.0


# -- types, labels, empty answers ----------------------------------------------------

BAD_ANSWERS = ["0.5", {"alpha": 0.5}, object(), [[1, 2], [3]], float("nan"), True, 1 + 2j]


@pytest.mark.parametrize("label", LABELS)
@pytest.mark.parametrize("bad", BAD_ANSWERS, ids=lambda b: type(b).__name__)
def test_wrong_types_get_a_message_not_a_traceback(label, bad):
    res = E.check(label, bad)
    assert not res.passed
    assert "expects" in res.message or "not" in res.message, res.message


@pytest.mark.parametrize(
    ("label", "answer", "words"),
    [
        ("ex-fractional-3", ct.tf([1], [1, 1]), "real number"),
        ("ex-fractional-3", [0.5, 0.5], "a list of 2 items"),
        ("ex-carlson-1", ct.tf([1], [1, 1]), "array of numbers"),
        ("ex-carlson-5", 0.5, "control.TransferFunction"),
        ("ex-carlson-5", ct.tf([[[1]], [[1]]], [[[1, 1]], [[1, 2]]]), "MIMO"),
        ("ex-carlson-5", ct.tf([1], [1, 1], 0.1), "discrete-time"),
        ("ex-carlson-3", "n", "not from a string"),
        ("ex-carlson-3", sp.Eq(sp.Symbol("n"), sp.Symbol("p")), "not an expression"),
        ("ex-carlson-2", "G", "sympy expression"),
        ("ex-carlson-2", [1, 2], "one fixed point"),
        ("ex-carlson-4", [1, 2, 3], "3 entries"),
        ("ex-dead-time-3", 1.0, "control.TransferFunction"),
    ],
)
def test_wrong_type_messages_name_the_expected_type(label, answer, words):
    res = E.check(label, answer)
    assert not res.passed
    assert words in res.message, res.message


def test_equivalent_forms_are_accepted():
    ref = E.exercise("ex-carlson-5").solution()
    assert E.check("ex-carlson-5", ct.ss(ref)).passed                 # state space
    assert E.check("ex-carlson-5", ct.tf([4, 2], [2, 4])).passed      # unnormalised
    assert E.check("ex-fractional-3", np.float32(1.0)).passed
    assert E.check("ex-fractional-3", np.array(1.0)).passed
    assert E.check("ex-fractional-3", sp.Integer(1)).passed
    assert E.check("ex-carlson-4", (1 / 3, 3)).passed                 # tuple
    G = sp.Symbol("G", positive=True)                                   # other assumptions
    assert E.check("ex-carlson-2", G).passed                            # H**2 = G
    assert E.check("ex-carlson-2", sp.sqrt(sp.Symbol("G"))).passed      # H = sqrt(G)
    n, p = sp.symbols("n p")
    assert E.check("ex-carlson-3", (p + 1) ** n / p - 1 / p).passed
    assert E.check("ex-dc-2", E.exercise("ex-dc-2").solution()[::-1]).passed


def test_unknown_label_lists_the_valid_ones():
    with pytest.raises(ValueError, match="ex-carlson-1.*ex-dead-time-3"):
        E.check("ex-carlson-99", 0.5)
    with pytest.raises(ValueError, match="label must be one of"):
        E.check(3, 0.5)
    with pytest.raises(ValueError, match="did you mean 'ex-carlson-1'"):
        E.check("ex_carlson-1", 0.5)


@pytest.mark.parametrize("empty", [None, Ellipsis])
def test_not_answered_raises_only_not_answered(empty):
    with pytest.raises(E.NotAnsweredError, match="not answered yet"):
        E.check("ex-carlson-1", empty)
    err = E.NotAnsweredError("ex-carlson-1")
    assert err._render_traceback_() == [
        "NotAnsweredError: not answered yet (ex-carlson-1): replace None with your answer "
        "and run the cell again"]
    assert not issubclass(E.NotAnsweredError, (ValueError, TypeError))


def test_result_shows_itself_and_never_prints(capsys):
    ok = E.check("ex-fractional-3", 1.0)
    bad = E.check("ex-fractional-3", 2.0)
    assert repr(ok).startswith("ex-fractional-3: correct.")
    assert repr(bad).startswith("ex-fractional-3: not yet.")
    assert "&#10004;" in ok._repr_html_() and "not yet" in bad._repr_html_()
    assert "&lt;" in E.CheckResult("x", False, "a < b")._repr_html_()  # escaped
    assert bool(ok) and not bool(bad)
    assert capsys.readouterr() == ("", "")


def test_catalogue_covers_every_exercise():
    rows = E.catalogue()
    assert [r.label for r in rows] == LABELS
    for r in rows:
        assert r.goal and r.summary and r.answer and r.tolerance
        assert r.mistakes, f"{r.label} recognises no typical mistake"
    assert E.labels("carlson") == [lab for lab in LABELS if lab.startswith("ex-carlson-")]


def _printed_labels(md: Path) -> list[str]:
    """Labels of the exercises a chapter source prints, in order."""
    return re.findall(r"^:label:\s*(ex-[\w-]+)", md.read_text(), flags=re.M)


def test_every_exercise_in_the_book_is_registered():
    found = {lab for md in BOOK for lab in _printed_labels(md)}
    missing = sorted(found - set(LABELS))
    assert not missing, f"exercises in the book without a check: {missing}"


def test_every_registered_exercise_is_printed_in_its_chapter_in_order():
    """The registry and the chapters agree: the lecturer's table needs no look at book/."""
    for chapter in {E.exercise(lab).chapter for lab in LABELS}:
        printed = _printed_labels(ROOT / "book" / f"{chapter}.md")
        assert printed == E.labels(chapter), chapter


LABEL_STYLE = re.compile(r"ex-[a-z]+(?:-[a-z]+)*-(\d+)")


@pytest.mark.parametrize("md", BOOK, ids=lambda p: p.stem)
def test_labels_have_one_style_and_count_up_as_the_exercises_are_numbered(md):
    """Exercise N.M is labelled ex-<chapter>-M (lowercase words joined by hyphens), so a
    student can go from the number in the book to the label that check() takes."""
    printed = _printed_labels(md)
    for m, label in enumerate(printed, start=1):
        match = LABEL_STYLE.fullmatch(label)
        assert match, f"{md.name}: {label!r} is not of the form ex-<chapter>-<number>"
        assert int(match.group(1)) == m, f"{md.name}: exercise {m} is labelled {label}"
    assert len({lab.rsplit("-", 1)[0] for lab in printed}) <= 1, printed


def _numbers(text: str) -> list[float]:
    return [float(x) for x in re.findall(r"(?<![\w.])[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?", text)]


def _wrong_answers(ex):
    """Wrong answers of every kind a student may give: each mistake's value, and the
    worked answer scaled off it."""
    ref = ex.solution()
    found = [m.wrong() for m in ex.mistakes if m.wrong is not None]
    if ex.kind == "number":
        found += [5.0, 0.2, -1.0] if np.isinf(ref) else [ref * 1.3, ref * 0.6, ref + 1.0]
    elif ex.kind == "array":
        arr = np.asarray(ref)
        found += [arr * 1.3, arr * 0.6, arr[::-1] if arr.ndim else arr]
    return found


#: numbers a message may show although they equal an entry of the answer, and why
TOLD_ON_PURPOSE = {
    # eq. 8's q <-> alpha map is its own inverse: "your alphas give q = 0.6" for an alpha
    # of 0.25 names the alpha of q = 0.25, but it only says what the student's value means
    "ex-carlson-1": {0.6},
}


@pytest.mark.parametrize("label", [lab for lab in LABELS
                                   if E.exercise(lab).kind in ("number", "array")])
def test_no_wrong_answer_is_told_the_worked_answer(label):
    """A wrong answer's message names the student's value and the goal, never the worked
    answer: no number in it is the answer (to 4 figures) unless the exercise states it."""
    ex = E.exercise(label)
    ref = np.atleast_1d(np.asarray(ex.solution()))
    given = _numbers(ex.summary)
    for answer in _wrong_answers(ex):
        res = E.check(label, answer)
        if res.passed:
            continue
        assert not ("inf" in res.message and np.isinf(ref).any()), res.message
        mine = _numbers(str(np.asarray(answer).tolist()))  # the student's own numbers
        for x in _numbers(res.message):
            if any(np.isclose(x, v, rtol=5e-4) for v in mine + given) \
                    or x in TOLD_ON_PURPOSE.get(label, ()):
                continue
            leaks = [r for r in ref if np.isfinite(r) and np.isclose(x, np.real(r), rtol=5e-4,
                                                                     atol=1e-12)]
            assert not leaks, f"{label}: {res.message!r} tells the answer {leaks[0]}"


@pytest.mark.parametrize("md", BOOK, ids=lambda p: p.stem)
def test_every_worked_solution_with_code_checks_its_own_answer(md):
    # tests/test_notebooks.py runs each chapter and asserts that a cell ending in
    # fo.paper.exercises.check(...) shows a pass: this makes sure such a call is there
    blocks = _student.solution_blocks(md.read_text())
    assert [lab for lab, _ in blocks] == _printed_labels(md)  # the parser saw every solution
    missing = [lab for lab, body in blocks
               if "{code-cell}" in body and f'fo.paper.exercises.check("{lab}"' not in body]
    assert not missing, f"{md.name}: solutions with code but no check of their answer: {missing}"


def test_registry_rejects_bad_definitions():
    with pytest.raises(ValueError, match="kind"):
        E.Exercise("x", "c", "s", "g", "vector", lambda: 0, "x")
    with pytest.raises(ValueError, match="omega"):
        E.Exercise("x", "c", "s", "g", "tf", lambda: 0, "x")


_ANY = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**6, 10**6),
    st.text(max_size=4), st.booleans(), st.complex_numbers(allow_nan=False, max_magnitude=1e6),
    st.lists(st.floats(-1e6, 1e6), max_size=4), st.tuples(st.floats(-1e3, 1e3)),
    st.dictionaries(st.text(max_size=2), st.integers(), max_size=2),
)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(answer=_ANY, label=st.sampled_from(LABELS))
@example(answer=[0.0, 2.7359104425650795e-84], label="ex-carlson-1")  # found by this test
def test_check_never_raises_on_any_answer(label, answer):
    # property: any non-empty answer gives a CheckResult with a message, never an exception
    res = E.check(label, answer)
    assert isinstance(res, E.CheckResult) and res.message


def test_an_alpha_too_far_from_1_is_described_not_raised():
    # the description asked q_from_alpha for the order of each alpha, which refuses an
    # alpha whose q rounds to -1 or 1; the check now says so instead of raising
    res = E.check("ex-carlson-1", [1e-84, 1e20])
    assert not res.passed
    assert res.message.startswith("your alphas give no order (alpha must lie in [1e-15, 1e15]")
    assert "got 1e-84 (q rounds to +1)" in res.message
    assert "got 1e+20 (q rounds to -1)" in res.message
