// The widgets' JS math against fotools, on the vectors that tests/test_widgets.py
// generates from fotools (tests/data/widget_vectors.json). Run: node --test tests/js/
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

test("alpha, q and the first-order band (eq. 4-8)", () => {
  for (const v of V.first_order) {
    close(fm.alphaFromQ(v.q), v.alpha, `alpha(${v.q})`);
    close(fm.qFromAlpha(v.alpha), v.q, `q(${v.alpha})`);
    const band = fm.validBand(v.q);
    close(band[0], v.band[0], "band low");
    close(band[1], v.band[1], "band high");
  }
});

test("exact K (jw + a)^q (fotools.fractional_response)", () => {
  for (const v of V.fractional) {
    v.omega.forEach((w, i) => closeC(fm.fractionalAt(v.q, v.a, v.K, w), v.value[i], `q=${v.q} w=${w}`));
  }
});

test("Carlson's approximant, pointwise iteration (fotools.carlson_response)", () => {
  for (const v of V.carlson) {
    assert.equal(fm.carlsonOrder(v.m, v.p, v.n), v.order);
    v.omega.forEach((w, i) => {
      const r = fm.carlsonAt(v.m, v.p, v.n, w, v.sign);
      const what = `${v.sign * v.m}/${v.p} n=${v.n} w=${w}`;
      closeC(r.value, v.value[i], what);
      close(r.phaseRad, v.phase_rad[i], `${what} phase`);
    });
  }
});

test("first-order shapers: coefficients (eq. 9, 11) and closed-form peaks (eq. 10, 12, 13)", () => {
  for (const v of V.shapers) {
    const tf = v.form === "offset" ? fm.offsetShaperTf(v.alpha, v.a, v.K) : fm.shiftedShaperTf(v.alpha, v.a, v.K);
    // compare the normalised sections (fotools may scale numerator and denominator together)
    const norm = (c, d) => c.map((x) => x / d[1]);
    norm(tf.num, tf.den).forEach((x, i) => close(x, norm(v.num, v.den)[i], `${v.form} num[${i}]`));
    norm(tf.den, tf.den).forEach((x, i) => close(x, norm(v.den, v.den)[i], `${v.form} den[${i}]`));
    const peak = v.form === "offset" ? fm.offsetPeak(v.alpha, v.a) : fm.shiftedPeak(v.alpha, v.a);
    // against the numerical extremum of the fotools realisation ...
    close(peak.omega, v.peak.omega, `${v.form} q=${v.q} a=${v.a} peak frequency`);
    close(peak.phaseRad, v.peak.phase_rad, `${v.form} q=${v.q} a=${v.a} peak phase`);
    // ... and against fotools.shapers' closed forms
    close(peak.omega, v.closed_form.omega, `${v.form} q=${v.q} a=${v.a} closed-form frequency`);
    close(peak.phaseRad, v.closed_form.phase_rad, `${v.form} q=${v.q} a=${v.a} closed-form phase`);
  }
});

test("open loops: response, continuous phase, log-derivative (fotools.ExactLoop)", () => {
  for (const [name, v] of Object.entries(V.loops)) {
    const loop = fm.makeLoop(loopUi.loopSpec(v.state));
    v.omega.forEach((w, i) => {
      closeC(fm.loopAt(loop, w), v.value[i], `${name} L(j${w})`);
      close(fm.loopPhase(loop, w), v.phase_rad[i], `${name} phase(${w})`);
      closeC(fm.loopLogDerivative(loop, w), v.log_derivative[i], `${name} dlnL/dlnw(${w})`, 1e-8);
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
    if (v.state.delay > 0) assert.ok(Math.min(...r.phaseDeg) > -900, `${name}: phase axis readable`);
  }
});

test("Carlson band: the live band is the static figure's (CarlsonExplorer.band)", () => {
  for (const v of V.carlson_bands) {
    const band = fm.carlsonBand(v.m, v.p, v.n, v.sign, v.tol_deg, v.omega_range[0], v.omega_range[1]);
    const what = `${v.sign * v.m}/${v.p} n=${v.n} tol=${v.tol_deg}`;
    if (v.band[0] === null) {
      assert.ok(band.every(Number.isNaN), `${what}: no band`);
      continue;
    }
    close(band[0], v.band[0], `${what} low`);
    close(band[1], v.band[1], `${what} high`);
  }
});

test("polynomial roots: closed forms and Durand-Kerner", () => {
  const roots = fm.polyRoots([1, -6, 11, -6]).map((r) => r[0]).sort((a, b) => a - b);
  [1, 2, 3].forEach((x, i) => close(roots[i], x, `root ${x}`, 1e-12));
  const withZero = fm.polyRoots([1, 3, 2, 0]);
  assert.deepEqual(withZero[0], [0, 0]);
  const cplx = fm.polyRoots([1, 0, 4]);
  close(Math.abs(cplx[0][1]), 2, "imaginary root");
});

test("Carlson band: the phase error equals the tolerance at both edges", () => {
  for (const [m, p, n, sign] of [[1, 2, 2, 1], [2, 3, 3, 1], [1, 3, 2, -1]]) {
    const [lo, hi] = fm.carlsonBand(m, p, n, sign, 1.0, 1e-3, 1e3);
    const exact = (sign * m * 90) / p;
    for (const w of [lo, hi]) {
      const err = Math.abs((fm.carlsonAt(m, p, n, w, sign).phaseRad * 180) / Math.PI - exact);
      close(err, 1.0, `band edge ${w} of ${m}/${p}, n=${n}`, 1e-8);
    }
    assert.ok(lo < 1 && hi > 1);
  }
});

test("explorer compute() functions follow the state", () => {
  const grid = [[-1, 1, 2], [1, 1, 3], [1, 1, 2]];
  const c = carlsonUi.compute({ grid, q: 0.49, n: 3, omega_range: [1e-3, 1e3], n_freq: 100, tol_deg: 1 });
  assert.equal(c.q, 0.5);
  assert.equal(c.order, 13);
  close(c.phaseAt1Deg, (fm.carlsonAt(1, 2, 3, 1).phaseRad * 180) / Math.PI, "phase at 1");
  for (const v of V.shapers) {
    const s = shaperUi.compute({ q: v.q, a: v.a, K: v.K, form: v.form, omega_range: [1e-3, 1e3], n_freq: 400 });
    close(s.peakOmega, v.peak.omega, `${v.form} peak`);
    // the drawn curve's own maximum (golden-section search) agrees with the closed form
    close(s.curve.omega, v.peak.omega, `${v.form} q=${v.q} a=${v.a} curve peak`, 1e-6);
  }
});

test("deg: radians to degrees", () => {
  assert.equal(fm.deg(Math.PI), 180);
  assert.equal(fm.deg(-Math.PI / 2), -90);
  assert.equal(fm.deg(Math.atan(1)), 45);
});

test("Carlson band: none where even 1 rad/s misses the tolerance (first order, q = 1/2)", () => {
  // one step gives 2 atan(1/2) = 53.13 deg at 1 rad/s against the exact 45 deg
  assert.ok(fm.carlsonBand(1, 2, 1, 1, 1.0, 1e-3, 1e3).every(Number.isNaN));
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
  const omega = fm.logspace(1e-3, 1e3, 400);
  const [lo, hi] = carlsonUi.phaseScale(1, 2, 1, 4, omega);
  const curve = (n) => Array.from(omega, (w) => fm.deg(fm.carlsonAt(1, 2, n, w).phaseRad));
  for (let n = 1; n <= 4; n++) {  // every curve of the slider fits, and 0 and q*90
    const ys = curve(n);
    assert.ok(lo <= Math.min(0, ...ys) && Math.max(45, ...ys) <= hi, `n = ${n}: [${lo}, ${hi}]`);
  }
  // the ends are whole degrees, at most 3 % of the span plus a degree beyond the curves
  assert.ok(Number.isInteger(lo) && Number.isInteger(hi), `[${lo}, ${hi}]`);
  const all = [1, 2, 3, 4].flatMap(curve);
  const span = Math.max(45, ...all) - Math.min(0, ...all);
  assert.ok(Math.min(0, ...all) - lo <= 0.03 * span + 1 && hi - Math.max(45, ...all) <= 0.03 * span + 1);
  // one step leaves 1 rad/s at 2 atan(1/2) = 53.13 deg (see the band test), so the axis
  // reaches above it; on it, four steps vary by a few per cent of the axis, one step by
  // more than half of it: what the old autoscaled axis (45 to 46.6 deg at n = 4) hid
  assert.ok(hi >= 53.13);
  const spread = (ys) => Math.max(...ys) - Math.min(...ys);
  assert.ok(spread(curve(4)) / (hi - lo) < 0.05, `n = 4 spreads ${spread(curve(4))} deg`);
  assert.ok(spread(curve(1)) / (hi - lo) > 0.5, `n = 1 spreads ${spread(curve(1))} deg`);
  // a negative order: the axis lies below zero
  const [nlo, nhi] = carlsonUi.phaseScale(2, 3, -1, 4, omega);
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
