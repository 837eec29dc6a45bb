"""fotools.widgets: the explorers' Python side, and the shared vectors their JS math is tested on.

The JS port of the formulas (src/fotools/widgets/fomath.js) is checked by
``node --test tests/js/fomath.test.mjs`` against tests/data/widget_vectors.json, which this
module generates from fotools (``python tests/test_widgets.py`` rewrites it;
``test_vectors_are_current`` regenerates it and compares with the checked-in file).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import control as ct
import numpy as np
import pytest
from conftest import assert_close_tree, load_script, run_node_tests
from scipy.optimize import brentq

import fotools as fo
from fotools import carlson_response
from fotools.widgets import (
    CarlsonExplorer,
    LoopExplorer,
    ShaperExplorer,
    Stage,
    describe,
    fraction_grid,
)
from fotools.widgets._esm import bundle

ROOT = Path(__file__).resolve().parents[1]
VECTORS = ROOT / "tests" / "data" / "widget_vectors.json"
OMEGA = [1e-3, 0.037, 0.5, 1.0, 2.3, 17.0, 450.0]


# ---- shared test vectors ------------------------------------------------------

def _c(z) -> list[float]:
    return [float(np.real(z)), float(np.imag(z))]


def _peak(tf: ct.TransferFunction, sign: float) -> dict:
    """Phase extremum of a first-order section: root of d(phase)/d ln w (independent
    of the closed forms of eq. 10, 12, 13)."""
    loop = fo.Loop(rational=tf)
    slope = lambda x: float(np.imag(loop.log_derivative(math.exp(x)))[0])  # noqa: E731
    x = brentq(slope, math.log(1e-6), math.log(1e6), xtol=1e-15, rtol=1e-15)
    w = math.exp(x)
    return {"omega": w, "phase_rad": float(loop.phase_rad(w)[0]), "sign": sign}


def _shaper_tf(form: str, q: float, a: float, K: float) -> ct.TransferFunction:
    """First-order realisations of eq. 9 and eq. 11 (fotools.shapers)."""
    return (fo.offset_shaper if form == "offset" else fo.shifted_shaper)(q, a, K=K)


LOOPS = {
    "dc_motor_eq21": dict(plant=fo.dc_motor(), controller=fo.pid(1.64, 2.64, 0.0),
                          stages=[(0.33, 0.0), (-0.8, 5.8), (-0.99, 58.0)], K=300.0),
    "dc_motor_first_order": dict(plant=fo.dc_motor(), controller=fo.pid(1.64, 2.64, 0.0),
                                 stages=[(0.33, 0.0), (-0.8, 5.8), (-0.99, 58.0)], K=300.0,
                                 realisation="first-order"),
    "foptd_eq24": dict(plant=fo.foptd(), controller=fo.pid(0.364, 0.22, 0.149),
                       stages=[Stage(0.66, 1.0, form="offset", power=-1)]),
    "foptd_eq24_first_order": dict(plant=fo.foptd(), controller=fo.pid(0.364, 0.22, 0.149),
                                   stages=[Stage(0.66, 1.0, form="offset", power=-1)],
                                   realisation="first-order"),
    "foptd_two_stages": dict(plant=fo.foptd(), controller=fo.pid(0.364, 0.22, 0.149),
                             stages=[(-0.3, 0.2), Stage(0.4, 0.5, form="offset")], K=0.5),
}


#: One loop per kind of factor, and their mixtures, as fotools builds them: the front end's
#: one evaluator (fomath.at) must give their value, continuous phase and log-derivative.
FACTOR_LOOPS = {
    # a right-half-plane zero (it lags), an integrator, and a negative Bode gain
    "rational": lambda: fo.Loop(ct.tf([-1.0, 0.5], [1.0, 3.0, 2.0, 0.0]) * 2.0),
    "rational_complex_poles": lambda: fo.Loop(ct.tf([-3.0], [1.0, 0.4, 4.0])),
    "fractional": lambda: fo.Loop(ct.tf([1.0], [1.0, 1.0]), (
        fo.FractionalFactor(0.5), fo.FractionalFactor(-0.8, a=5.8),
        fo.FractionalFactor(0.66, a=1.0, K=-1.0))),
    "offset": lambda: fo.Loop(factors=(fo.OffsetFactor(0.66, 1.0, power=-1),
                                       fo.OffsetFactor(-0.4, 0.5, K=2.0))),
    "zpk": lambda: fo.Loop(factors=(fo.ZpkFactor([-1 + 2j, -1 - 2j, 0.5],
                                                 [-3.0, -0.2, -4 + 1j, -4 - 1j], -2.5),)),
    "fopid_delay": lambda: fo.Loop(ct.tf([1.0], [1.0, 1.0]),
                                   (fo.FopidFactor(1.0, 0.5, 0.7, 0.3, 0.4),), delay=0.3),
    "dead_time_plant_shaped": lambda: fo.as_loop(fo.foptd()) * fo.OffsetFactor(0.66, 1.0,
                                                                              power=-1),
}

#: The Carlson explorer of the vectors: a small grid (p <= 3), its table and what it shows.
CARLSON = dict(q=0.5, n=2, p_max=3, n_max=4, omega=(1e-3, 1e3), n_freq=60)
CARLSON_SHOWN = [(1, 1, 2, 1), (1, 1, 2, 4), (-1, 1, 3, 2), (1, 2, 3, 3), (-1, 2, 3, 4)]


def _carlson_vectors() -> dict:
    """The state the front end gets, and what it must show for some (sign, m, p, n),
    computed directly with fotools.carlson_response (not from the table)."""
    w = CarlsonExplorer(**CARLSON)
    state = {k: getattr(w, k) for k in ("grid", "q", "n", "p_max", "n_max", "omega_range",
                                         "n_freq", "tol_deg", "table")}
    grid = np.geomspace(*w.omega_range, w.n_freq)
    shown = []
    for sign, m, p, n in CARLSON_SHOWN:
        q = Fraction(sign * m, p)
        H = carlson_response(q, n, grid)
        w.q, w.n = float(q), n
        shown.append({"sign": sign, "m": m, "p": p, "n": n,
                      "phase_deg": [float(x) for x in np.degrees(np.angle(H))],
                      "mag_db": [float(x) for x in 20 * np.log10(np.abs(H))],
                      "order": fo.approximations.carlson_order(q, n),
                      "phase1_deg": float(np.degrees(np.angle(carlson_response(q, n, 1.0)[0]))),
                      "band": [None if math.isnan(x) else x for x in w.band()]})
    return {"state": state, "shown": shown}


def make_vectors() -> dict:
    """Every vector the JS tests read, computed with fotools."""
    qs = [-0.8, -0.5, -1 / 3, 0.1, 1 / 3, 0.5, 0.9]
    first_order = [{"q": q, "alpha": fo.alpha_from_q(q)} for q in qs]
    factors = {}
    for name, make in FACTOR_LOOPS.items():
        L = make()
        factors[name] = {"factors": describe(L), "omega": OMEGA,
                         "value": [_c(z) for z in L.response(OMEGA)],
                         "phase_rad": [float(x) for x in L.phase_rad(OMEGA)],
                         "log_derivative": [_c(z) for z in L.log_derivative(OMEGA)]}
    shapers = []
    for form in ("offset", "shifted"):
        for q, a, K in [(0.5, 1.0, 1.0), (1 / 3, 0.2, 2.0), (-0.5, 3.0, 0.5), (0.9, 0.0, 1.0),
                        (-0.2, 10.0, 1.0)]:
            tf = _shaper_tf(form, q, a, K)
            num = [float(x) for x in np.atleast_1d(tf.num[0][0])]
            den = [float(x) for x in np.atleast_1d(tf.den[0][0])]
            exact = (fo.OffsetFactor(q, a, K=K) if form == "offset"
                     else fo.FractionalFactor(q, a=a, K=K))
            closed = ((fo.shapers.offset_peak_frequency,
                       fo.shapers.offset_peak_phase_deg) if form == "offset"
                      else (fo.shapers.shifted_peak_frequency, fo.shapers.shifted_peak_phase_deg))
            shapers.append({"form": form, "q": q, "a": a, "K": K, "alpha": fo.alpha_from_q(q),
                            "num": num, "den": den, "peak": _peak(tf, math.copysign(1, q)),
                            "exact": describe(fo.Loop(factors=(exact,)))[1],
                            "closed_form": {"omega": closed[0](q, a),
                                            "phase_rad": math.radians(closed[1](q, a))}})
    loops = {}
    for name, kw in LOOPS.items():
        w = LoopExplorer(**kw)
        nums = w.numbers()
        drawn = np.degrees(w.phase_rad(np.geomspace(*w.omega_range, w.n_freq)))
        loops[name] = {
            "state": {k: getattr(w, k) for k in (
                "factors", "stages", "n_stages", "K", "realisation", "tol_deg", "omega_range",
                "n_freq")},
            "omega": OMEGA,
            "value": [_c(z) for z in w.response(OMEGA)],
            "phase_rad": [float(x) for x in w.phase_rad(OMEGA)],
            "log_derivative": [_c(z) for z in w.log_derivative(OMEGA)],
            "numbers": {"wgc": nums.wgc, "pm_deg": nums.pm_deg,
                        "slope_deg_per_decade": nums.slope_deg_per_decade,
                        "band": list(nums.band)},
            # the phase curve the explorer draws, over its default range
            "drawn_phase_deg": [float(drawn.min()), float(drawn.max())],
        }
    return {"_about": "Generated by tests/test_widgets.py from fotools; read by tests/js.",
            "first_order": first_order, "factors": factors, "carlson": _carlson_vectors(),
            "shapers": shapers, "loops": loops}


def _dump(data: dict) -> str:
    return json.dumps(data, indent=1, sort_keys=True) + "\n"


def test_vectors_are_current():
    # The checked-in vectors must be what fotools computes now (to 1e-12 relative:
    # floating-point noise across machines is allowed, a changed formula is not).
    stored = json.loads(VECTORS.read_text())
    fresh = json.loads(_dump(make_vectors()))

    assert_close_tree(fresh, stored, rel_tol=1e-12, abs_tol=1e-300)


def test_js_math_matches_fotools_under_node(node):
    """Runs ``node --test tests/js/fomath.test.mjs``: fomath.js against the vectors, 1e-9 rel."""
    run_node_tests(node, "fomath.test.mjs")


# ---- the esm bundles ----------------------------------------------------------

@pytest.mark.parametrize("name", ["carlson.js", "shaper.js", "loop.js"])
def test_bundle_is_self_contained(name):
    js = bundle(name)
    code = "\n".join(ln for ln in js.splitlines() if not ln.lstrip().startswith("//"))
    assert "import " not in code and "require(" not in code
    assert "export default" in code
    assert "function at(" in code and "function makePlot" in code


@pytest.mark.parametrize("name", ["carlson.js", "shaper.js", "loop.js"])
def test_bundle_loads_as_a_module_under_node(name, tmp_path, node):
    path = tmp_path / f"bundle-{name.replace('.js', '.mjs')}"
    path.write_text(bundle(name))
    proc = subprocess.run(
        [node, "--input-type=module", "-e",
         f"const m = await import({json.dumps(path.as_uri())}); "
         "console.log(typeof m.default.render, typeof m.compute)"],
        capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ["function", "function"]


@pytest.mark.parametrize("cls", [CarlsonExplorer, ShaperExplorer, LoopExplorer])
def test_esm_is_the_bundle(cls):
    assert cls._esm == bundle(
        {"CarlsonExplorer": "carlson.js", "ShaperExplorer": "shaper.js",
         "LoopExplorer": "loop.js"}[cls.__name__])


# ---- CarlsonExplorer ----------------------------------------------------------

def test_carlson_grid_and_snap():
    w = CarlsonExplorer(q=0.37, n=1)
    assert w.q == 0.4 and "2/5" in w.message
    assert w.grid[0] == [-1, 5, 6] and w.grid[-1] == [1, 5, 6]
    assert CarlsonExplorer(q=Fraction(1, 3), n=2, p_max=3).message == ""


def test_carlson_kernel_numbers_follow_the_sliders():
    w = CarlsonExplorer(q=0.5, n=1)
    # first-order form at 1 rad/s: phase 2 atan(q) (fotools.firstorder docstring)
    assert w.kernel["phase_at_1_deg"] == pytest.approx(math.degrees(2 * math.atan(0.5)), rel=1e-12)
    w.n = 4
    assert w.kernel["state"] == {"q": 0.5, "n": 4} and w.kernel["order"] == 40
    assert w.kernel["phase_at_1_deg"] == pytest.approx(45.0, abs=1e-6)  # converges to q*90


@pytest.mark.parametrize("value, clamped", [(0.95, 5 / 6), (-2.0, -5 / 6)])
def test_carlson_clamps_typed_q(value, clamped):
    w = CarlsonExplorer()
    w.q = value
    assert w.q == pytest.approx(clamped) and "clamped" in w.message


def test_carlson_clamps_n():
    w = CarlsonExplorer()
    w.n = 9
    assert w.n == 4 and "n = 9" in w.message


def test_carlson_refuses_a_q_that_is_not_a_number_by_name():
    # what an emptied number box sends is refused, not snapped to the end of the grid
    w = CarlsonExplorer(q=0.5, n=2)
    for bad in (math.nan, math.inf):
        with pytest.raises(ValueError, match="q must be finite"):
            w.q = bad
    assert w.q == 0.5 and w.message == ""


@pytest.mark.parametrize("kw, match", [({"q": 1.2}, "q"), ({"q": 0.0}, "q"), ({"n": 0}, "n"),
                                       ({"n": 5}, "n"), ({"omega": (10, 1)}, "omega"),
                                       ({"tol_deg": -1}, "tol_deg")])
def test_carlson_rejects(kw, match):
    with pytest.raises(ValueError, match=match):
        CarlsonExplorer(**kw)


def test_carlson_plot_returns_axes():
    ax = CarlsonExplorer(q=0.5, n=2).plot()
    assert len(ax.get_lines()) == 5  # n = 1, n = 2, exact, the two first-order corners


@pytest.mark.parametrize("q, n, tol", [(0.5, 2, 1.0), (0.5, 3, 1.0), (-2 / 3, 2, 0.5)])
def test_carlson_band_edges_are_at_the_tolerance(q, n, tol):
    # reference: the phase error of fotools.carlson_response at each edge
    w = CarlsonExplorer(q=q, n=n, tol_deg=tol)
    lo, hi = w.band()
    assert lo < 1.0 < hi
    exact = 90 * float(Fraction(*w.m_p))
    for edge in (lo, hi):
        err = abs(math.degrees(np.angle(carlson_response(Fraction(*w.m_p), n, edge)[0])) - exact)
        assert err == pytest.approx(tol, rel=1e-9)
    inside = np.geomspace(lo, hi, 101)[1:-1]
    err = np.abs(np.degrees(np.angle(carlson_response(Fraction(*w.m_p), n, inside))) - exact)
    assert np.all(err < tol)


def test_carlson_band_none_where_1_rad_s_misses():
    # one step: 2 atan(1/2) = 53.13 deg at 1 rad/s against the exact 45 deg
    assert all(math.isnan(x) for x in CarlsonExplorer(q=0.5, n=1).band())


def _unfold(half, n_freq, odd):
    """The page's unfolding (carlson.js): the second half mirrored, odd = -1 for the dB."""
    half = list(half)
    return np.array(half + [odd * half[n_freq - 1 - i] for i in range(len(half), n_freq)])


@pytest.mark.parametrize("omega, n_freq, mirror", [((1e-3, 1e3), 50, True),
                                                   ((1e-3, 1e3), 51, True),
                                                   ((1e-2, 1e3), 50, False)])
def test_carlson_table_is_what_fotools_computes_for_every_q_and_n(omega, n_freq, mirror):
    # references: fotools.carlson_response at each signed q = +-m/p itself on every drawn
    # frequency (the table ships the 1/p root, which the page multiplies by +-m, and on a
    # grid symmetric about 1 rad/s its first half), carlson_order, and the phase error
    # at each band edge, which must equal the tolerance (or the edge is the range's end)
    w = CarlsonExplorer(q=0.5, n=2, p_max=4, n_freq=n_freq, tol_deg=0.5, omega=omega)
    grid = np.geomspace(*w.omega_range, w.n_freq)
    table = w.table
    assert table["mirror"] is mirror
    assert len(table["roots"]["2"][0]["phase_deg"]) == ((n_freq + 1) // 2 if mirror else n_freq)
    assert sorted(table["roots"]) == ["2", "3", "4"]
    assert sorted(table["fractions"]) == ["1/2", "1/3", "1/4", "2/3", "3/4"]
    tol = math.radians(0.5)
    for f in fraction_grid(4):
        sign, m, p = (1 if f > 0 else -1), abs(f.numerator), f.denominator
        frac = table["fractions"][f"{m}/{p}"]
        for n in range(1, 5):
            H = carlson_response(f, n, grid)
            root = table["roots"][str(p)][n - 1]
            # shipped to 6 significant digits
            assert sign * m * _unfold(root["phase_deg"], n_freq, 1) == pytest.approx(
                np.degrees(np.angle(H)), rel=5e-6)
            assert sign * m * _unfold(root["mag_db"], n_freq, -1) == pytest.approx(
                20 * np.log10(np.abs(H)), rel=5e-6, abs=1e-12)
            assert frac["order"][n - 1] == fo.approximations.carlson_order(f, n)
            at1 = math.degrees(np.angle(carlson_response(f, n, 1.0)[0]))
            assert sign * frac["phase1_deg"][n - 1] == pytest.approx(at1, rel=1e-12)
            lo, hi = frac["band"][n - 1]
            if lo is None:  # no band: 1 rad/s already misses the tolerance
                assert abs(math.radians(at1) - math.pi * float(f) / 2) > tol
                continue
            for edge, end in ((lo, w.omega_range[0]), (hi, w.omega_range[1])):
                err = abs(np.angle(carlson_response(f, n, edge)[0]) - math.pi * float(f) / 2)
                assert err == pytest.approx(tol, rel=1e-9) or (edge == end and err < tol)


def test_carlson_table_follows_the_tolerance():
    w = CarlsonExplorer(q=-2 / 3, n=3)
    before = w.table["fractions"]["2/3"]["band"][2]
    assert before == pytest.approx(list(w.band()), rel=1e-12)
    w.tol_deg = 0.25
    after = w.table["fractions"]["2/3"]["band"][2]
    assert after == pytest.approx(list(w.band()), rel=1e-12)
    assert before[0] < after[0] < 1.0 < after[1] < before[1]  # a tighter tolerance, a narrower band


def test_describe_sends_what_the_page_evaluates_and_refuses_what_it_cannot():
    # the factor kinds are the front end's (fomath.js evaluates them: tests/js/fomath.test.mjs)
    L = fo.as_loop(fo.foptd()) * fo.FopidFactor(1.0, 0.5, 0.7, 0.3, 0.4)
    out = describe(L)
    assert [f["kind"] for f in out] == ["rational", "fopid", "delay"]
    assert out[1] == {"kind": "fopid", "Kp": 1.0, "Ki": 0.5, "lam": 0.7, "Kd": 0.3, "mu": 0.4}
    assert out[2] == {"kind": "delay", "L": 1.0}
    json.dumps(out, allow_nan=False)

    class Integrator(fo.Factor):  # a factor written outside the package
        relative_degree, leading_gain = 1.0, 1.0

        def at(self, s):
            return 1 / np.asarray(s, dtype=complex)

    with pytest.raises(TypeError, match=r"^factors\[0\] is a Integrator, which the explorers "
                                        r"cannot evaluate \(they know rational, fractional"):
        describe(fo.Loop(factors=(Integrator(),)))


def test_loop_explorer_describes_plant_controller_and_delay_to_the_page():
    w = LoopExplorer(**LOOPS["foptd_eq24"])
    rational, delay = w.factors
    pc = fo.pid(0.364, 0.22, 0.149) * fo.foptd().rational
    for key, poly in (("num", pc.num[0][0]), ("den", pc.den[0][0])):
        assert rational[key] == pytest.approx(list(np.trim_zeros(poly, "f")), rel=1e-15)
    assert delay == {"kind": "delay", "L": 1.0}
    w.delay = 0.5  # the description follows the Python side
    assert w.factors[-1] == {"kind": "delay", "L": 0.5}


def test_carlson_static_plot_shades_the_tolerance_band_with_the_legend_clear_of_the_axes():
    w = CarlsonExplorer(q=0.5, n=2)
    ax = w.plot()
    (span,) = ax.patches  # the one shaded band: the live widget's, not [alpha, 1/alpha]
    edges = [span.get_x(), span.get_x() + span.get_width()]  # a Rectangle (matplotlib >= 3.9)
    assert edges == pytest.approx(list(w.band()), rel=1e-12)
    fig = ax.figure
    fig.canvas.draw()
    legend, box = ax.get_legend().get_window_extent(), ax.get_window_extent()
    assert legend.y1 < box.y0  # below the axes, so on no curve


# ---- ShaperExplorer -----------------------------------------------------------

@pytest.mark.parametrize("form", ["offset", "shifted"])
@pytest.mark.parametrize("q, a", [(0.5, 1.0), (-0.5, 3.0), (1 / 3, 0.0)])
def test_shaper_kernel_peak_matches_numerical_argmax(form, q, a):
    # reference: root of d(phase)/d ln w of the realisation (independent of eq. 10-13)
    w = ShaperExplorer(q=q, a=a, form=form)
    ref = _peak(_shaper_tf(form, q, a, 1.0), 1.0)
    assert w.kernel["peak_omega"] == pytest.approx(ref["omega"], rel=1e-9)
    assert w.kernel["peak_phase_deg"] == pytest.approx(math.degrees(ref["phase_rad"]), rel=1e-9)


def test_shaper_alpha_parameter():
    w = ShaperExplorer(alpha=0.5)
    assert w.q == pytest.approx(1 / 3) and w.alpha == pytest.approx(0.5)


@pytest.mark.parametrize("name, value, expect", [("a", -1.0, 0.0), ("a", 50.0, 10.0),
                                                 ("K", 100.0, 10.0), ("q", 0.001, 0.01),
                                                 ("q", -0.999, -0.95)])
def test_shaper_clamps_with_message(name, value, expect):
    w = ShaperExplorer()
    setattr(w, name, value)
    assert getattr(w, name) == pytest.approx(expect) and "clamped" in w.message


@pytest.mark.parametrize("kw, match", [({"q": 0.0}, "q"), ({"a": -0.1}, "a"), ({"K": 0.0}, "K"),
                                       ({"alpha": 1.0}, "alpha"), ({"alpha": -2.0}, "alpha"),
                                       ({"form": "other"}, "form"), ({"a": 11.0}, "a")])
def test_shaper_rejects(kw, match):
    with pytest.raises(ValueError, match=match):
        ShaperExplorer(**kw)


# ---- LoopExplorer -------------------------------------------------------------

@pytest.mark.parametrize("tol_deg", [2.0, 40.0])
def test_loop_numbers_match_closed_forms(tol_deg):
    # L = 2 s^0.5/(s (s + 1)) = 2/(s^0.5 (s + 1)): |L| = 1 where w^3 + w = 4, phase
    # -45 deg - atan(w), slope -w/(1 + w^2) rad/neper; the band is where atan(w) stays
    # within tol of atan(wgc), cut at the range's upper end 1e3 when atan(wgc) + tol > 90 deg
    w = LoopExplorer(ct.tf([1], [1, 1]), ct.tf([1], [1, 0]), stages=[(0.5, 0.0)], K=2.0,
                     tol_deg=tol_deg, omega=(1e-2, 1e3))
    wgc = float(np.real([r for r in np.roots([1, 0, 1, -4]) if abs(r.imag) < 1e-12][0]))
    nums = w.numbers()
    assert nums.wgc == pytest.approx(wgc, rel=1e-12)
    assert nums.pm_deg == pytest.approx(135.0 - math.degrees(math.atan(wgc)), rel=1e-12)
    assert nums.slope_deg_per_decade == pytest.approx(
        -wgc / (1 + wgc**2) * math.degrees(1.0) * math.log(10.0), rel=1e-12)
    lo, hi = (math.atan(wgc) + sign * math.radians(tol_deg) for sign in (-1, 1))
    band = (math.tan(lo), math.tan(hi) if hi < math.pi / 2 else 1e3)
    assert nums.band == pytest.approx(band, rel=1e-10)


def test_loop_range_wider_than_the_crossover_search_is_refused_by_name():
    kw = dict(LOOPS["dc_motor_eq21"])
    with pytest.raises(ValueError, match=r"^omega must span at most 30 decades, got 40 "):
        LoopExplorer(**kw, omega=(1e-20, 1e20))
    assert math.isfinite(LoopExplorer(**kw, omega=(1e-15, 1e15)).numbers().wgc)


def test_loop_phase_margin_from_ct_margin():
    # python-control's margin on the sampled exact response, a second method
    w = LoopExplorer(**LOOPS["dc_motor_first_order"])
    loop, _ = w.exact_parts()
    grid = np.geomspace(1e-2, 1e3, 20001)
    _, pm, _, wgc = ct.margin(loop.magnitude(grid), loop.phase_deg(grid), grid)
    nums = w.numbers()
    assert nums.wgc == pytest.approx(wgc, rel=1e-3) and nums.pm_deg == pytest.approx(pm, abs=0.05)


def test_loop_flat_band_edges_are_at_the_tolerance():
    w = LoopExplorer(**LOOPS["foptd_eq24"])
    nums = w.numbers()
    p0 = w.phase_rad(nums.wgc)[0]
    for edge in nums.band:
        assert abs(w.phase_rad(edge)[0] - p0) == pytest.approx(math.radians(w.tol_deg), rel=1e-9)


def test_loop_offset_stage_is_exact():
    w = LoopExplorer(**LOOPS["foptd_eq24"])
    s = np.array([0.3, 3.0])
    expected = (fo.foptd().loop.response(s) * fo.pid(0.364, 0.22, 0.149)(1j * s)
                / ((1j * s) ** 0.66 + 1))
    assert np.allclose(w.response(s), expected, rtol=1e-12)


def test_loop_kernel_updates_on_gain_change():
    w = LoopExplorer(**LOOPS["dc_motor_eq21"])
    before = w.kernel["wgc"]
    w.K = 1000.0
    assert w.kernel["state"]["K"] == 1000.0 and w.kernel["wgc"] > before
    assert w.last_kernel_update_s < 1.0


def test_loop_kernel_sends_no_nan():
    w = LoopExplorer(**LOOPS["dc_motor_eq21"])
    w.K = 1.0  # no gain crossover in the range: the numbers are missing, sent as null
    assert w.kernel["wgc"] is None and w.kernel["band"] == [None, None]
    json.dumps(w.kernel, allow_nan=False)


def test_loop_clamps_stages():
    w = LoopExplorer(**LOOPS["dc_motor_eq21"])
    w.stages = [{**w.stages[0], "q": 1.5}, {**w.stages[1], "a": -2.0}, w.stages[2]]
    assert w.stages[0]["q"] == 0.99 and w.stages[1]["a"] == 0.0 and w.message


def test_loop_clamps_the_stage_count_with_a_message_that_a_valid_count_clears():
    w = LoopExplorer(**LOOPS["dc_motor_eq21"])  # three stages
    w.n_stages = 7
    assert w.n_stages == 3 and w.message == "n_stages = 7 is outside [1, 3]; clamped to 3"
    w.n_stages = 0
    assert w.n_stages == 1 and w.message == "n_stages = 0 is outside [1, 3]; clamped to 1"
    w.n_stages = 2
    assert w.n_stages == 2 and w.message == ""
    assert w.kernel["state"]["n_stages"] == 2  # the kernel's numbers follow the valid count


@pytest.mark.parametrize("kw, match", [
    ({"stages": []}, "stages"), ({"stages": [(0.5, 1.0)] * 4}, "stages"),
    ({"stages": [(0.0, 1.0)]}, "q"), ({"stages": [(0.5, -1.0)]}, "a"),
    ({"stages": [Stage(0.5, 1.0, power=2)]}, "power"), ({"K": 0.0}, "K"),
    ({"K": 1e9}, "K"), ({"realisation": "pade"}, "realisation")])
def test_loop_rejects(kw, match):
    base = dict(plant=fo.dc_motor(), controller=fo.pid(1.64, 2.64, 0.0), stages=[(0.33, 0.0)])
    with pytest.raises(ValueError, match=match):
        LoopExplorer(**{**base, **kw})


def test_static_plot_leaves_no_widget_behind():
    from ipywidgets.widgets.widget import _instances  # the live widgets (ipywidgets 8)

    before = set(_instances)
    ax = CarlsonExplorer.static_plot(q=0.5, n=2)
    assert ax.get_xscale() == "log" and set(_instances) <= before


def test_loop_plot_returns_axes():
    ax = LoopExplorer(**LOOPS["foptd_eq24"]).plot()
    assert ax.get_xscale() == "log"


def test_a_delay_loop_is_drawn_where_its_phase_means_something():
    # to 1e3 rad/s the 1 s delay alone lags 1e3 rad = 57296 deg and the crossover region is
    # a flat line; the default range ends where it lags 720 deg (4 pi rad/s for L = 1 s)
    w = LoopExplorer(**LOOPS["foptd_eq24"])
    assert w.omega_range == pytest.approx([1e-2, 4 * math.pi], rel=1e-15)
    nums = w.numbers()
    assert 10 < w.omega_range[1] / nums.wgc < 30  # some 20x the crossover
    grid = np.geomspace(*w.omega_range, w.n_freq)
    drawn = np.degrees(w.phase_rad(grid))
    assert drawn.min() > -900 and drawn.max() < 0
    # the static plot draws that range (and a loop without delay keeps 1e-2 .. 1e3)
    line = w.plot().get_lines()[0]
    assert line.get_xdata()[-1] == pytest.approx(4 * math.pi, rel=1e-12)
    assert LoopExplorer(**LOOPS["dc_motor_eq21"]).omega_range == [1e-2, 1e3]


@pytest.mark.parametrize("delay, expect", [(0.1, (1e-2, 40 * math.pi)), (1e-4, (1e-2, 1e3)),
                                           (100.0, (4 * math.pi / 1e5, 4 * math.pi / 100))])
def test_delay_range_scales_with_the_delay(delay, expect):
    w = LoopExplorer(fo.dc_motor(), fo.pid(1.64, 2.64, 0.0), stages=[(0.33, 0.0)], delay=delay)
    assert w.omega_range == pytest.approx(list(expect), rel=1e-12)
    assert math.log10(w.omega_range[1] / w.omega_range[0]) >= 3 - 1e-12


def test_an_explicit_range_is_kept():
    w = LoopExplorer(**LOOPS["foptd_eq24"], omega=(1e-3, 1e3))
    assert w.omega_range == [1e-3, 1e3]


if __name__ == "__main__":
    VECTORS.write_text(_dump(make_vectors()))
    print(f"wrote {VECTORS}", file=sys.stderr)


# ---- the offline site: book/_ext/fotools_site.py and tools/build_book.py ---------------

@pytest.fixture(scope="module")
def site_ext():
    return load_script(ROOT / "book" / "_ext" / "fotools_site.py")


def _fake_sphinx(srcdir: Path, outdir: Path):
    from types import SimpleNamespace

    app = SimpleNamespace(srcdir=str(srcdir), outdir=str(outdir))
    config = SimpleNamespace(html_static_path=["_static"], html_context={},
                             nb_ipywidgets_js={"https://cdn.example/require.js": {}},
                             mathjax_path="https://cdn.example/mathjax.js")
    return app, config


def test_without_node_modules_the_site_keeps_the_cdn_loaders(site_ext, tmp_path):
    assert site_ext.vendor_sources(tmp_path) is None
    app, config = _fake_sphinx(tmp_path, tmp_path / "_build" / "html")
    site_ext._configure(app, config)
    assert config.nb_ipywidgets_js == {"https://cdn.example/require.js": {}}
    assert config.mathjax_path == "https://cdn.example/mathjax.js"
    assert config.html_static_path == ["_static"]


def test_with_node_modules_every_loader_is_served_locally(site_ext, tmp_path):
    if not (ROOT / "node_modules" / ".package-lock.json").exists():
        if os.environ.get("CI") == "true":
            pytest.fail("node_modules missing under CI (npm ci did not run)")
        pytest.skip("node_modules not installed (run `npm ci`)")
    app, config = _fake_sphinx(ROOT, tmp_path / "_build" / "html")
    site_ext._configure(app, config)
    stage = Path(config.html_static_path[-1])
    assert stage.parent == tmp_path / "_build" and config.html_static_path[0] == "_static"
    vendor = stage / site_ext.VENDOR_DIR
    # the RequireJS configuration comes first, then RequireJS, then the widget manager
    assert list(config.nb_ipywidgets_js) == [
        "fotools-vendor/require-config.js", "fotools-vendor/require.js",
        "fotools-vendor/html-manager/dist/embed-amd.js"]
    for rel in config.nb_ipywidgets_js:
        assert (stage / rel).exists(), rel
    assert (stage / config.mathjax_path).exists()
    assert (vendor / "mathjax" / "output" / "chtml" / "fonts" / "woff-v2").is_dir()
    assert list((vendor / "html-manager" / "dist").glob("*.woff2"))  # the widget fonts
    assert (vendor / "anywidget" / "index.js").exists()
    cfg = (vendor / "require-config.js").read_text()
    assert '"anywidget"' in cfg and '"@jupyter-widgets/html-manager/dist"' in cfg
    assert config.html_context["default_mode"] == "auto"


def test_build_says_when_npm_is_missing(tmp_path, monkeypatch):
    build_book = load_script(ROOT / "tools" / "build_book.py")
    (tmp_path / "package-lock.json").write_text("{}")
    monkeypatch.setattr(build_book.shutil, "which", lambda name: None)
    note = build_book.ensure_node_modules(tmp_path)
    assert "npm not found" in note and "CDN" in note


def test_package_json_pins_the_front_end():
    pkg = json.loads((ROOT / "package.json").read_text())
    assert pkg["dependencies"] == {"@jupyter-widgets/html-manager": "1.0.15", "mathjax": "3.2.2",
                                   "requirejs": "2.3.8"}
    lock = json.loads((ROOT / "package-lock.json").read_text())
    assert lock["packages"]["node_modules/requirejs"]["version"] == "2.3.8"


def test_loop_explorer_refuses_an_identically_zero_plant_by_name():
    """The coefficients come from fotools' one tf_coefficients, which names the parameter
    (before, a zero plant reached the front end as an empty numerator)."""
    with pytest.raises(ValueError, match="^plant must not be identically zero$"):
        LoopExplorer(0 * ct.tf([1], [1, 1]), fo.pid(1.0, 1.0, 0.0), stages=[(0.5, 1.0)])
