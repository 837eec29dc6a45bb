// Accessibility helpers of the explorers (src/fotools/widgets/ui.js, gain.js), against
// WCAG 2.1's own definitions (its contrast formula is here: the page never needs it),
// and the one plot builder, ui.makePlot. Run: node --test tests/js/ui.test.mjs
import { test } from "node:test";
import assert from "node:assert/strict";
import * as ui from "../../src/fotools/widgets/ui.js";
import * as gain from "../../src/fotools/widgets/gain.js";

/** WCAG 2.1 relative luminance of a #rrggbb colour. */
function luminance(hex) {
  const c = [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16) / 255)
    .map((v) => (v <= 0.04045 ? v / 12.92 : Math.pow((v + 0.055) / 1.055, 2.4)));
  return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}

/** WCAG 2.1 contrast ratio of two #rrggbb colours (1 to 21). */
function contrast(a, b) {
  const [hi, lo] = [luminance(a), luminance(b)].sort((x, y) => y - x);
  return (hi + 0.05) / (lo + 0.05);
}

test("contrast: WCAG 2.1 reference values", () => {
  // black on white is 21:1 by definition; #777777 on white is the textbook 4.48:1
  assert.equal(contrast("#000000", "#ffffff"), 21);
  assert.ok(Math.abs(contrast("#777777", "#ffffff") - 4.48) < 0.005);
  // the audit's failing legend colours (issue 17): 2.62:1 and 3.4:1 on white
  assert.ok(Math.abs(contrast("#77aa99", "#ffffff") - 2.62) < 0.01);
  assert.ok(Math.abs(contrast("#2ca02c", "#ffffff") - 3.4) < 0.05);
});

test("every line colour reads as text (4.5:1) on every background; band edges as graphics (3:1)", () => {
  for (const bg of ui.BACKGROUNDS) {
    for (const c of ui.COLORS) assert.ok(contrast(c, bg) >= 4.5, `${c} on ${bg}: ${contrast(c, bg)}`);
    assert.ok(contrast(ui.BAND_EDGE, bg) >= 3, `band edge on ${bg}`);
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

test("plotHorizon: the settling time (2 %) plus 10 %, rounded up to whole tick steps, at most the simulation", () => {
  const dt = 0.01;
  const n = 10000;  // 100 s
  // a first-order lag y = 1 - exp(-t): |y - 1| <= 0.02 from t = ln 50 = 3.912 s; its last
  // sample outside the band is at 3.91 s: 1.1 * 3.91 = 4.30, a quarter of it 1.08 -> tick
  // step 2, so 6 s (three steps)
  const y = Array.from({ length: n + 1 }, (_, k) => 1 - Math.exp(-k * dt));
  const h = gain.plotHorizon([y], dt, n * dt);
  assert.equal(h, 6);
  // the slowest response sets the axis: 1 - exp(-t/6) settles at 6 ln 50 = 23.47 s;
  // 1.1 * 23.47 = 25.8, step 10, so 30 s (the rule used to give 50 s here: 1.5 * 23.47
  // rounded up to a nice number)
  const slow = Array.from({ length: n + 1 }, (_, k) => 1 - Math.exp(-k * dt / 6));
  assert.equal(gain.plotHorizon([y, slow], dt, n * dt), 30);
  assert.equal(gain.plotHorizon([y, slow], dt, 28), 28);  // never beyond the simulation
  const never = Array.from({ length: n + 1 }, (_, k) => Math.sin(k * dt));
  assert.equal(gain.plotHorizon([y, never], dt, n * dt), n * dt);
  assert.equal(gain.plotHorizon([null], dt, 7), 7);
});

// ---- the one plot builder, against a minimal stand-in for the DOM ---------------------

class FakeNode {
  constructor(tag) {
    Object.assign(this, { tag, children: [], attrs: {}, style: {}, textContent: "" });
  }
  setAttribute(k, v) { this.attrs[k] = String(v); }
  getAttribute(k) { return k in this.attrs ? this.attrs[k] : null; }
  appendChild(c) { this.children.push(c); return c; }
  append(...cs) { this.children.push(...cs); }
  replaceChildren() { this.children = []; }
}
globalThis.document = { createElementNS: (_ns, tag) => new FakeNode(tag), createElement: (tag) => new FakeNode(tag) };
const all = (node) => [node, ...node.children.flatMap(all)];
const layer = (svg, name) => svg.children.find((c) => c.attrs.class === `fo-${name}`);
const texts = (node) => node.children.filter((c) => c.tag === "text");

test("niceAbove: the smallest nice number at or above v", () => {
  assert.equal(ui.niceAbove(0.3), 0.5);
  assert.equal(ui.niceAbove(5), 5);
  assert.equal(ui.niceAbove(5.87, [1, 2, 2.5, 5, 10]), 10);
  assert.equal(ui.niceAbove(2.2, [1, 2, 2.5, 5, 10]), 2.5);
  assert.equal(ui.niceAbove(0.0031), 0.005);
});

test("makePlot on a linear time axis: the shown range fills the axes, fixed y-limits", () => {
  const parent = new FakeNode("div");
  parent.clientWidth = 900;  // wider than the plot: drawn at its natural 560
  const dt = 0.01;
  const t = Array.from({ length: 3001 }, (_, k) => k * dt);  // 30 s simulated, 10 s shown
  const plot = ui.makePlot(parent, { x: t, xscale: "linear", xlim: [0, 10], ylim: [0, 1.5], height: 260,
    cls: "fo-steps", xlabel: "t (s)", ylabel: "output y(t), unit step", label: "closed-loop step responses",
    note: { cls: "fo-unstable-note", color: ui.COLORS[1] } });
  const svg = plot.svg;
  assert.equal(parent.children[0], svg);
  assert.equal(svg.attrs.role, "img");
  assert.equal(svg.attrs["aria-label"], "closed-loop step responses");
  assert.equal(svg.attrs.viewBox, "0 0 560 260");
  assert.match(svg.attrs.class, /\bfo-plot\b.*\bfo-steps\b/);
  // axes: left edge at AXIS.left, right edge 12 in; plot height 260 - 10 - 36
  const [L, R, T, B] = [ui.AXIS.left, 548, 10, 224];
  const X = (v) => L + (v / 10) * (R - L);
  const Y = (v) => T + ((1.5 - v) / 1.5) * (B - T);
  const axes = layer(svg, "axes");
  const xt = texts(axes).filter((e) => e.attrs.y === String(B + 14));
  assert.deepEqual(xt.map((e) => e.textContent), ["0", "2", "4", "6", "8", "10"]);
  xt.forEach((e, i) => assert.ok(Math.abs(+e.attrs.x - X(2 * i)) < 1e-9, e.textContent));
  assert.deepEqual(texts(axes).filter((e) => !xt.includes(e)).map((e) => [e.textContent, e.attrs.class]),
    [["t (s)", undefined], ["output y(t), unit step", "fo-ytitle"]]);
  plot.draw({
    series: [{ y: t.map((v) => 1 - Math.exp(-v)), color: ui.COLORS[0], key: "main-0", width: 2, opacity: 1 },
      { y: null, color: ui.COLORS[2], key: "main-1" }, { y: t.map(() => 0.5), width: 1, opacity: 0.3 }],
    hlines: [[1, "#666", "2 3"], [7, "#666"]], note: "unshaped: unstable at this gain, not drawn",
  });
  const grid = layer(svg, "grid");
  const yt = texts(grid);
  assert.deepEqual(yt.map((e) => e.textContent), ["0", "0.5", "1", "1.5"]);
  assert.ok(yt.every((e) => e.attrs.class === "fo-ytick"));
  yt.forEach((e) => assert.ok(Math.abs(+e.attrs.y - 4 - Y(+e.textContent)) < 1e-9));
  // the reference line at y = 1 (the one at 7 lies outside the y-limits: not drawn)
  const ref = grid.children.filter((e) => e.attrs["stroke-dasharray"]);
  assert.equal(ref.length, 1);
  assert.ok(Math.abs(+ref[0].attrs.y1 - Y(1)) < 1e-9 && ref[0].attrs.y1 === ref[0].attrs.y2);
  assert.deepEqual([ref[0].attrs.x1, ref[0].attrs.x2], [String(L), String(R)]);
  const [p0, p1, p2] = layer(svg, "lines").children;
  assert.equal(p0.attrs.class, "fo-line fo-line-main-0");
  assert.deepEqual([p0.attrs.stroke, p0.attrs["stroke-width"], p0.attrs.opacity], [ui.COLORS[0], "2", "1"]);
  assert.ok(p0.attrs.d.startsWith(`M${L.toFixed(2)},${B.toFixed(2)}L`));
  const at10 = `L${X(10).toFixed(2)},${Y(1 - Math.exp(-10)).toFixed(2)}`;  // t = 10 s, the right edge
  assert.ok(p0.attrs.d.includes(at10), at10);
  // the samples up to t = 10 s and the one after it (the clip hides its part), none later;
  // 1002 samples on a 482-unit axis: a few points per unit column, not every sample
  const pts = p0.attrs.d.split(/[ML]/).length - 1;
  assert.ok(pts >= 482 && pts <= 4 * 483, `${pts} points`);
  assert.ok(p0.attrs.d.endsWith(`L${X(10.01).toFixed(2)},${Y(1 - Math.exp(-10.01)).toFixed(2)}`));
  assert.equal(p1.attrs.d, "");
  assert.equal(p1.attrs.class, "fo-line fo-line-main-1");
  assert.deepEqual([p2.attrs.class, p2.attrs["stroke-width"], p2.attrs.opacity], ["fo-line fo-line-2", "1", "0.3"]);
  // lines and marks are clipped to the axes; the note sits in the top right corner
  const clip = svg.children.find((c) => c.tag === "clipPath");
  for (const name of ["lines", "marks"]) assert.equal(layer(svg, name).attrs["clip-path"], `url(#${clip.attrs.id})`);
  const note = all(svg).find((e) => e.attrs.class === "fo-unstable-note");
  assert.equal(note.textContent, "unshaped: unstable at this gain, not drawn");
  assert.deepEqual([note.attrs.fill, note.attrs.x, note.attrs["text-anchor"]], [ui.COLORS[1], String(R - 6), "end"]);
  plot.draw({ series: [] });
  assert.equal(note.textContent, "");
  assert.ok(layer(svg, "lines").children.every((p) => p.attrs.d === ""));
});

test("makePlot on a log axis: decade ticks, autoscaled y, the y label is the plot's name", () => {
  const parent = new FakeNode("div");
  parent.clientWidth = 900;
  const w = [0.1, 0.3, 1, 3, 10];
  const plot = ui.makePlot(parent, { x: w, xlabel: "omega (rad/s)", ylabel: "phase (deg)", cls: "fo-phase" });
  assert.equal(plot.svg.attrs["aria-label"], "phase (deg)");
  const xt = texts(layer(plot.svg, "axes")).filter((e) => e.attrs.y === String(220 - 36 + 14));
  assert.deepEqual(xt.map((e) => e.textContent), ["1e-1", "1e0", "1e1"]);
  assert.deepEqual(xt.map((e) => +e.attrs.x), [ui.AXIS.left, (ui.AXIS.left + 548) / 2, 548]);
  assert.ok(!all(plot.svg).some((e) => e.attrs.class === "fo-unstable-note"));
  plot.draw({ series: [{ y: [-10, -20, -45, -70, -80] }], vlines: [[1, "#555"], [100, "#555"]] });
  const yt = texts(layer(plot.svg, "grid")).map((e) => +e.textContent);
  assert.ok(yt[0] >= -80 - 0.06 * 70 && yt[yt.length - 1] <= -10 + 0.06 * 70);  // padded 6 %
  const marks = layer(plot.svg, "marks").children;
  assert.equal(marks.length, 1);  // the line at 100 rad/s is off the axis
  assert.equal(+marks[0].attrs.x1, (ui.AXIS.left + 548) / 2);
});

test("kernelFor: the kernel's numbers only for the state they were computed for", () => {
  const traits = { kernel: { state: { q: 0.5, n: 2 }, phase_at_1_deg: 45.2 } };
  const model = { get: (k) => traits[k] };
  assert.equal(ui.kernelFor(model, { q: 0.5, n: 2 }).phase_at_1_deg, 45.2);
  assert.equal(ui.kernelFor(model, { q: 0.5, n: 3 }), null);
  assert.equal(ui.kernelFor(model, { q: 0.5 }), null);
  traits.kernel = {};
  assert.equal(ui.kernelFor(model, { q: 0.5, n: 2 }), null);
  traits.kernel = null;
  assert.equal(ui.kernelFor(model, { q: 0.5, n: 2 }), null);
});

test("save: sets the trait, then sends it to the kernel", () => {
  const calls = [];
  const model = { set: (k, v) => calls.push(["set", k, v]), save_changes: () => calls.push(["save"]) };
  ui.save(model, "K", 1.25);
  assert.deepEqual(calls, [["set", "K", 1.25], ["save"]]);
});

test("makePlot keeps a path whose data and y-limits did not change, and redraws it when they do", () => {
  const parent = new FakeNode("div");
  parent.clientWidth = 900;
  const t = Array.from({ length: 101 }, (_, k) => k * 0.1);
  const faint = t.map((v) => 1 - Math.exp(-v / 2));
  const plot = ui.makePlot(parent, { x: t, xscale: "linear", ylim: [0, 1.5], ylabel: "y", xlabel: "t" });
  const draw = (main, ylim) => plot.draw({ series: [{ y: faint, width: 1 }, { y: main }], ylim });
  draw(t.map((v) => 1 - Math.exp(-v)));
  const [pFaint, pMain] = layer(plot.svg, "lines").children;
  const first = pFaint.attrs.d;
  pFaint.attrs.d = "kept";                 // a redraw with the same array must not touch it
  pMain.attrs.d = "kept";
  draw(t.map((v) => 1 - Math.exp(-2 * v)));
  assert.equal(pFaint.attrs.d, "kept");
  assert.notEqual(pMain.attrs.d, "kept");  // a new array is drawn
  draw(t.map((v) => 1 - Math.exp(-2 * v)), [0, 3]);  // new y-limits: every path is redrawn
  assert.notEqual(pFaint.attrs.d, "kept");
  assert.notEqual(pFaint.attrs.d, first);
  draw(t.map((v) => 1 - Math.exp(-2 * v)));
  assert.equal(pFaint.attrs.d, first);
});

test("vlines: dashed by default, or with the dash pattern they give (the Carlson corners are dotted)", () => {
  const parent = new FakeNode("div");
  parent.clientWidth = 900;
  const plot = ui.makePlot(parent, { x: [0.1, 1, 10], xlabel: "w", ylabel: "phase" });
  plot.draw({ series: [{ y: [0, 1, 2] }], vlines: [[0.5, "#555"], [2, "#666", "1.5 3"]] });
  const marks = layer(plot.svg, "marks").children;
  assert.deepEqual(marks.map((m) => m.attrs["stroke-dasharray"]), ["3 3", "1.5 3"]);
});

test("pathData: dense samples keep each column's first, lowest, highest and last point", () => {
  // 20,001 samples of a fast oscillation on a 100-unit axis: 200 samples per column
  const n = 20001;
  const x = Array.from({ length: n }, (_, i) => i / (n - 1));
  const y = x.map((v) => Math.sin(2 * Math.PI * 317 * v) + (v > 0.5 ? 3 : 0));
  y[7000] = NaN;  // a gap breaks the line
  const sx = (v) => 100 * v;
  const sy = (v) => 50 - 10 * v;
  const d = ui.pathData(x, y, sx, sy);
  const pts = [...d.matchAll(/([ML])(-?[\d.]+),(-?[\d.]+)/g)].map((m) => [m[1], +m[2], +m[3]]);
  assert.ok(pts.length <= 4 * 101 + 4, `${pts.length} points`);
  assert.equal(pts.filter((p) => p[0] === "M").length, 2);  // one break, at the gap
  // every column's lowest and highest sample (the first of equals) is a point of the path
  const drawn = new Set(pts.map((p) => `${p[1].toFixed(2)},${p[2].toFixed(2)}`));
  const at = (i) => `${sx(x[i]).toFixed(2)},${sy(y[i]).toFixed(2)}`;
  const cols = new Map();
  for (let i = 0; i < n; i++) {
    if (!Number.isFinite(y[i])) continue;
    const c = Math.floor(sx(x[i]));
    const e = cols.get(c) || { lo: i, hi: i };
    if (y[i] < y[e.lo]) e.lo = i;
    if (y[i] > y[e.hi]) e.hi = i;
    cols.set(c, e);
  }
  assert.equal(cols.size, 101);
  for (const [c, e] of cols) assert.ok(drawn.has(at(e.lo)) && drawn.has(at(e.hi)), `column ${c}`);
  assert.deepEqual(pts[0].slice(1), [0, 50]);
  assert.deepEqual(pts[pts.length - 1].slice(1), [100, +sy(y[n - 1]).toFixed(2)]);
  // sparse samples are drawn one by one
  assert.equal(ui.pathData([0, 1, 2], [1, 2, 3], (v) => 10 * v, (v) => v), "M0.00,1.00L10.00,2.00L20.00,3.00");
});
