// simulate.js: the GainExplorer's closed-loop step responses, computed in the page, by
// fotools.closed_loop_step's recursions: with a dead time of m steps, the first-order-hold
// recursion of the open loop with a delay line of the error, carrying its left and right
// limits at jumps (simulate._delay_steps), from the matrices Phi, G0, G1 that Python ships;
// without, the closed loop for the current K, discretised exactly (zero-order hold, matrix
// exponential; simulate._no_delay). Stability comes from Python (the same test), as the
// intervals of stable K/K_n; gain.js draws what compute returns. tests/js/gain.test.mjs
// checks every response against fotools to 1e-9.
import { dot, expm, matmul, vecMat } from "./linalg.js";

/** Typed-array copy of one loop's state (done once per loop, not per slider event). */
export function prepare(loop) {
  const f = (v) => Float64Array.from(v || []);
  return { ...loop, Phi: f(loop.Phi), G0: f(loop.G0), G1: f(loop.G1), c: f(loop.c), A: f(loop.A),
    B: f(loop.B), C: f(loop.C) };
}

/** Step response at the absolute loop gain K: {y, yLeft} (right and left limits). */
export function simulate(loop, K, { dt, n_steps: N, delay_steps: m }) {
  return loop.kind === "foh" ? withDelay(loop, K, m, N) : noDelay(loop, K, dt, N);
}

// Both recursions, x_{k+1} = Phi x_k + sum_j G_j v_j[k], advance B steps at a time. The
// inputs of a block are known before it starts (the delay line holds them; without a dead
// time there are none: the unit step is a state of its own), so its outputs c x_{k+1} are
// rows c Phi^(t+1) times the state at its start plus a short convolution of the inputs,
// and the state jumps to its end with Phi^B. The outputs are those of the step-by-step
// recursion, summed in another order. Per step, with J inputs, this costs about
// n + J B/2 + n^2/B + J n products instead of n^2.

/** The maps of B steps (B a power of two), flat: O (B x n, row t: c Phi^(t+1)), h (J x B,
 * h[j B + t] = c Phi^t G_j), W (n x J B, W[i, j B + B-1-t] = (Phi^t G_j)_i), PB = Phi^B. */
function blockMaps(Phi, Gs, c, n, B) {
  const J = Gs.length;
  const maps = { B, J, O: new Float64Array(B * n), h: new Float64Array(J * B), W: new Float64Array(n * J * B),
    PB: Phi };
  let [w, vs] = [c, Gs];
  for (let t = 0; t < B; t++) {
    vs.forEach((v, j) => {
      maps.h[j * B + t] = dot(c, v, 0, n);
      for (let i = 0; i < n; i++) maps.W[i * J * B + j * B + B - 1 - t] = v[i];
    });
    w = vecMat(w, Phi, n);
    maps.O.set(w, t * n);
    vs = vs.map((v) => Float64Array.from(v, (_, i) => dot(Phi, v, i * n, n)));
  }
  for (let b = 1; b < B; b *= 2) maps.PB = matmul(maps.PB, maps.PB, n);
  return maps;
}

/** N steps from the state x. inputs(k0, r, v) fills v[j B + l] with v_j[k0 + l], l < r;
 * outputs(k0, r, o) receives o[l] = c x_{k0+l+1}. */
function march({ B, J, O, h, W, PB }, n, N, x, inputs, outputs) {
  let next = new Float64Array(n);
  const v = new Float64Array(J * B);
  const o = new Float64Array(B);
  for (let k0 = 0; k0 < N; k0 += B) {
    const r = Math.min(B, N - k0);
    inputs(k0, r, v);
    for (let l = 0; l < r; l++) {
      let s = dot(O, x, l * n, n);
      for (let j = 0; j < J * B; j += B) for (let t = 0; t <= l; t++) s += h[j + l - t] * v[j + t];
      o[l] = s;
    }
    outputs(k0, r, o);
    for (let i = 0; i < n && k0 + B < N; i++) next[i] = dot(PB, x, i * n, n) + dot(W, v, i * J * B, J * B);
    [x, next] = [next, x];
  }
}

/** The largest power of two <= min(limit, 64), at least 1. */
const blockSize = (limit) => (2 ** Math.floor(Math.log2(Math.min(Math.max(limit, 1), 64)))) | 0;

/** The delay line: x_{k+1} = Phi x_k + G0 u0 + G1 u1 with u0 = K e(t_{k-m}+) and u1 =
 * K e(t_{k+1-m}-); the error's left limit from c x_{k+1} + D u1, y and the error's right
 * limit from c x_{k+1} + D K e(t_{k+1-m}+). Blocks of B <= m steps, whose maps do not
 * depend on K (kept on the loop). */
function withDelay(loop, K, m, N) {
  const { Phi, G0, G1, c, D, order: n } = loop;
  loop.maps ??= blockMaps(Phi, [G0, G1], c, n, blockSize(Math.min(m, Math.ceil(n / Math.SQRT2))));
  const [eP, eM, y] = [new Float64Array(N + 1), new Float64Array(N + 1), new Float64Array(N + 1)];
  eP[0] = 1; // r jumps to 1 at t = 0; y(0) = 0 because u = 0 before the delay
  const delayed = (e, j) => (j >= 0 ? K * e[j] : 0);
  const B = loop.maps.B;
  march(loop.maps, n, N, new Float64Array(n), (k0, r, v) => {
    for (let l = 0; l < r; l++) {
      v[l] = delayed(eP, k0 + l - m);
      v[B + l] = delayed(eM, k0 + l + 1 - m);
    }
  }, (k0, r, o) => {
    for (let k = k0; k < k0 + r; k++) {
      eM[k + 1] = 1 - (o[k - k0] + D * delayed(eM, k + 1 - m));
      y[k + 1] = o[k - k0] + D * delayed(eP, k + 1 - m);
      eP[k + 1] = 1 - y[k + 1];
    }
  });
  const yLeft = eM.map((e) => 1 - e);
  yLeft[0] = 0; // e(0-) = 0 as r(0-) = 0
  return { y, yLeft };
}

/** u = g (1 - C x), g = K/(1 + K D): the state [x, 1] (the unit step held as a state of
 * its own) moves by exp([[A - g B C, g B], [0, 0]] dt), the zero-order hold of the closed
 * loop, and y = (1 - D g) C x + D g. */
function noDelay(loop, K, dt, N) {
  const { A, B, C, D, order: n } = loop;
  const g = K / (1 + K * D);
  const y = new Float64Array(N + 1).fill(D * g);
  const n1 = n + 1;
  const M = new Float64Array(n1 * n1);
  for (let i = 0; i < n; i++) {
    for (let j = 0; j < n; j++) M[i * n1 + j] = (A[i * n + j] - g * B[i] * C[j]) * dt;
    M[i * n1 + n] = g * B[i] * dt;
  }
  const x = Float64Array.from({ length: n1 }, (_, i) => (i === n ? 1 : 0));  // x_0 = 0, and the step
  march(blockMaps(expm(M, n1), [], Float64Array.from([...C, 0]), n1, blockSize(N)), n1, N, x, () => {},
    (k0, r, o) => { for (let l = 0; l < r; l++) y[k0 + l + 1] = (1 - D * g) * o[l] + D * g; });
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
