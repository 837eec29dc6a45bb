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
import { expm, rowDot, rowSpans, squarings, vecMat } from "./linalg.js";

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

// Both recursions advance in blocks of B steps. Within a block the inputs are known
// before it starts (the delay line holds them; without a dead time the input is the
// unit step), so each output of the block is a row of c Phi^i times the state at the
// block's start plus a short convolution of the inputs, and the state jumps to the
// block's end with Phi^B. The outputs are those of the step-by-step recursion; only
// the order of the sums differs (the node tests compare them with fotools to 1e-9).
// Per step this costs about n + B + n^2/(2B) + 2n products instead of n^2/2 + 3n.

/** The largest power of two <= min(limit, 64), at least 1. */
function blockSize(limit) {
  let B = 1;
  while (2 * B <= Math.min(limit, 64)) B *= 2;
  return B;
}

/** A delay loop's block matrices for blocks of B steps (independent of K; kept on the
 * loop): O (B x n), row i = c Phi^(i+1); h (B x 2), row t = [c Phi^t G0, c Phi^t G1];
 * PB = Phi^B with its row spans; W (n x 2B), columns Phi^(B-1-t) G0 and Phi^(B-1-t) G1. */
function delayBlocks(loop, B) {
  if (loop.blocks && loop.blocks.B === B) return loop.blocks;
  const n = loop.order;
  const { Phi, G0, G1, c } = loop;
  const O = new Float64Array(B * n);
  const h = new Float64Array(2 * B);
  const W = new Float64Array(n * 2 * B);
  let w = Float64Array.from(c);
  let v0 = Float64Array.from(G0);
  let v1 = Float64Array.from(G1);
  for (let t = 0; t < B; t++) {
    h[2 * t] = rowDot(w, G0, 0, 0, n);
    h[2 * t + 1] = rowDot(w, G1, 0, 0, n);
    w = vecMat(w, Phi, n);
    O.set(w, t * n);
    for (let i = 0; i < n; i++) {
      W[i * 2 * B + (B - 1 - t)] = v0[i];
      W[i * 2 * B + B + (B - 1 - t)] = v1[i];
    }
    if (t + 1 < B) {
      const n0 = new Float64Array(n);
      const n1 = new Float64Array(n);
      for (let i = 0; i < n; i++) {
        n0[i] = rowDot(Phi, v0, i * n, 0, n);
        n1[i] = rowDot(Phi, v1, i * n, 0, n);
      }
      v0 = n0;
      v1 = n1;
    }
  }
  const PB = squarings(Phi, n, Math.round(Math.log2(B)));
  loop.blocks = { B, O, h, W, PB, spans: rowSpans(PB, n) };
  return loop.blocks;
}

function withDelay(loop, K, m, N) {
  const n = loop.order;
  const { D } = loop;
  const B = blockSize(Math.min(m, Math.ceil(n / Math.SQRT2)));
  const { O, h, W, PB, spans } = delayBlocks(loop, B);
  const eP = new Float64Array(N + 1);
  const eM = new Float64Array(N + 1);
  const y = new Float64Array(N + 1);
  eP[0] = 1; // r jumps to 1 at t = 0; y(0) = 0 because u = 0 before the delay
  let x = new Float64Array(n);
  let xn = new Float64Array(n);
  const u = new Float64Array(2 * B); // [u0 of each step, u1 of each step]
  const up = new Float64Array(B);
  for (let k0 = 0; k0 < N; k0 += B) {
    const r = Math.min(B, N - k0);
    for (let l = 0; l < r; l++) { // B <= m: every input of the block is in the delay line
      const j = k0 + l - m;
      u[l] = j >= 0 ? K * eP[j] : 0;
      u[B + l] = j + 1 >= 0 ? K * eM[j + 1] : 0;
      up[l] = j + 1 >= 0 ? K * eP[j + 1] : 0;
    }
    for (let l = 0; l < r; l++) {
      let cx = rowDot(O, x, l * n, 0, n); // c x(k0 + l + 1)
      for (let t = 0; t <= l; t++) cx += h[2 * (l - t)] * u[t] + h[2 * (l - t) + 1] * u[B + t];
      const k = k0 + l;
      eM[k + 1] = 1 - (cx + D * u[B + l]);
      const yk = cx + D * up[l];
      y[k + 1] = yk;
      eP[k + 1] = 1 - yk;
    }
    if (k0 + B < N) { // the state at the next block's start
      for (let i = 0; i < n; i++) {
        xn[i] = rowDot(PB, x, i * n, spans.lo[i], spans.hi[i]) + rowDot(W, u, i * 2 * B, 0, 2 * B);
      }
      [x, xn] = [xn, x];
    }
  }
  const yLeft = eM.map((e) => 1 - e);
  yLeft[0] = 0; // e(0-) = 0 as r(0-) = 0
  return { y, yLeft };
}

function noDelay(loop, K, dt, N) {
  const n = loop.order;
  const { A, B: Bm, C, D } = loop;
  const g = K / (1 + K * D); // u = g (r - C x)
  const Dcl = D * g;
  const y = new Float64Array(N + 1);
  if (n === 0) {
    y.fill(Dcl);
  } else {
    const n1 = n + 1;
    const M = new Float64Array(n1 * n1);
    for (let i = 0; i < n; i++) {
      const gb = g * Bm[i];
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
    // x(k+1) = Phi x(k) + G (the input is the unit step), y = Ccl x + Dcl; in blocks of
    // B steps: y(k0 + i) = Ccl Phi^i x(k0) + s_i + Dcl, s_i = sum_{t<i} Ccl Phi^t G, and
    // x(k0 + B) = Phi^B x(k0) + x_B, x_B the state after B steps from rest
    const Ccl = C.map((v) => v - D * g * v);
    const B = blockSize(N);
    const O = new Float64Array(B * n);
    const sums = new Float64Array(B + 1);
    let w = Ccl;
    for (let i = 1; i <= B; i++) {
      sums[i] = sums[i - 1] + rowDot(w, G, 0, 0, n);
      w = vecMat(w, Phi, n);
      O.set(w, (i - 1) * n);
    }
    let xB = new Float64Array(n);
    for (let t = 0; t < B; t++) {
      const next = new Float64Array(n);
      for (let i = 0; i < n; i++) next[i] = rowDot(Phi, xB, i * n, 0, n) + G[i];
      xB = next;
    }
    const PB = squarings(Phi, n, Math.round(Math.log2(B)));
    let x = new Float64Array(n);
    let xn = new Float64Array(n);
    y[0] = Dcl;
    for (let k0 = 0; k0 < N; k0 += B) {
      const r = Math.min(B, N - k0);
      for (let i = 1; i <= r; i++) y[k0 + i] = rowDot(O, x, (i - 1) * n, 0, n) + sums[i] + Dcl;
      if (k0 + B < N) {
        for (let i = 0; i < n; i++) xn[i] = rowDot(PB, x, i * n, 0, n) + xB[i];
        [x, xn] = [xn, x];
      }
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
