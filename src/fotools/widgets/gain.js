// gain.js: front end of fotools.widgets.GainExplorer (chapters 6 and 7).
// A slider for the loop gain K (relative to each loop's nominal K_n), the
// closed-loop step responses of the unshaped and the shaped loop at K, faint
// traces at the ends of the range, and the overshoot of each loop.
//
// This module is the widget and its drawing. The responses come from simulate.js
// (fotools.closed_loop_step, line for line), which builds on linalg.js; the step
// plot is ui.js's makePlot on a linear time axis, as every explorer's plot is.
// Stability comes from Python (the same test as closed_loop_step), as the
// intervals of stable K/K_n.
import * as ui from "./ui.js";
import { compute, prepare } from "./simulate.js";

/** Colours of the unshaped and the shaped loop (red marks instability). */
export const LOOP_COLORS = [ui.COLORS[0], ui.COLORS[2]];
const UNSTABLE = ui.COLORS[1];

/** Text for the unstable part of the range, e.g. "unstable for K/K_n in (1.75, 2]". */
export function unstableText(loop, lo, hi) {
  const iv = loop.stable_intervals;
  if (iv.length === 1 && iv[0][0] <= lo * (1 + 1e-12) && iv[0][1] >= hi * (1 - 1e-12)) return "";
  if (!iv.length) return "unstable over the whole range";
  const parts = [];
  let from = lo;
  for (const [a, b] of iv) {
    if (a > from * (1 + 1e-12)) parts.push(`${from === lo ? `[${lo}` : `(${ui.fmt(from, 4)}`}, ${ui.fmt(a, 4)})`);
    from = b;
  }
  if (from < hi * (1 - 1e-12)) parts.push(`(${ui.fmt(from, 4)}, ${hi}]`);
  return `unstable for K/K_n in ${parts.join(" and ")}`;
}

// ---- drawing --------------------------------------------------------------------

/** The time axis a step plot needs: the latest 2 % settling time of the responses ys
 * (sampled every dt s from t = 0; the first sample after which each stays within tol of
 * its final value 1, as fotools.step_metrics measures it), plus 10 %,
 * rounded up to a whole number of tick steps (a nice step of about a quarter of it), at
 * most tEnd. A response that never settles (or none at all) gives tEnd. The static figure
 * (GainExplorer.plot) ends its axis by the same rule. */
export function plotHorizon(ys, dt, tEnd, tol = 0.02) {
  let last = 0;
  for (const y of ys) {
    if (!y) continue;
    let k = y.length - 1;
    while (k > 0 && Number.isFinite(y[k]) && Math.abs(y[k] - 1) <= tol) k--;
    if (k === y.length - 1) return tEnd;
    last = Math.max(last, (k + 1) * dt);  // the first sample after which y stays in the band
  }
  if (!(last > 0)) return tEnd;
  const need = 1.1 * last;
  const step = ui.niceAbove(need / 4);
  return Math.min(Math.ceil(need / step - 1e-9) * step, tEnd);
}

/** A strip under the slider, on a log axis of K/K_n: each loop's stable gains in its
 * colour, unstable ones in red, and a mark at the current gain. */
function stabilityStrip(parent, loops, lo, hi) {
  const width = ui.fitWidth(parent, 560);
  const rows = 10 * loops.length;
  // room under the tick labels for the descender of "K_n"
  const svg = ui.svgBox(parent, width, rows + 20, { role: "img", class: "fo-stability",
    "aria-label": "gains at which each loop is stable" });
  const sx = (r) => 12 + ((Math.log(r) - Math.log(lo)) / (Math.log(hi) - Math.log(lo))) * (width - 24);
  loops.forEach((loop, i) => {
    const y = 2 + 10 * i;
    svg.appendChild(ui.svgEl("rect", { x: sx(lo), y, width: sx(hi) - sx(lo), height: 6, fill: UNSTABLE, class: "fo-unstable" }));
    for (const [a, b] of loop.stable_intervals) {
      svg.appendChild(ui.svgEl("rect", { x: sx(a), y, width: Math.max(sx(b) - sx(a), 0), height: 6, fill: LOOP_COLORS[i] }));
    }
  });
  for (const [r, anchor] of [[lo, "start"], [1, "middle"], [hi, "end"]]) {
    svg.appendChild(ui.svgEl("text", { x: sx(r), y: rows + 14, "text-anchor": anchor, "font-size": ui.AXIS.tickFont }, `${r} K_n`));
  }
  const mark = ui.svgEl("line", { y1: 0, y2: rows + 2, stroke: "#000", "stroke-width": 2, class: "fo-gain-mark" });
  svg.appendChild(mark);
  return { svg, mark: (rel) => { mark.setAttribute("x1", sx(rel)); mark.setAttribute("x2", sx(rel)); } };
}

function render({ model, el }) {
  const root = ui.frame(el, "Loop gain: step responses of the unshaped and the shaped loop");
  const lim = model.get("limits");
  const pin = ui.pinned(root);  // the step plot and its legend: in view while K moves
  const say = ui.messages(pin, model);
  const sim = { dt: model.get("dt"), n_steps: model.get("n_steps"), delay_steps: model.get("delay_steps") };
  const loops = model.get("loops").map(prepare);
  const tEnd = sim.n_steps * sim.dt;
  const KS = ui.slider(root, {
    name: "K", label: "gain K/K_n", min: lim.K_min, max: lim.K_max, step: 0.001, value: model.get("K"),
    ...ui.LOG, text: (v) => `${ui.fmt(v)} times K_n`,
  }, (v) => ui.save(model, "K", v), say);
  const strip = stabilityStrip(root, loops, lim.K_min, lim.K_max);
  ui.legend(root, [...loops.map((l, i) => [`stable gains, ${l.label}`, LOOP_COLORS[i]]),
    ["unstable (from fotools)", UNSTABLE]]);
  // the ends of the range, once
  const ends = [lim.K_min, lim.K_max].map((r) => compute(sim, loops, r));
  // fixed y-limits: the highest peak over the range (fotools' sweep) and the curves at the ends
  let top = 1.2;
  for (const l of loops) if (Number.isFinite(l.spread_max_pct)) top = Math.max(top, 1 + l.spread_max_pct / 100);
  for (const e of [...ends, compute(sim, loops, 1)]) {
    for (const r of e) if (r.y) for (const v of r.y) if (Number.isFinite(v)) top = Math.max(top, v);
  }
  top = Math.min(Math.ceil(top * 10 * 1.05) / 10, 3);
  // the time axis fits the responses (the simulation runs longer, for the overshoot)
  const tShow = plotHorizon([...ends, compute(sim, loops, 1)].flatMap((e) => e.map((r) => (r.stable ? r.y : null))),
    sim.dt, tEnd);
  const plot = ui.makePlot(pin, {
    x: Array.from({ length: sim.n_steps + 1 }, (_, k) => k * (tEnd / sim.n_steps)),  // the sample times
    xscale: "linear", xlim: [0, tShow], ylim: [0, top], height: 260, cls: "fo-steps",
    xlabel: "t (s)", ylabel: "output y(t), unit step", label: "closed-loop step responses",
    note: { cls: "fo-unstable-note", color: UNSTABLE },
  });
  root.dataset.tShow = String(tShow);
  const endNote = (i) => {  // e.g. "faint: 0.5 K_n; unstable at 2 K_n, not drawn"
    const rs = [lim.K_min, lim.K_max];
    const good = rs.filter((r, j) => ends[j][i].stable);
    const bad = rs.filter((r, j) => !ends[j][i].stable);
    return [good.length ? `faint: ${good.join(" and ")} K_n` : "",
      bad.length ? `unstable at ${bad.join(" and ")} K_n, not drawn` : ""].filter(Boolean).join("; ");
  };
  ui.legend(pin, loops.map((l, i) => [`${l.label} (${endNote(i)})`, LOOP_COLORS[i]]));
  const out = ui.readout(root);
  ui.printNote(root, `K = ${ui.short(model.get("K"))} K_n, faint at ${lim.K_min} and ${lim.K_max} K_n`);
  const spreadGains = model.get("spread_gains");

  function redraw() {
    const t0 = performance.now();
    const rel = model.get("K");
    const res = compute(sim, loops, rel);
    const simMs = performance.now() - t0;
    KS.set(rel);
    strip.mark(rel);
    const series = [];
    loops.forEach((l, i) => {
      ends.forEach((e, j) => series.push({ key: `end${j}-${i}`, y: e[i].y, color: LOOP_COLORS[i], width: 1, opacity: 0.3 }));
    });
    loops.forEach((l, i) => series.push({ key: `main-${i}`, y: res[i].y, color: LOOP_COLORS[i], width: 2, opacity: 1 }));
    const unstable = loops.filter((l, i) => !res[i].stable).map((l) => l.label);
    plot.draw({ series, hlines: [[1, "#666", "2 3"]],
      note: unstable.length ? `${unstable.join(", ")}: unstable at this gain, not drawn` : "" });
    const rows = {};
    loops.forEach((l, i) => {
      rows[`os${i}`] = [`overshoot, ${l.label}, at K = ${ui.fmt(rel, 4)} K_n`,
        res[i].stable ? `${res[i].overshoot.toFixed(2)} %` : "unstable"];
    });
    loops.forEach((l, i) => {
      const bad = l.spread_unstable ? `; unstable at ${l.spread_unstable} of ${spreadGains.length} gains` : "";
      rows[`spread${i}`] = [`overshoot spread over ${lim.K_min}-${lim.K_max} K_n, ${l.label}`,
        `${ui.fmt(l.spread_pct, 4)} points (${spreadGains.length} gains${bad})`];
      const u = unstableText(l, lim.K_min, lim.K_max);
      if (u) rows[`unstable${i}`] = [l.label, u];
    });
    rows.model = ["model", `${model.get("shaper")}; step ${ui.fmt(sim.dt, 4)} s, ${sim.n_steps} steps`
      + (sim.delay_steps ? `; dead time ${sim.delay_steps} steps, exact` : "; no dead time")];
    const k = ui.kernelFor(model, { K: rel });
    if (k && Array.isArray(k.overshoot_pct)) {
      rows.kernel = ["fotools (kernel) overshoot", k.overshoot_pct.map((v) => (v === null ? "unstable" : `${v.toFixed(2)} %`)).join(", ")];
    }
    out.set(rows);
    root.dataset.simMs = String(simMs);
    root.dataset.updateMs = String(performance.now() - t0);
  }
  model.on("change:K", redraw);
  model.on("change:kernel", redraw);
  redraw();
}

export default { render };
