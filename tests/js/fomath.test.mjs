// The explorers' one evaluator (fomath.js) and their compute() functions against fotools,
// on the vectors that tests/test_widgets.py generates from fotools
// (tests/data/widget_vectors.json). Run: node --test tests/js/
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import * as fm from "../../src/fotools/widgets/fomath.js";
import * as carlsonUi from "../../src/fotools/widgets/carlson.js";
import * as shaperUi from "../../src/fotools/widgets/shaper.js";
import * as loopUi from "../../src/fotools/widgets/loop.js";
import * as ui from "../../src/fotools/widgets/ui.js";

const V = JSON.parse(readFileSync(new URL("../data/widget_vectors.json", import.meta.url)));
const REL = 1e-9;

function close(actual, expected, what, rel = REL) {
  const scale = Math.max(Math.abs(expected), Math.abs(actual));
  assert.ok(Math.abs(actual - expected) <= rel * scale || actual === expected,
    `${what}: got ${actual}, fotools ${expected} (rel ${Math.abs(actual - expected) / scale})`);
}

// complex values: relative to the modulus
function closeC(actual, expected, what, rel = REL) {
  const scale = Math.hypot(expected[0], expected[1]);
  const err = Math.hypot(actual[0] - expected[0], actual[1] - expected[1]);
  assert.ok(err <= rel * scale, `${what}: got ${actual}, fotools ${expected} (rel ${err / scale})`);
}

test("alpha and q of the first-order form (eq. 6, 8)", () => {
  for (const v of V.first_order) {
    close(fm.alphaFromQ(v.q), v.alpha, `alpha(${v.q})`);
    close(fm.qFromAlpha(v.alpha), v.q, `q(${v.alpha})`);
  }
});

test("the one evaluator: every kind of factor as fotools.Loop (value, phase, log-derivative)", () => {
  for (const [name, v] of Object.entries(V.factors)) {
    v.omega.forEach((w, i) => {
      const r = fm.at(v.factors, w);
      closeC(r.value, v.value[i], `${name} L(j${w})`);
      close(r.mag, Math.hypot(...v.value[i]), `${name} |L(j${w})|`);
      close(r.phase, v.phase_rad[i], `${name} phase(${w})`);
      closeC(r.dlog, v.log_derivative[i], `${name} dlnL/dlnw(${w})`, 1e-8);
    });
  }
  const kinds = new Set(Object.values(V.factors).flatMap((v) => v.factors.map((f) => f.kind)));
  assert.deepEqual([...kinds].sort(), ["delay", "fopid", "fractional", "offset", "rational", "zpk"]);
  assert.throws(() => fm.at([{ kind: "pade" }], 1), /unknown factor kind pade/);
});

test("Carlson's approximant: the shipped table shows fotools.carlson_response", () => {
  const { state, shown } = V.carlson;
  assert.ok(state.table.mirror && state.table.roots[2][0].phase_deg.length === state.n_freq / 2);
  for (const v of shown) {
    const r = carlsonUi.compute({ ...state, q: (v.sign * v.m) / v.p, n: v.n });
    const what = `${v.sign * v.m}/${v.p} n=${v.n}`;
    assert.deepEqual([r.sign, r.m, r.p, r.n], [v.sign, v.m, v.p, v.n]);
    // the curves are shipped to 6 significant digits (what the page draws)
    v.phase_deg.forEach((x, i) => close(r.phaseDeg[i], x, `${what} phase[${i}]`, 6e-6));
    v.mag_db.forEach((x, i) => close(r.magDb[i], x, `${what} magnitude[${i}]`, 6e-6));
    assert.equal(r.order, v.order);
    close(r.phaseAt1Deg, v.phase1_deg, `${what} phase at 1 rad/s`);
    if (v.band[0] === null) assert.ok(r.band.every(Number.isNaN), `${what}: no band`);
    else v.band.forEach((x, i) => close(r.band[i], x, `${what} band[${i}]`));
    close(r.exactPhase, v.sign * v.m * 90 / v.p, `${what} exact phase`);
    r.omega.forEach((w, i) => close(r.exactMag[i], 20 * r.q * Math.log10(w), `${what} |(jw)^q| dB`));
  }
  // an off-grid q snaps to the nearest fraction
  const c = carlsonUi.compute({ ...state, q: 0.49, n: 3 });
  assert.equal(c.q, 0.5);
  assert.equal(c.order, 13);
});

test("first-order shapers: coefficients (eq. 9, 11) and closed-form peaks (eq. 10, 12, 13)", () => {
  for (const v of V.shapers) {
    const tf = fm.stage({ q: v.q, a: v.a, K: v.K, form: v.form }, true);
    // compare the normalised sections (fotools may scale numerator and denominator together)
    const norm = (c, d) => c.map((x) => x / d[1]);
    norm(tf.num, tf.den).forEach((x, i) => close(x, norm(v.num, v.den)[i], `${v.form} num[${i}]`));
    norm(tf.den, tf.den).forEach((x, i) => close(x, norm(v.den, v.den)[i], `${v.form} den[${i}]`));
    // the exact stage is described as Python describes the factor
    assert.deepEqual(fm.stage({ q: v.q, a: v.a, K: v.K, form: v.form }), v.exact);
    const s = shaperUi.compute({ q: v.q, a: v.a, K: v.K, form: v.form, omega_range: [1e-3, 1e3], n_freq: 400 });
    const what = `${v.form} q=${v.q} a=${v.a}`;
    // against the numerical extremum of the fotools realisation ...
    close(s.peakOmega, v.peak.omega, `${what} peak frequency`);
    close(s.peakPhaseDeg, fm.deg(v.peak.phase_rad), `${what} peak phase`);
    // ... and against fotools.shapers' closed forms
    close(s.peakOmega, v.closed_form.omega, `${what} closed-form frequency`);
    close(s.peakPhaseDeg, fm.deg(v.closed_form.phase_rad), `${what} closed-form phase`);
    // the drawn curve's own maximum (golden-section search) agrees with the closed form
    close(s.curve.omega, v.peak.omega, `${what} curve peak`, 1e-6);
  }
});

test("open loops: response, continuous phase, log-derivative (LoopExplorer.loop)", () => {
  for (const [name, v] of Object.entries(V.loops)) {
    const factors = loopUi.loopFactors(v.state);
    v.omega.forEach((w, i) => {
      const r = fm.at(factors, w);
      closeC(r.value, v.value[i], `${name} L(j${w})`);
      close(r.phase, v.phase_rad[i], `${name} phase(${w})`);
      closeC(r.dlog, v.log_derivative[i], `${name} dlnL/dlnw(${w})`, 1e-8);
    });
  }
});

test("open loops: crossover, phase margin, slope and flat band (LoopExplorer.numbers)", () => {
  for (const [name, v] of Object.entries(V.loops)) {
    const omega = fm.logspace(v.state.omega_range[0], v.state.omega_range[1], v.state.n_freq);
    const r = loopUi.compute(v.state, omega);
    close(r.wgc, v.numbers.wgc, `${name} wgc`);
    close(r.pm, v.numbers.pm_deg, `${name} PM`);
    close(r.slope, v.numbers.slope_deg_per_decade, `${name} slope`, 1e-8);
    close(r.band[0], v.numbers.band[0], `${name} band low`);
    close(r.band[1], v.numbers.band[1], `${name} band high`);
    // the drawn phase curve spans what the static plot draws (same default range)
    close(Math.min(...r.phaseDeg), v.drawn_phase_deg[0], `${name} lowest phase drawn`);
    close(Math.max(...r.phaseDeg), v.drawn_phase_deg[1], `${name} highest phase drawn`);
    if (v.state.factors.some((f) => f.kind === "delay")) {
      assert.ok(Math.min(...r.phaseDeg) > -900, `${name}: phase axis readable`);
    }
  }
});

test("deg: radians to degrees", () => {
  assert.equal(fm.deg(Math.PI), 180);
  assert.equal(fm.deg(-Math.PI / 2), -90);
  assert.equal(fm.deg(Math.atan(1)), 45);
});

// width of a tick label in em of its font (sans-serif digits are about 0.64 em, the
// minus sign, the point and "e" narrower): a generous estimate
function labelEm(text) {
  let em = 0;
  for (const c of text) em += c === "-" ? 0.4 : c === "." ? 0.35 : c === "e" ? 0.62 : 0.64;
  return em;
}

test("y tick labels stay clear of the rotated axis title, however large the values", () => {
  const titleRight = ui.AXIS.titleX + ui.AXIS.titleFont / 2;
  for (const [lo, hi] of [[-60000, 0], [-57000, -90], [-800, -90], [-1e6, 1e6], [0, 1.25e4],
    [-0.03, 0.02], [1e-7, 3e-7], [-360, 0], [-12.5, 60]]) {
    for (const t of ui.linTicks(lo, hi)) {
      const label = ui.tickLabel(t);
      assert.ok(label.length <= 7, `${t} -> "${label}"`);
      assert.ok(Math.abs(+label - t) <= 0.005 * Math.max(Math.abs(t), 1e-12), `${t} -> "${label}"`);
      const left = ui.AXIS.left - 4 - labelEm(label) * ui.AXIS.tickFont;
      assert.ok(left - titleRight >= 2, `"${label}" reaches the axis title (${left} < ${titleRight} + 2)`);
    }
  }
  assert.equal(ui.tickLabel(-20000), "-2e4");
  assert.equal(ui.tickLabel(-800), "-800");
});

// ---- the Carlson explorer's phase axis and its q box (issue 30) ----------------------

test("Carlson's phase axis: fixed for q, so the flattening shows as n grows", () => {
  const { state } = V.carlson;
  const [lo, hi] = carlsonUi.phaseScale(state.table, state.n_freq, 1, 2, 1, 4);
  const curve = (n) => Array.from(carlsonUi.compute({ ...state, q: 0.5, n }).phaseDeg);
  for (let n = 1; n <= 4; n++) {  // every curve of the slider fits, and 0 and q*90
    const ys = curve(n);
    assert.ok(lo <= Math.min(0, ...ys) && Math.max(45, ...ys) <= hi, `n = ${n}: [${lo}, ${hi}]`);
  }
  // the ends are whole degrees, at most 3 % of the span plus a degree beyond the curves
  assert.ok(Number.isInteger(lo) && Number.isInteger(hi), `[${lo}, ${hi}]`);
  const all = [1, 2, 3, 4].flatMap(curve);
  const span = Math.max(45, ...all) - Math.min(0, ...all);
  assert.ok(Math.min(0, ...all) - lo <= 0.03 * span + 1 && hi - Math.max(45, ...all) <= 0.03 * span + 1);
  // one step leaves 1 rad/s at 2 atan(1/2) = 53.13 deg, so the axis reaches above it; on
  // it, four steps vary by a few per cent of the axis, one step by more than half of it:
  // what the old autoscaled axis (45 to 46.6 deg at n = 4) hid
  assert.ok(hi >= 53.13);
  const spread = (ys) => Math.max(...ys) - Math.min(...ys);
  assert.ok(spread(curve(4)) / (hi - lo) < 0.05, `n = 4 spreads ${spread(curve(4))} deg`);
  assert.ok(spread(curve(1)) / (hi - lo) > 0.5, `n = 1 spreads ${spread(curve(1))} deg`);
  // a negative order: the axis lies below zero
  const [nlo, nhi] = carlsonUi.phaseScale(state.table, state.n_freq, 2, 3, -1, 4);
  assert.ok(nlo <= -60 && nhi >= 0 && nhi < 10, `[${nlo}, ${nhi}]`);
});

test("Carlson's q box: off-grid values are snapped with a message, its own displayed value is not", () => {
  const grid = [[-1, 5, 6], [-1, 1, 2], [1, 1, 2], [1, 4, 5], [1, 5, 6]];
  const q = (i) => (grid[i][0] * grid[i][1]) / grid[i][2];
  // 0.833333 is what the box shows for 5/6: it is 5/6, nothing to say
  assert.deepEqual(carlsonUi.typedQ(grid, 0.833333, 0.833333, 6), { index: 4, message: "" });
  assert.equal(q(4), 5 / 6);
  // 0.83 is not: snapped to the nearest fraction, and said so with the fraction
  assert.deepEqual(carlsonUi.typedQ(grid, 0.83, 0.83, 6), { index: 4,
    message: "q = 0.83 is not on the grid of fractions m/p (p <= 6); using the nearest, 5/6 = 0.8333" });
  assert.match(carlsonUi.typedQ(grid, -0.4, -0.4, 6).message, /using the nearest, -1\/2 = -0\.5$/);
  // a slider move (no typed value) and an exact grid value say nothing
  assert.equal(carlsonUi.typedQ(grid, 0.8, undefined, 6).message, "");
  assert.equal(carlsonUi.typedQ(grid, 0.5, 0.5, 6).message, "");
});

test("the loop explorer's printed note states the values its static figure is drawn at", () => {
  const stages = [{ q: 0.33, a: 0 }, { q: -0.8, a: 5.8 }, { q: -0.99, a: 58 }];
  assert.equal(loopUi.drawnAt({ K: 352.61728, n_stages: 3, stages, realisation: "exact" }),
    "K = 352.6, 3 stages (q1 = 0.33, a1 = 0; q2 = -0.8, a2 = 5.8; q3 = -0.99, a3 = 58), exact fractional shaper");
  // only the stages in use, in the singular for one
  assert.equal(loopUi.drawnAt({ K: 1, n_stages: 1, stages, realisation: "first-order" }),
    "K = 1, 1 stage (q1 = 0.33, a1 = 0), first-order shaper");
});
