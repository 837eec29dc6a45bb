// gain.js: front end of fotools.widgets.GainExplorer (chapters 6 and 7).
// A slider for the loop gain K (relative to each loop's nominal K_n), the
// closed-loop step responses of the unshaped and the shaped loop at K, faint
// traces at the ends of the range, and the overshoot of each loop.
//
// The simulation is fotools.closed_loop_step, line for line:
// - with a dead time of m steps: the first-order-hold recursion with a delay
//   line of the error, carrying its left and right limits at jumps
//   (simulate._with_delay), from the matrices Phi, G0, G1 that Python ships;
// - without a dead time: the closed loop for the current K, discretised exactly
//   (zero-order hold, matrix exponential; simulate._no_delay).
// Stability comes from Python (the same test as closed_loop_step), as the
// intervals of stable K/K_n.
import * as ui from "./ui.js";

/** Colours of the unshaped and the shaped loop (red marks instability). */
export const LOOP_COLORS = [ui.COLORS[0], ui.COLORS[2]];
const UNSTABLE = ui.COLORS[1];

// ---- linear algebra (row-major Float64Array, n x n) ---------------------------

function matmul(A, B, n) {
  const C = new Float64Array(n * n);
  for (let i = 0; i < n; i++) {
    for (let k = 0; k < n; k++) {
      const a = A[i * n + k];
      if (a === 0) continue;
      for (let j = 0; j < n; j++) C[i * n + j] += a * B[k * n + j];
    }
  }
  return C;
}

function norm1(A, n) {
  let best = 0;
  for (let j = 0; j < n; j++) {
    let s = 0;
    for (let i = 0; i < n; i++) s += Math.abs(A[i * n + j]);
    best = Math.max(best, s);
  }
  return best;
}

/** Solve P X = Q for X (n x n), Gaussian elimination with partial pivoting. */
function solve(P, Q, n) {
  const a = Float64Array.from(P);
  const x = Float64Array.from(Q);
  for (let k = 0; k < n; k++) {
    let p = k;
    for (let i = k + 1; i < n; i++) if (Math.abs(a[i * n + k]) > Math.abs(a[p * n + k])) p = i;
    if (p !== k) {
      for (let j = 0; j < n; j++) {
        [a[k * n + j], a[p * n + j]] = [a[p * n + j], a[k * n + j]];
        [x[k * n + j], x[p * n + j]] = [x[p * n + j], x[k * n + j]];
      }
    }
    const piv = a[k * n + k];
    for (let i = k + 1; i < n; i++) {
      const f = a[i * n + k] / piv;
      if (f === 0) continue;
      for (let j = k; j < n; j++) a[i * n + j] -= f * a[k * n + j];
      for (let j = 0; j < n; j++) x[i * n + j] -= f * x[k * n + j];
    }
  }
  for (let k = n - 1; k >= 0; k--) {
    for (let j = 0; j < n; j++) {
      let s = x[k * n + j];
      for (let i = k + 1; i < n; i++) s -= a[k * n + i] * x[i * n + j];
      x[k * n + j] = s / a[k * n + k];
    }
  }
  return x;
}

const PADE = {
  3: [120, 60, 12, 1],
  5: [30240, 15120, 3360, 420, 30, 1],
  7: [17297280, 8648640, 1995840, 277200, 25200, 1512, 56, 1],
  9: [17643225600, 8821612800, 2075673600, 302702400, 30270240, 2162160, 110880, 3960, 90, 1],
  13: [64764752532480000, 32382376266240000, 7771770303897600, 1187353796428800,
    129060195264000, 10559470521600, 670442572800, 33522128640, 1323241920, 40840800,
    960960, 16380, 182, 1],
};
const THETA = [[3, 1.495585217958292e-2], [5, 2.539398330063230e-1], [7, 9.504178996162932e-1],
  [9, 2.097847961257068], [13, 5.371920351148152]];

/** exp(A) for a row-major n x n matrix: Pade scaling and squaring (Higham 2005). */
export function expm(A, n) {
  const I = new Float64Array(n * n);
  for (let i = 0; i < n; i++) I[i * n + i] = 1;
  if (n === 0) return I;
  const nrm = norm1(A, n);
  let m = 13;
  let s = 0;
  const pick = THETA.find(([, th]) => nrm <= th);
  if (pick) m = pick[0];
  else s = Math.max(0, Math.ceil(Math.log2(nrm / THETA[4][1])));
  const X = s ? A.map((v) => v / Math.pow(2, s)) : Float64Array.from(A);
  const b = PADE[m];
  const X2 = matmul(X, X, n);
  let U;
  let V;
  const lin = (terms) => {  // sum of c_k M_k
    const out = new Float64Array(n * n);
    for (const [c, M] of terms) for (let i = 0; i < n * n; i++) out[i] += c * M[i];
    return out;
  };
  if (m === 13) {
    const X4 = matmul(X2, X2, n);
    const X6 = matmul(X4, X2, n);
    const u1 = matmul(X6, lin([[b[13], X6], [b[11], X4], [b[9], X2]]), n);
    const u = lin([[1, u1], [b[7], X6], [b[5], X4], [b[3], X2], [b[1], I]]);
    U = matmul(X, u, n);
    const v1 = matmul(X6, lin([[b[12], X6], [b[10], X4], [b[8], X2]]), n);
    V = lin([[1, v1], [b[6], X6], [b[4], X4], [b[2], X2], [b[0], I]]);
  } else {
    const pows = [I, X2]; // X^0, X^2, ..., X^(m-1)
    while (pows.length < (m + 1) / 2) pows.push(matmul(pows[pows.length - 1], X2, n));
    U = matmul(X, lin(pows.map((P, k) => [b[2 * k + 1], P])), n);
    V = lin(pows.map((P, k) => [b[2 * k], P]));
  }
  let R = solve(lin([[1, V], [-1, U]]), lin([[1, V], [1, U]]), n);
  for (let k = 0; k < s; k++) R = matmul(R, R, n);
  return R;
}

/** Row ranges [lo, hi) of the nonzeros of a row-major n x n matrix (a cascade's Phi is
 * block triangular: the products skip the zeros). */
function rowSpans(M, n) {
  const lo = new Int32Array(n);
  const hi = new Int32Array(n);
  for (let i = 0; i < n; i++) {
    let a = n;
    let b = 0;
    for (let j = 0; j < n; j++) if (M[i * n + j] !== 0) { a = Math.min(a, j); b = j + 1; }
    lo[i] = a < b ? a : 0;
    hi[i] = a < b ? b : 0;
  }
  return { lo, hi };
}

/** Row i of M times x, over the row's span (four partial sums). */
function rowDot(M, x, row, a, b) {
  let s0 = 0;
  let s1 = 0;
  let s2 = 0;
  let s3 = 0;
  let l = a;
  for (; l + 3 < b; l += 4) {
    s0 += M[row + l] * x[l];
    s1 += M[row + l + 1] * x[l + 1];
    s2 += M[row + l + 2] * x[l + 2];
    s3 += M[row + l + 3] * x[l + 3];
  }
  for (; l < b; l++) s0 += M[row + l] * x[l];
  return (s0 + s1) + (s2 + s3);
}

/** Householder reduction to upper Hessenberg form, H = Q^T M Q (an orthogonal change
 * of state basis, so the recursion costs about half as much; backward stable). Returns H
 * and the reflectors, for vecs: apply(v) gives Q^T v, and for a row vector c, c Q. */
export function hessenberg(M, n) {
  const H = Float64Array.from(M);
  const refl = [];
  for (let k = 0; k < n - 2; k++) {
    let alpha = 0;
    for (let i = k + 1; i < n; i++) alpha += H[i * n + k] * H[i * n + k];
    alpha = Math.sqrt(alpha);
    if (alpha === 0) continue;
    const v = new Float64Array(n);
    for (let i = k + 1; i < n; i++) v[i] = H[i * n + k];
    v[k + 1] += H[(k + 1) * n + k] >= 0 ? alpha : -alpha;
    let vv = 0;
    for (let i = k + 1; i < n; i++) vv += v[i] * v[i];
    for (let j = 0; j < n; j++) { // H <- P H
      let t = 0;
      for (let i = k + 1; i < n; i++) t += v[i] * H[i * n + j];
      const f = (2 * t) / vv;
      for (let i = k + 1; i < n; i++) H[i * n + j] -= f * v[i];
    }
    for (let i = 0; i < n; i++) { // H <- H P
      let t = 0;
      for (let j = k + 1; j < n; j++) t += H[i * n + j] * v[j];
      const f = (2 * t) / vv;
      for (let j = k + 1; j < n; j++) H[i * n + j] -= f * v[j];
    }
    refl.push([v, vv, k + 1]);
  }
  for (let i = 2; i < n; i++) for (let j = 0; j < i - 1; j++) H[i * n + j] = 0;
  const apply = (x) => {
    const out = Float64Array.from(x);
    for (const [v, vv, k] of refl) {
      let t = 0;
      for (let i = k; i < n; i++) t += v[i] * out[i];
      const f = (2 * t) / vv;
      for (let i = k; i < n; i++) out[i] -= f * v[i];
    }
    return out;
  };
  return { H, apply };
}

// ---- the closed loop ----------------------------------------------------------

/** Typed-array copy of one loop's state (done once per loop, not per slider event). */
export function prepare(loop) {
  const f = (v) => Float64Array.from(v || []);
  const Phi = f(loop.Phi);
  return { ...loop, Phi, spans: rowSpans(Phi, loop.kind === "foh" ? loop.order : 0), G0: f(loop.G0),
    G1: f(loop.G1), c: f(loop.c), A: f(loop.A), B: f(loop.B), C: f(loop.C) };
}

/** Step response at the absolute loop gain K: {y, yLeft} (right and left limits). */
export function simulate(loop, K, { dt, n_steps: N, delay_steps: m }) {
  return loop.kind === "foh" ? withDelay(loop, K, m, N) : noDelay(loop, K, dt, N);
}

function withDelay(loop, K, m, N) {
  const n = loop.order;
  const { Phi, G0, G1, c, D } = loop;
  const { lo, hi } = loop.spans;
  const eP = new Float64Array(N + 1);
  const eM = new Float64Array(N + 1);
  const y = new Float64Array(N + 1);
  eP[0] = 1; // r jumps to 1 at t = 0; y(0) = 0 because u = 0 before the delay
  let x = new Float64Array(n);
  let xn = new Float64Array(n);
  for (let k = 0; k < N; k++) {
    const j = k - m;
    const u0 = j >= 0 ? K * eP[j] : 0;
    const u1 = j + 1 >= 0 ? K * eM[j + 1] : 0;
    for (let i = 0; i < n; i++) xn[i] = rowDot(Phi, x, i * n, lo[i], hi[i]) + G0[i] * u0 + G1[i] * u1;
    [x, xn] = [xn, x];
    let cx = 0;
    for (let i = 0; i < n; i++) cx += c[i] * x[i];
    eM[k + 1] = 1 - (cx + D * u1);
    const u1p = j + 1 >= 0 ? K * eP[j + 1] : 0;
    const yk = cx + D * u1p;
    y[k + 1] = yk;
    eP[k + 1] = 1 - yk;
  }
  const yLeft = eM.map((e) => 1 - e);
  yLeft[0] = 0; // e(0-) = 0 as r(0-) = 0
  return { y, yLeft };
}

function noDelay(loop, K, dt, N) {
  const n = loop.order;
  const { A, B, C, D } = loop;
  const g = K / (1 + K * D); // u = g (r - C x)
  const Dcl = D * g;
  const y = new Float64Array(N + 1);
  if (n === 0) {
    y.fill(Dcl);
  } else {
    const n1 = n + 1;
    const M = new Float64Array(n1 * n1);
    for (let i = 0; i < n; i++) {
      const gb = g * B[i];
      for (let j = 0; j < n; j++) M[i * n1 + j] = (A[i * n + j] - gb * C[j]) * dt;
      M[i * n1 + n] = gb * dt;
    }
    const E = expm(M, n1);
    const Phi = new Float64Array(n * n);
    const G = new Float64Array(n);
    for (let i = 0; i < n; i++) {
      for (let j = 0; j < n; j++) Phi[i * n + j] = E[i * n1 + j];
      G[i] = E[i * n1 + n];
    }
    // x = Q z: z_{k+1} = H z_k + Q^T Gam, y = (Ccl Q) z + Dcl
    const { H, apply } = hessenberg(Phi, n);
    const Gam = apply(G);
    const Ccl = apply(C.map((v) => v - D * g * v));
    let x = new Float64Array(n);
    let xn = new Float64Array(n);
    y[0] = Dcl;
    for (let k = 0; k < N; k++) {
      for (let i = 0; i < n; i++) xn[i] = rowDot(H, x, i * n, i > 0 ? i - 1 : 0, n) + Gam[i];
      [x, xn] = [xn, x];
      let cx = 0;
      for (let i = 0; i < n; i++) cx += x[i] * Ccl[i];
      y[k + 1] = cx + Dcl;
    }
  }
  const yLeft = Float64Array.from(y);
  yLeft[0] = 0; // y(0-) = 0
  return { y, yLeft };
}

/** Whether the loop is stable at K/K_n = rel (intervals computed by fotools). */
export function isStable(loop, rel) {
  return loop.stable_intervals.some(([lo, hi]) => lo <= rel && rel <= hi);
}

/** Overshoot in % as fotools.step_metrics: both limits, final value K L(0)/(1 + K L(0)). */
export function overshootPct(loop, K, { y, yLeft }) {
  const l0 = loop.dc_gain;
  const yf = l0 === null || l0 === undefined ? 1 : (K * l0) / (1 + K * l0);
  const sgn = Math.sign(yf);
  let reach = -Infinity;
  for (let k = 0; k < y.length; k++) reach = Math.max(reach, sgn * y[k], sgn * yLeft[k]);
  const over = Math.max(0, (100 * (reach - Math.abs(yf))) / Math.abs(yf));
  return over < 1e-9 ? 0 : over;
}

/** Both loops at K/K_n = rel: responses, stability and overshoot (a pure function). */
export function compute(state, loops, rel) {
  return loops.map((loop) => {
    const K = rel * loop.nominal;
    const stable = isStable(loop, rel);
    if (!stable) return { stable, overshoot: NaN, y: null };
    const res = simulate(loop, K, state);
    return { stable, overshoot: overshootPct(loop, K, res), ...res };
  });
}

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

/** The time axis a step plot needs: 1.5 times the latest time at which any of the
 * responses ys (sampled every dt s from t = 0) is still more than tol from its final
 * value 1, rounded up to a nice number and at most tEnd. A response that never settles
 * (or none at all) gives tEnd. */
export function plotHorizon(ys, dt, tEnd, tol = 0.02) {
  let last = 0;
  for (const y of ys) {
    if (!y) continue;
    let k = y.length - 1;
    while (k > 0 && Number.isFinite(y[k]) && Math.abs(y[k] - 1) <= tol) k--;
    if (k === y.length - 1) return tEnd;
    last = Math.max(last, k * dt);
  }
  if (!(last > 0)) return tEnd;
  const want = 1.5 * last;
  const mag = Math.pow(10, Math.floor(Math.log10(want)));
  const nice = [1, 2, 2.5, 5, 10].map((f) => f * mag).find((v) => v >= want);
  return Math.min(nice, tEnd);
}

const SVG = "http://www.w3.org/2000/svg";

function svgEl(tag, attrs = {}) {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  return e;
}

function ticks(lo, hi, count = 5) {
  const raw = (hi - lo) / count;
  const mag = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 5, 10].map((f) => f * mag).find((v) => v >= raw);
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * (hi - lo); v += step) out.push(+v.toPrecision(12));
  return out;
}

/** A linear time plot with fixed limits; draw(series) with {y, color, width, opacity, key}. */
function timePlot(parent, { tEnd, tShow = tEnd, ylim, width = 560, height = 260 }) {
  width = ui.fitWidth(parent, width);
  const m = { l: 52, r: 12, t: 10, b: 34 };
  const svg = svgEl("svg", { viewBox: `0 0 ${width} ${height}`, width: "100%", class: "fo-plot fo-steps",
    role: "img", "aria-label": "closed-loop step responses", preserveAspectRatio: "xMidYMid meet" });
  svg.style.maxWidth = `${width}px`;
  svg.style.display = "block";
  parent.appendChild(svg);
  const sx = (t) => m.l + (t / tShow) * (width - m.l - m.r);
  const sy = (v) => m.t + ((ylim[1] - Math.min(Math.max(v, ylim[0] - 1), ylim[1] + 1)) / (ylim[1] - ylim[0]))
    * (height - m.t - m.b);
  const clipId = `fo-clip-${Math.random().toString(36).slice(2)}`;
  const clip = svgEl("clipPath", { id: clipId });
  clip.appendChild(svgEl("rect", { x: m.l, y: m.t, width: width - m.l - m.r, height: height - m.t - m.b }));
  svg.appendChild(clip);
  for (const v of ticks(0, tShow)) {
    svg.appendChild(svgEl("line", { x1: sx(v), x2: sx(v), y1: m.t, y2: height - m.b, stroke: "#eee" }));
    const tx = svgEl("text", { x: sx(v), y: height - m.b + 14, "text-anchor": "middle", "font-size": 11 });
    tx.textContent = String(v);
    svg.appendChild(tx);
  }
  for (const v of ticks(ylim[0], ylim[1])) {
    svg.appendChild(svgEl("line", { x1: m.l, x2: width - m.r, y1: sy(v), y2: sy(v), stroke: "#eee" }));
    const tx = svgEl("text", { x: m.l - 4, y: sy(v) + 4, "text-anchor": "end", "font-size": 11 });
    tx.textContent = String(v);
    svg.appendChild(tx);
  }
  svg.appendChild(svgEl("line", { x1: m.l, x2: width - m.r, y1: sy(1), y2: sy(1), stroke: "#666", "stroke-dasharray": "2 3" }));
  const xl = svgEl("text", { x: (m.l + width - m.r) / 2, y: height - 4, "text-anchor": "middle", "font-size": 12 });
  xl.textContent = "t (s)";
  svg.appendChild(xl);
  const yMid = (m.t + height - m.b) / 2;
  const yl = svgEl("text", { x: 12, y: yMid, "text-anchor": "middle", "font-size": 12, "dominant-baseline": "central",
    transform: `rotate(-90 12 ${yMid})`, class: "fo-ytitle" });
  yl.textContent = "output y(t), unit step";
  svg.appendChild(yl);
  svg.appendChild(svgEl("rect", { x: m.l, y: m.t, width: width - m.l - m.r, height: height - m.t - m.b,
    fill: "none", stroke: "#666" }));
  const lines = svgEl("g", { "clip-path": `url(#${clipId})` });
  svg.appendChild(lines);
  const note = svgEl("text", { x: width - m.r - 6, y: m.t + 16, "text-anchor": "end", "font-size": 12, fill: UNSTABLE,
    class: "fo-unstable-note" });
  svg.appendChild(note);
  const paths = {};
  function path(key) {
    if (!paths[key]) {
      paths[key] = svgEl("path", { fill: "none", class: `fo-line fo-line-${key}` });
      lines.appendChild(paths[key]);
    }
    return paths[key];
  }
  function draw(series, noteText = "") {
    for (const s of series) {
      const p = path(s.key);
      let d = "";
      if (s.y) {
        const step = tEnd / (s.y.length - 1);
        for (let k = 0; k < s.y.length; k++) d += (k ? "L" : "M") + sx(k * step).toFixed(2) + "," + sy(s.y[k]).toFixed(2);
      }
      p.setAttribute("d", d);
      p.setAttribute("stroke", s.color);
      p.setAttribute("stroke-width", s.width || 2);
      p.setAttribute("opacity", s.opacity || 1);
    }
    note.textContent = noteText;
  }
  return { svg, draw };
}

/** A strip under the slider, on a log axis of K/K_n: each loop's stable gains in its
 * colour, unstable ones in red, and a mark at the current gain. */
function stabilityStrip(parent, loops, lo, hi) {
  const width = ui.fitWidth(parent, 560);
  const rows = 10 * loops.length;
  // room under the tick labels for the descender of "K_n"
  const svg = svgEl("svg", { viewBox: `0 0 ${width} ${rows + 20}`, width: "100%", role: "img",
    class: "fo-stability", "aria-label": "gains at which each loop is stable" });
  svg.style.maxWidth = `${width}px`;
  svg.style.display = "block";
  const sx = (r) => 12 + ((Math.log(r) - Math.log(lo)) / (Math.log(hi) - Math.log(lo))) * (width - 24);
  loops.forEach((loop, i) => {
    const y = 2 + 10 * i;
    svg.appendChild(svgEl("rect", { x: sx(lo), y, width: sx(hi) - sx(lo), height: 6, fill: UNSTABLE, class: "fo-unstable" }));
    for (const [a, b] of loop.stable_intervals) {
      svg.appendChild(svgEl("rect", { x: sx(a), y, width: Math.max(sx(b) - sx(a), 0), height: 6, fill: LOOP_COLORS[i] }));
    }
  });
  for (const [r, anchor] of [[lo, "start"], [1, "middle"], [hi, "end"]]) {
    const t = svgEl("text", { x: sx(r), y: rows + 14, "text-anchor": anchor, "font-size": 11 });
    t.textContent = `${r} K_n`;
    svg.appendChild(t);
  }
  const mark = svgEl("line", { y1: 0, y2: rows + 2, stroke: "#000", "stroke-width": 2, class: "fo-gain-mark" });
  svg.appendChild(mark);
  parent.appendChild(svg);
  return { svg, mark: (rel) => { mark.setAttribute("x1", sx(rel)); mark.setAttribute("x2", sx(rel)); } };
}

function render({ model, el }) {
  const root = ui.frame(el, "Loop gain: step responses of the unshaped and the shaped loop");
  const lim = model.get("limits");
  const msg = ui.messageLine(root);
  const say = (text) => { msg.textContent = text; };
  const sim = { dt: model.get("dt"), n_steps: model.get("n_steps"), delay_steps: model.get("delay_steps") };
  const loops = model.get("loops").map(prepare);
  const tEnd = sim.n_steps * sim.dt;
  const KS = ui.slider(root, {
    name: "K", label: "gain K/K_n", min: lim.K_min, max: lim.K_max, step: 0.001, value: model.get("K"),
    toSlider: Math.log10, fromSlider: (x) => Math.pow(10, x), text: (v) => `${ui.fmt(v)} times K_n`,
  }, (v) => { model.set("K", v); model.save_changes(); }, say);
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
  const plot = timePlot(root, { tEnd, tShow, ylim: [0, top] });
  root.dataset.tShow = String(tShow);
  const endNote = (i) => {  // e.g. "faint: 0.5 K_n; unstable at 2 K_n, not drawn"
    const rs = [lim.K_min, lim.K_max];
    const good = rs.filter((r, j) => ends[j][i].stable);
    const bad = rs.filter((r, j) => !ends[j][i].stable);
    return [good.length ? `faint: ${good.join(" and ")} K_n` : "",
      bad.length ? `unstable at ${bad.join(" and ")} K_n, not drawn` : ""].filter(Boolean).join("; ");
  };
  ui.legend(root, loops.map((l, i) => [`${l.label} (${endNote(i)})`, LOOP_COLORS[i]]));
  const out = ui.readout(root);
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
    loops.forEach((l, i) => series.push({ key: `main-${i}`, y: res[i].y, color: LOOP_COLORS[i], width: 2 }));
    const unstable = loops.filter((l, i) => !res[i].stable).map((l) => l.label);
    plot.draw(series, unstable.length ? `${unstable.join(", ")}: unstable at this gain, not drawn` : "");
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
    const k = model.get("kernel") || {};
    if (k.state && k.state.K === rel && Array.isArray(k.overshoot_pct)) {
      rows.kernel = ["fotools (kernel) overshoot", k.overshoot_pct.map((v) => (v === null ? "unstable" : `${v.toFixed(2)} %`)).join(", ")];
    }
    out.set(rows);
    root.dataset.simMs = String(simMs);
    root.dataset.updateMs = String(performance.now() - t0);
  }
  model.on("change:K", redraw);
  model.on("change:kernel", redraw);
  model.on("change:message", () => say(model.get("message")));
  say(model.get("message"));
  redraw();
}

export default { render };
