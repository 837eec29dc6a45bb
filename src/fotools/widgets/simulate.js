// simulate.js: the GainExplorer's closed-loop step responses, computed in the page.
//
// fotools.closed_loop_step's recursions, one step at a time (Python marches a
// stable loop in blocks of the same recursion, to 1e-12):
// - with a dead time of m steps: the first-order-hold recursion with a delay
//   line of the error, carrying its left and right limits at jumps
//   (simulate._delay_steps), from the matrices Phi, G0, G1 that Python ships;
// - without a dead time: the closed loop for the current K, discretised exactly
//   (zero-order hold, matrix exponential; simulate._no_delay).
// Stability comes from Python (the same test as closed_loop_step), as the
// intervals of stable K/K_n. No drawing here: gain.js draws what compute returns.
// tests/js/gain.test.mjs checks every response against fotools to 1e-9.
import { expm, hessenberg, rowDot, rowSpans } from "./linalg.js";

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
