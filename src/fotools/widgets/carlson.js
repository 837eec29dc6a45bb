// carlson.js: front end of fotools.widgets.CarlsonExplorer (chapter 3).
// Phase and magnitude of Carlson's approximant of s^q after n steps against the
// exact s^q, with the band where the phase error is below tol_deg shaded.
import * as fm from "./fomath.js";
import * as ui from "./ui.js";

/** Nearest grid entry [sign, m, p] to q. */
export function nearestFraction(grid, q) {
  let best = 0;
  for (let i = 1; i < grid.length; i++) {
    const v = (g) => (g[0] * g[1]) / g[2];
    if (Math.abs(v(grid[i]) - q) < Math.abs(v(grid[best]) - q)) best = i;
  }
  return best;
}

/** The grid entry for a value v of the q control, and what to say about it: typed is what
 * the reader typed into the box (undefined for a slider move). A typed value off the grid
 * is snapped to the nearest fraction, and the message says so, unless the box would show
 * it for that fraction (0.833333 is 5/6). */
export function typedQ(grid, v, typed, pMax) {
  const index = nearestFraction(grid, v);
  const [sign, m, p] = grid[index];
  const q = (sign * m) / p;
  if (typed === undefined || v !== typed || Math.abs(q - v) <= 1e-12 || ui.sameShown(v, q)) {
    return { index, message: "" };
  }
  return { index, message: `q = ${ui.short(typed)} is not on the grid of fractions m/p (p <= ${pMax}); `
    + `using the nearest, ${sign < 0 ? "-" : ""}${m}/${p} = ${ui.short(q)}` };
}

/** A shipped curve on all nFreq frequencies: on a grid symmetric about 1 rad/s only its
 * first half travels, as H(1/s) = 1/H(s) (odd = 1: the phase repeats; -1: the dB flip). */
const unfold = (half, nFreq, odd) => Array.from({ length: nFreq },
  (_, i) => (i < half.length ? half[i] : odd * half[nFreq - 1 - i]));

/** The curves of q = sign m/p after n steps, from the table that Python ships (the 1/p
 * root's phase and magnitude on the drawn frequencies, raised to the m-th power, and the
 * reciprocal for q < 0), with the order, the phase at 1 rad/s and the band of that
 * fraction. */
function curves(table, nFreq, sign, m, p, n) {
  const root = table.roots[p][n - 1];
  const frac = table.fractions[`${m}/${p}`];
  const band = frac.band[n - 1].map((x) => (x === null ? NaN : x));
  return { phaseDeg: unfold(root.phase_deg, nFreq, 1).map((v) => sign * m * v),
    magDb: unfold(root.mag_db, nFreq, -1).map((v) => sign * m * v),
    band, order: frac.order[n - 1], phaseAt1Deg: sign * frac.phase1_deg[n - 1] };
}

/** Everything the explorer shows, from its state: a pure function (tested in node). */
export function compute(state) {
  const [sign, m, p] = state.grid[nearestFraction(state.grid, state.q)];
  const q = (sign * m) / p;
  const omega = fm.logspace(...state.omega_range, state.n_freq);
  const exact = fm.bode([{ kind: "fractional", q, a: 0, K: 1 }], omega);
  const c = curves(state.table, state.n_freq, sign, m, p, state.n);
  return {
    q, m, p, sign, n: state.n, omega, ...c, exactPhase: q * 90, exactMag: exact.magDb,
    alpha: fm.alphaFromQ(q), bandDecades: Math.log10(c.band[1] / c.band[0]),
  };
}

/** The fixed phase axis for q = sign m/p: from 0 and q*90 deg, and every curve for n =
 * 1..nMax, padded by 3 % and rounded out to whole degrees. The same axis for every n,
 * so the flattening of the phase shows as n grows. */
export function phaseScale(table, nFreq, m, p, sign, nMax) {
  let lo = Math.min(0, (sign * m * 90) / p);
  let hi = Math.max(0, (sign * m * 90) / p);
  for (let n = 1; n <= nMax; n++) {
    for (const v of curves(table, nFreq, sign, m, p, n).phaseDeg) {
      lo = Math.min(lo, v);
      hi = Math.max(hi, v);
    }
  }
  const pad = 0.03 * (hi - lo);
  return [Math.floor(lo - pad), Math.ceil(hi + pad)];
}

/** "q = 1/2 and n = 2 steps" (the printed note). */
function stateText(r) {
  return `q = ${r.sign < 0 ? "-" : ""}${r.m}/${r.p} and n = ${r.n} ${r.n === 1 ? "step" : "steps"}`;
}

function render({ model, el }) {
  const root = ui.frame(el, "Carlson's approximant of s^q");
  const grid = model.get("grid");
  const state = () => ({
    grid, q: model.get("q"), n: model.get("n"), omega_range: model.get("omega_range"),
    n_freq: model.get("n_freq"), table: model.get("table"),
  });
  const pin = ui.pinned(root);
  const say = ui.messages(pin, model);
  const omega = fm.logspace(...model.get("omega_range"), model.get("n_freq"));
  const magBox = ui.div(root, "fo-mag-box");  // moved below the controls at the end of render
  const [phasePlot, magPlot] = ui.bodePlots(pin, omega, magBox);
  ui.legend(pin, [["Carlson, n steps", ui.COLORS[0]], ["exact s^q", ui.COLORS[1], true],
    ["band: phase error < tol", ui.BAND_EDGE], ["first-order corners alpha, 1/alpha (dotted)", "#666", "dotted"]]);
  const qs = grid.map((g) => (g[0] * g[1]) / g[2]);
  const qSlider = ui.slider(root, {
    name: "q", label: "q = m/p", min: qs[0], max: qs[qs.length - 1], step: 1, value: model.get("q"),
    toSlider: (v) => nearestFraction(grid, v), fromSlider: (i) => qs[Math.round(i)],
    text: (v) => {  // a screen reader hears "1/2", not the slider position
      const [sign, m, p] = grid[nearestFraction(grid, v)];
      return `${sign < 0 ? "minus " : ""}${m}/${p}`;
    },
  }, (v, typed) => {
    const { index, message } = typedQ(grid, v, typed, model.get("p_max"));
    if (message) say(message);
    ui.save(model, "q", qs[index]);
  }, say);
  qSlider.range.min = "0";
  qSlider.range.max = String(grid.length - 1);
  const nSlider = ui.slider(root, {
    name: "n", label: "n steps", min: 1, max: model.get("n_max"), step: 1, value: model.get("n"), digits: 1,
    unit: ["step", "steps"], whole: true,
  }, (v) => ui.save(model, "n", Math.round(v)), say);
  // the phase axis stays fixed for each q (every n fits it); the switch zooms it to the curve
  let zoom = false;
  ui.toggle(root, { name: "zoom", label: "zoom the phase axis to the curve", value: zoom },
    (v) => { zoom = v; redraw(); });
  const scales = new Map();
  const scaleFor = (r) => {
    const key = `${r.sign},${r.m},${r.p}`;
    if (!scales.has(key)) scales.set(key, phaseScale(model.get("table"), model.get("n_freq"), r.m, r.p, r.sign, model.get("n_max")));
    return scales.get(key);
  };
  const out = ui.readout(root);
  root.appendChild(magBox);
  const first = compute(state());
  ui.printNote(root, `${stateText(first)} (the phase error tolerance of the shaded band: ${model.get("tol_deg")} deg)`);

  function redraw() {
    const t0 = performance.now();
    const r = compute(state());
    qSlider.set(r.q, `m = ${r.sign * r.m}, p = ${r.p}`);
    nSlider.set(r.n);
    const bands = [[r.band[0], r.band[1], "#bdd"]];
    const [lo, hi] = [Math.min(r.alpha, 1 / r.alpha), Math.max(r.alpha, 1 / r.alpha)];
    const corners = "1.5 3";  // dotted, as the chapter's text calls them
    phasePlot.draw({
      series: [{ y: r.phaseDeg }, { y: Array.from(r.omega, () => r.exactPhase), dash: "6 4" }],
      bands, vlines: [[lo, "#666", corners], [hi, "#666", corners]], ylim: zoom ? undefined : scaleFor(r),
    });
    magPlot.draw({ series: [{ y: r.magDb }, { y: r.exactMag, dash: "6 4" }], bands });
    const rows = {
      q: ["q", `${r.sign < 0 ? "-" : ""}${r.m}/${r.p} = ${ui.fmt(r.q)}`],
      order: ["order of the approximant", String(r.order)],
      phase1: ["phase at 1 rad/s (deg)", `${ui.fmt(r.phaseAt1Deg, 6)} (exact ${ui.fmt(r.exactPhase, 6)})`],
      band: [`band |phase error| < ${model.get("tol_deg")} deg (rad/s)`, Number.isFinite(r.band[0])
        ? `[${ui.fmt(r.band[0])}, ${ui.fmt(r.band[1])}], ${ui.fmt(r.bandDecades, 3)} decades`
        : "none: the error exceeds the tolerance even at 1 rad/s"],
      firstorder: ["first-order band [alpha, 1/alpha] (dotted)", `[${ui.fmt(lo)}, ${ui.fmt(hi)}]`],
    };
    const k = ui.kernelFor(model, { q: r.q, n: r.n });
    if (k && Number.isFinite(k.phase_at_1_deg)) {
      rows.kernel = ["fotools (kernel) phase at 1 rad/s", ui.fmt(k.phase_at_1_deg, 6)];
    }
    out.set(rows);
    root.dataset.updateMs = String(performance.now() - t0);
  }
  for (const name of ["q", "n", "kernel"]) model.on(`change:${name}`, redraw);
  model.on("change:table", () => { scales.clear(); redraw(); });  // a new tolerance
  redraw();
}

export default { render };
