// shaper.js: front end of fotools.widgets.ShaperExplorer (chapter 4).
// First-order realisations of K(s^q + a) (eq. 9) and K(s + a)^q (eq. 11) against
// the exact forms, with the peak frequency and peak phase of eq. 10, 12, 13.
import * as fm from "./fomath.js";
import * as ui from "./ui.js";

/** Numerical peak (max of sign * phase) of the drawn section, a golden-section search in ln w
 * around the grid's best point: the curve's own extremum, beside the closed form. */
function curvePeak(factors, omega, sign) {
  const ph = (w) => sign * fm.at(factors, w).phase;
  let best = 0;
  for (let i = 1; i < omega.length; i++) if (ph(omega[i]) > ph(omega[best])) best = i;
  let lo = Math.log(omega[Math.max(best - 1, 0)]);
  let hi = Math.log(omega[Math.min(best + 1, omega.length - 1)]);
  for (let k = 0; k < 100; k++) {
    const a = hi - (hi - lo) / 1.618033988749895;
    const b = lo + (hi - lo) / 1.618033988749895;
    if (ph(Math.exp(a)) > ph(Math.exp(b))) hi = b;
    else lo = a;
  }
  const w = Math.exp((lo + hi) / 2);
  return { omega: w, phaseRad: fm.at(factors, w).phase };
}

/** Everything the explorer shows, from its state: a pure function (tested in node). The
 * first-order section (z, p: its zero and pole) peaks at sqrt(z p), eq. 10 and eq. 13; its
 * phase there is eq. 12 (corrected by (1 + a alpha) for the offset form). */
export function compute(state) {
  const { q, a, K, form } = state;
  const omega = fm.logspace(...state.omega_range, state.n_freq);
  const tf = fm.stage({ q, a, K, form }, true);
  const exact = [fm.stage({ q, a, K, form })];
  const peakOmega = Math.sqrt(tf.zeros[0][0] * tf.poles[0][0]);
  const shaped = fm.bode([tf], omega);
  const ex = fm.bode(exact, omega);
  return {
    q, a, K, form, omega, tf, ...shaped, exactPhase: ex.phaseDeg, exactMag: ex.magDb,
    alpha: fm.alphaFromQ(q), peakOmega,
    peakPhaseDeg: fm.deg(fm.at([tf], peakOmega).phase),
    curve: curvePeak([tf], omega, Math.sign(q)),
  };
}

function render({ model, el }) {
  const root = ui.frame(el, "Shifting the phase peak: K(s^q + a) and K(s + a)^q");
  const lim = model.get("limits");
  const pin = ui.pinned(root);
  const say = ui.messages(pin, model);
  const omega = fm.logspace(...model.get("omega_range"), model.get("n_freq"));
  const magBox = ui.div(root, "fo-mag-box");  // moved below the controls further down
  const [phasePlot, magPlot] = ui.bodePlots(pin, omega, magBox);
  ui.legend(pin, [["first-order realisation", ui.COLORS[0]], ["exact fractional form", ui.COLORS[1], true],
    ["closed-form peak", "#000"]]);
  const form = ui.choice(root, {
    name: "form", label: "shaper", value: model.get("form"),
    options: [["offset", "K(s^q + a), paper's eq. 9"], ["shifted", "K(s + a)^q, paper's eq. 11"]],
  }, (v) => ui.save(model, "form", v));
  const param = ui.choice(root, {
    name: "param", label: "slider for", value: model.get("param"),
    options: [["q", "q"], ["alpha", "alpha"]],
  }, (v) => ui.save(model, "param", v));
  // q slider, and an alpha slider (log scale); one of them is shown
  const setQ = (v) => {
    let q = v;
    if (Math.abs(q) < lim.q_min_abs) {
      q = q < 0 ? -lim.q_min_abs : lim.q_min_abs;
      say(`q = ${ui.short(v)} is too close to 0 (identity shaper); set to ${ui.short(q)}`);
    }
    ui.save(model, "q", q);
  };
  const qS = ui.slider(root, {
    name: "q", label: "q", min: -lim.q_max_abs, max: lim.q_max_abs, step: 0.01, value: model.get("q"),
  }, setQ, say);
  const aMin = fm.alphaFromQ(lim.q_max_abs);
  const aMax = fm.alphaFromQ(-lim.q_max_abs);
  const alS = ui.slider(root, {
    name: "alpha", label: "alpha", min: aMin, max: aMax, step: 0.001, value: fm.alphaFromQ(model.get("q")),
    ...ui.LOG, text: (v) => `alpha = ${ui.fmt(v)}`,
  }, (v) => setQ(fm.qFromAlpha(v)), say);
  const aS = ui.slider(root, {
    name: "a", label: "a", min: 0, max: lim.a_max, step: 0.01, value: model.get("a"),
  }, (v) => ui.save(model, "a", v), say);
  const KS = ui.slider(root, {
    name: "K", label: "K", min: lim.K_min, max: lim.K_max, step: 0.001, value: model.get("K"),
    ...ui.LOG, text: (v) => `K = ${ui.fmt(v)}`,
  }, (v) => ui.save(model, "K", v), say);
  const out = ui.readout(root);
  root.appendChild(magBox);
  const formText = model.get("form") === "offset" ? "K(s^q + a)" : "K(s + a)^q";
  ui.printNote(root, `q = ${ui.short(model.get("q"))}, a = ${ui.short(model.get("a"))} and `
    + `K = ${ui.short(model.get("K"))}, form ${formText}`);

  let magLim = null;
  function redraw() {
    const t0 = performance.now();
    const st = {
      q: model.get("q"), a: model.get("a"), K: model.get("K"), form: model.get("form"),
      omega_range: model.get("omega_range"), n_freq: model.get("n_freq"),
    };
    const r = compute(st);
    const useAlpha = model.get("param") === "alpha";
    qS.row.style.display = useAlpha ? "none" : "flex";
    alS.row.style.display = useAlpha ? "flex" : "none";
    qS.set(r.q, `alpha = ${ui.fmt(r.alpha)}`);
    alS.set(r.alpha, `q = ${ui.fmt(r.q)}`);
    aS.set(r.a);
    KS.set(r.K);
    form.set(r.form);
    param.set(model.get("param"));
    phasePlot.draw({
      series: [{ y: r.phaseDeg }, { y: r.exactPhase, dash: "6 4" }],
      vlines: [[r.peakOmega, "#000"]], points: [[r.peakOmega, r.peakPhaseDeg, "#000"]],
    });
    magLim = magLim || ui.paddedLimits([r.magDb, r.exactMag], 20);
    magPlot.draw({ series: [{ y: r.magDb }, { y: r.exactMag, dash: "6 4" }], vlines: [[r.peakOmega, "#000"]], ylim: magLim });
    const eqs = r.form === "offset" ? "paper's eq. 10" : "paper's eq. 13";
    const rows = {
      alpha: ["alpha = (1 - q)/(1 + q)", ui.fmt(r.alpha, 6)],
      tf: ["realisation", `(${ui.fmt(r.tf.num[0])} s + ${ui.fmt(r.tf.num[1])}) / (${ui.fmt(r.tf.den[0])} s + ${ui.fmt(r.tf.den[1])})`],
      peak_omega: [`peak frequency omega_r (${eqs}, rad/s)`, ui.fmt(r.peakOmega, 6)],
      peak_phase: [`peak phase phi_m (${r.form === "offset" ? "paper's eq. 12, corrected" : "paper's eq. 12"}, deg)`, ui.fmt(r.peakPhaseDeg, 6)],
      curve: ["peak of the drawn curve (rad/s, deg)", `${ui.fmt(r.curve.omega, 6)}, ${ui.fmt(fm.deg(r.curve.phaseRad), 6)}`],
    };
    const k = ui.kernelFor(model, { q: r.q, a: r.a, form: r.form });
    if (k && Number.isFinite(k.peak_omega)) {
      rows.kernel = ["fotools (kernel) omega_r, phi_m", `${ui.fmt(k.peak_omega, 6)}, ${ui.fmt(k.peak_phase_deg, 6)}`];
    }
    out.set(rows);
    root.dataset.updateMs = String(performance.now() - t0);
  }
  for (const name of ["q", "a", "K", "form", "param", "kernel"]) model.on(`change:${name}`, redraw);
  redraw();
}

export default { render };
