// loop.js: front end of fotools.widgets.LoopExplorer (chapters 6 and 7).
// Open-loop phase of plant x controller x shaper (one to three stages, each with
// its q and a) around the gain crossover, with the flat band shaded and live
// numbers for the crossover, phase margin, phase slope and flat band.
import * as fm from "./fomath.js";
import * as ui from "./ui.js";

/** The factors of a state (fomath.at multiplies them): the loop that Python describes
 * (plant x controller and dead time, fotools.widgets.describe), the gain K and the
 * stages switched on, exact or first-order. A pure function (tested in node). */
export function loopFactors(state) {
  const stages = state.stages.slice(0, state.n_stages);
  return [...state.factors, fm.gain(state.K),
    ...stages.map((st) => fm.stage(st, state.realisation === "first-order"))];
}

/** Everything the explorer shows. */
export function compute(state, omega) {
  const factors = loopFactors(state);
  const { magDb, phaseDeg } = fm.bode(factors, omega);
  const wgc = fm.gainCrossover(factors, omega, magDb);
  const ok = Number.isFinite(wgc);
  const band = ok ? fm.flatBand(factors, wgc, state.tol_deg, omega) : [NaN, NaN];
  const there = ok ? fm.at(factors, wgc) : { phase: NaN, dlog: [NaN, NaN] };
  return {
    omega, magDb, phaseDeg, wgc, band,
    pm: 180 + fm.deg(there.phase),
    slope: fm.deg(there.dlog[1]) * Math.LN10,  // deg per decade
    bandDecades: Math.log10(band[1] / band[0]),
  };
}

function stageLabel(st) {
  return st.form === "offset" ? (st.power < 0 ? "1/(s^q + a)" : "s^q + a") : "(s + a)^q";
}

/** The state in words, for the printed note: "K = 352.6, 3 stages (q1 = 0.33, a1 = 0; ...),
 * exact fractional shaper". */
export function drawnAt(st) {
  const stages = st.stages.slice(0, st.n_stages)
    .map((s, i) => `q${i + 1} = ${ui.short(s.q)}, a${i + 1} = ${ui.short(s.a)}`).join("; ");
  const n = st.n_stages === 1 ? "1 stage" : `${st.n_stages} stages`;
  return `K = ${ui.short(st.K)}, ${n} (${stages}), ${st.realisation === "exact" ? "exact fractional" : "first-order"} shaper`;
}

function render({ model, el }) {
  const root = ui.frame(el, "Open loop: plant x controller x phase shaper");
  const lim = model.get("limits");
  const pin = ui.pinned(root);
  const say = ui.messages(pin, model);
  const omega = fm.logspace(...model.get("omega_range"), model.get("n_freq"));
  const magBox = ui.div(root, "fo-mag-box");  // moved below the controls further down
  const [phasePlot, magPlot] = ui.bodePlots(pin, omega, magBox);
  ui.legend(pin, [["open loop K L(jw)", ui.COLORS[0]], ["gain crossover", "#555", true],
    [`flat band (phase within ±${model.get("tol_deg")} deg of its value at crossover)`, ui.BAND_EDGE]]);
  const state = () => ({
    factors: model.get("factors"), stages: model.get("stages"), n_stages: model.get("n_stages"),
    K: model.get("K"), realisation: model.get("realisation"), tol_deg: model.get("tol_deg"),
  });
  const real = ui.choice(root, {
    name: "realisation", label: "shaper", value: model.get("realisation"),
    options: [["exact", "exact fractional"], ["first-order", "first-order realisation"]],
  }, (v) => ui.save(model, "realisation", v));
  const nS = ui.slider(root, {
    name: "n_stages", label: "stages", min: 1, max: model.get("stages").length, step: 1,
    value: model.get("n_stages"), digits: 1, unit: ["stage", "stages"], whole: true,
  }, (v) => ui.save(model, "n_stages", Math.round(v)), say);
  const KS = ui.slider(root, {
    name: "K", label: "loop gain K", min: lim.K_min, max: lim.K_max, step: 0.001, value: model.get("K"),
    ...ui.LOG, text: (v) => `K = ${ui.fmt(v)}`,
  }, (v) => ui.save(model, "K", v), say);
  const setStage = (i, key, v) => {
    const stages = model.get("stages").map((s) => ({ ...s }));
    let val = v;
    if (key === "q" && Math.abs(val) < lim.q_min_abs) {
      val = val < 0 ? -lim.q_min_abs : lim.q_min_abs;
      say(`q${i + 1} = ${ui.short(v)} is too close to 0; set to ${ui.short(val)}`);
    }
    stages[i][key] = val;
    ui.save(model, "stages", stages);
  };
  const stageRows = model.get("stages").map((st, i) => {
    const box = ui.div(root, "fo-stage");
    const q = ui.slider(box, {
      name: `q${i + 1}`, label: `q${i + 1} ${stageLabel(st)}`, min: -lim.q_max_abs, max: lim.q_max_abs,
      step: 0.01, value: st.q, text: (v) => `q${i + 1} = ${ui.fmt(v)}`,
    }, (v) => setStage(i, "q", v), say);
    const a = ui.slider(box, {
      name: `a${i + 1}`, label: `a${i + 1}`, min: 0, max: lim.a_max, step: 0.001, value: st.a,
      toSlider: (v) => Math.log10(1 + v), fromSlider: (x) => Math.pow(10, x) - 1,
      text: (v) => `a${i + 1} = ${ui.fmt(v)}`,
    }, (v) => setStage(i, "a", v), say);
    return { box, q, a };
  });
  const out = ui.readout(root);
  root.appendChild(magBox);
  ui.printNote(root, drawnAt(state()));

  let magLim = null;
  function redraw() {
    const t0 = performance.now();
    const st = state();
    const r = compute(st, omega);
    real.set(st.realisation);
    nS.set(st.n_stages);
    KS.set(st.K);
    stageRows.forEach((row, i) => {
      row.box.style.opacity = i < st.n_stages ? "1" : "0.4";
      row.q.set(st.stages[i].q);
      row.a.set(st.stages[i].a);
    });
    const bands = [[r.band[0], r.band[1], "#bdd"]];
    phasePlot.draw({ series: [{ y: r.phaseDeg }], bands, vlines: [[r.wgc, "#555"]] });
    magLim = magLim || ui.paddedLimits([r.magDb], 30);
    magPlot.draw({ series: [{ y: r.magDb }, { y: Array.from(omega, () => 0), dash: "2 3", color: "#666" }],
      bands, vlines: [[r.wgc, "#555"]], ylim: magLim });
    const rows = {
      wgc: ["gain crossover omega_gc (rad/s)", Number.isFinite(r.wgc) ? ui.fmt(r.wgc, 6) : "none in range"],
      pm: ["phase margin (deg)", ui.fmt(r.pm, 6)],
      slope: ["phase slope at omega_gc (deg/decade)", ui.fmt(r.slope, 6)],
      band: [`flat band, phase within ±${st.tol_deg} deg (rad/s)`,
        `[${ui.fmt(r.band[0])}, ${ui.fmt(r.band[1])}], ${ui.fmt(r.bandDecades, 3)} decades`],
    };
    const k = ui.kernelFor(model, { K: st.K, n_stages: st.n_stages, realisation: st.realisation, stages: st.stages });
    if (k && Number.isFinite(k.pm_deg)) {
      rows.kernel = ["fotools (kernel) omega_gc, PM", `${ui.fmt(k.wgc, 6)}, ${ui.fmt(k.pm_deg, 6)}`];
    }
    out.set(rows);
    root.dataset.updateMs = String(performance.now() - t0);
  }
  for (const name of ["stages", "n_stages", "K", "realisation", "kernel"]) model.on(`change:${name}`, redraw);
  redraw();
}

export default { render };
