// The GainExplorer's in-page simulation (simulate.js on linalg.js) against
// fotools.closed_loop_step, on the vectors that tests/test_gain_widget.py generates
// (tests/data/gain_vectors.json), and its readout texts (gain.js).
// Run: node --test tests/js/gain.test.mjs
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import * as gain from "../../src/fotools/widgets/gain.js";
import * as la from "../../src/fotools/widgets/linalg.js";
import * as sim from "../../src/fotools/widgets/simulate.js";

const V = JSON.parse(readFileSync(new URL("../data/gain_vectors.json", import.meta.url)));
const TOL = 1e-9; // |JS - fotools| <= TOL * max(1, |fotools|)

function close(actual, expected, what, tol = TOL) {
  const err = Math.abs(actual - expected);
  assert.ok(err <= tol * Math.max(1, Math.abs(expected)), `${what}: got ${actual}, fotools ${expected} (diff ${err})`);
}

test("expm against scipy.linalg.expm (1-norms from 0.01 to 60, and the DC-motor closed loop)", () => {
  for (const c of V.expm) {
    const E = la.expm(Float64Array.from(c.A), c.n);
    let scale = 0;
    for (const v of c.expm) scale = Math.max(scale, Math.abs(v));
    c.expm.forEach((v, i) => close(E[i] / scale, v / scale, `expm n=${c.n} [${i}]`, 1e-12));
  }
});

for (const [name, ex] of Object.entries(V.explorers)) {
  const loops = ex.state.loops.map(sim.prepare);
  test(`${name}: step responses, both limits, to 1e-9 (fotools.closed_loop_step)`, () => {
    let compared = 0;
    for (const row of ex.responses) {
      const res = sim.compute(ex.state, loops, row.rel);
      row.loops.forEach((ref, i) => {
        const what = `${name} ${loops[i].label} at ${row.rel} K_n`;
        assert.equal(res[i].stable, ref.stable, `${what}: stability`);
        if (!ref.stable) {
          assert.equal(res[i].y, null, `${what}: an unstable response must not be drawn`);
          return;
        }
        assert.equal(res[i].y.length, ex.state.n_steps + 1);
        ref.index.forEach((k, j) => {
          close(res[i].y[k], ref.y[j], `${what} y[${k}]`);
          close(res[i].yLeft[k], ref.y_left[j], `${what} y_left[${k}]`);
        });
        compared += ref.index.length;
      });
    }
    assert.ok(compared > 100);
  });
  test(`${name}: overshoot at each gain (fotools.overshoot_spread), to 1e-7 points`, () => {
    for (const row of ex.responses) {
      const res = sim.compute(ex.state, loops, row.rel);
      row.loops.forEach((ref, i) => {
        if (ref.stable) close(res[i].overshoot, ref.overshoot_pct, `${name} ${loops[i].label} at ${row.rel}`, 1e-9);
        else assert.ok(Number.isNaN(res[i].overshoot) && ref.overshoot_pct === null);
      });
    }
  });
}

test("unstable part of the range, in words", () => {
  const pid = V.explorers.foptd.state.loops[0];
  const text = gain.unstableText(pid, 0.5, 2.0);
  assert.match(text, /^unstable for K\/K_n in \(1\.679, 2\]$/);
  assert.equal(gain.unstableText(V.explorers.foptd.state.loops[1], 0.5, 2.0), "");
  const edge = pid.stable_intervals[0][1];
  assert.ok(sim.isStable(pid, edge) && !sim.isStable(pid, edge * (1 + 1e-9)));
});
