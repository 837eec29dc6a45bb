// Accessibility helpers of the explorers (src/fotools/widgets/ui.js, gain.js), against
// WCAG 2.1's own definitions. Run: node --test tests/js/ui.test.mjs
import { test } from "node:test";
import assert from "node:assert/strict";
import * as ui from "../../src/fotools/widgets/ui.js";
import * as gain from "../../src/fotools/widgets/gain.js";

test("contrast: WCAG 2.1 reference values", () => {
  // black on white is 21:1 by definition; #777777 on white is the textbook 4.48:1
  assert.equal(ui.contrast("#000000", "#ffffff"), 21);
  assert.ok(Math.abs(ui.contrast("#777777", "#ffffff") - 4.48) < 0.005);
  // the audit's failing legend colours (issue 17): 2.62:1 and 3.4:1 on white
  assert.ok(Math.abs(ui.contrast("#77aa99", "#ffffff") - 2.62) < 0.01);
  assert.ok(Math.abs(ui.contrast("#2ca02c", "#ffffff") - 3.4) < 0.05);
});

test("every line colour reads as text (4.5:1) on every background; band edges as graphics (3:1)", () => {
  for (const bg of ui.BACKGROUNDS) {
    for (const c of ui.COLORS) assert.ok(ui.contrast(c, bg) >= 4.5, `${c} on ${bg}: ${ui.contrast(c, bg)}`);
    assert.ok(ui.contrast(ui.BAND_EDGE, bg) >= 3, `band edge on ${bg}`);
  }
});

test("log sliders land on their round ends", () => {
  // the loop explorer's a slider: position log10(1 + a), a in [0, 2]; a browser's last
  // position is 0.477 (whole steps of 0.001), which used to give a = 1.9992
  const a = { min: 0, max: 2, step: 0.001, toSlider: (v) => Math.log10(1 + v), fromSlider: (x) => 10 ** x - 1 };
  assert.equal(a.fromSlider(0.477).toFixed(4), "1.9992");
  assert.equal(ui.positionValue(0.477, a), 2);
  assert.equal(ui.positionValue(0, a), 0);
  assert.equal(ui.positionValue(0.3, a), 10 ** 0.3 - 1);  // inside: the plain mapping
  // a K slider in [0.1, 1000]: log10 ends are whole steps, so the last position is the end
  const K = { min: 0.1, max: 1000, step: 0.001, toSlider: Math.log10, fromSlider: (x) => 10 ** x };
  assert.equal(ui.positionValue(3, K), 1000);
  assert.equal(ui.positionValue(-1, K), 0.1);
  assert.equal(ui.positionValue(2.999, K), 10 ** 2.999);
});

test("valueText: the value and its unit, not the slider position", () => {
  assert.equal(ui.valueText(352.6, "", 4), "352.6");
  assert.equal(ui.valueText(3, "steps", 1), "3 steps");
});

test("fitWidth: a plot never draws wider than its container, nor narrower than 300", () => {
  assert.equal(ui.fitWidth({ clientWidth: 350 }, 560), 350);
  assert.equal(ui.fitWidth({ clientWidth: 900 }, 560), 560);
  assert.equal(ui.fitWidth({ clientWidth: 200 }, 560), 300);
});

test("plotHorizon: 1.5 times the settling time (2 %), rounded up, at most the simulation", () => {
  const dt = 0.01;
  const n = 10000;  // 100 s
  // a first-order lag y = 1 - exp(-t): |y - 1| <= 0.02 from t = ln 50 = 3.912 s
  const y = Array.from({ length: n + 1 }, (_, k) => 1 - Math.exp(-k * dt));
  const h = gain.plotHorizon([y], dt, n * dt);
  assert.equal(h, 10);  // 1.5 * 3.91 = 5.87 -> 10 (nice steps 1, 2, 2.5, 5, 10)
  const slow = Array.from({ length: n + 1 }, (_, k) => 1 - Math.exp(-k * dt / 6));  // settles at 23.5 s
  assert.equal(gain.plotHorizon([y, slow], dt, n * dt), 50);
  const never = Array.from({ length: n + 1 }, (_, k) => Math.sin(k * dt));
  assert.equal(gain.plotHorizon([y, never], dt, n * dt), n * dt);
  assert.equal(gain.plotHorizon([null], dt, 7), 7);
});
