// The dense linear algebra under the GainExplorer's simulation (src/fotools/widgets/linalg.js),
// against closed forms and identities that do not use the routine under test.
// Run: node --test tests/js/linalg.test.mjs
import { test } from "node:test";
import assert from "node:assert/strict";
import * as la from "../../src/fotools/widgets/linalg.js";

/** A deterministic pseudo-random n x n matrix with entries in [-1, 1) (a linear congruential
 * generator, so the test is the same on every run). */
function randomMatrix(n, seed) {
  let s = seed >>> 0;
  const A = new Float64Array(n * n);
  for (let i = 0; i < n * n; i++) {
    s = (Math.imul(s, 1664525) + 1013904223) >>> 0;
    A[i] = s / 2 ** 31 - 1;
  }
  return A;
}

/** The product by the definition (sum over k of A_ik B_kj), independent of la.matmul. */
function product(A, B, n) {
  const C = new Float64Array(n * n);
  for (let i = 0; i < n; i++) {
    for (let j = 0; j < n; j++) {
      let s = 0;
      for (let k = 0; k < n; k++) s += A[i * n + k] * B[k * n + j];
      C[i * n + j] = s;
    }
  }
  return C;
}

function transpose(A, n) {
  const T = new Float64Array(n * n);
  for (let i = 0; i < n; i++) for (let j = 0; j < n; j++) T[j * n + i] = A[i * n + j];
  return T;
}

function maxAbsDiff(A, B) {
  let d = 0;
  for (let i = 0; i < A.length; i++) d = Math.max(d, Math.abs(A[i] - B[i]));
  return d;
}

test("matmul: a product worked by hand, and the definition on a 7 x 7 with zeros", () => {
  assert.deepEqual([...la.matmul([1, 2, 3, 4], [5, 6, 7, 8], 2)], [19, 22, 43, 50]);
  const A = randomMatrix(7, 1);
  for (let i = 0; i < 49; i += 3) A[i] = 0; // matmul skips zeros of A
  const B = randomMatrix(7, 2);
  assert.ok(maxAbsDiff(la.matmul(A, B, 7), product(A, B, 7)) < 1e-15);
});

test("solve: P X = Q to 1e-13 (residual), and a system that needs a row swap", () => {
  // [[0, 1], [1, 0]] X = [[2, 3], [4, 5]] has X = [[4, 5], [2, 3]]; no pivot-free elimination solves it
  assert.deepEqual([...la.solve([0, 1, 1, 0], [2, 3, 4, 5], 2)], [4, 5, 2, 3]);
  for (const n of [3, 8, 20]) {
    const P = randomMatrix(n, 10 + n);
    for (let i = 0; i < n; i++) P[i * n + i] += n; // diagonally dominant: well conditioned
    const Q = randomMatrix(n, 20 + n);
    const X = la.solve(P, Q, n);
    assert.ok(maxAbsDiff(product(P, X, n), Q) < 1e-13, `n = ${n}`);
  }
});

test("expm: rotations exp([[0, -t], [t, 0]]) = [[cos t, -sin t], [sin t, cos t]] and exp(diag) = diag(exp)", () => {
  // t = 0.01 to 30 crosses every Pade degree (3 to 13) and the scaling-and-squaring branch
  for (const t of [0.01, 0.2, 0.9, 2, 5, 12, 30]) {
    const E = la.expm(Float64Array.from([0, -t, t, 0]), 2);
    const want = [Math.cos(t), -Math.sin(t), Math.sin(t), Math.cos(t)];
    assert.ok(maxAbsDiff(E, want) < 1e-13 * Math.max(1, t), `t = ${t}: ${[...E]}`);
  }
  const d = [-3, -0.5, 0, 1.5];
  const D = new Float64Array(16);
  d.forEach((v, i) => { D[i * 4 + i] = v; });
  const E = la.expm(D, 4);
  d.forEach((v, i) => assert.ok(Math.abs(E[i * 4 + i] - Math.exp(v)) <= 1e-14 * Math.exp(v), `exp(${v})`));
  assert.equal(la.expm(new Float64Array(0), 0).length, 0);
});

test("hessenberg: H = Q^T M Q with Q orthogonal and H zero below the subdiagonal", () => {
  for (const n of [1, 2, 5, 12]) {
    const M = randomMatrix(n, 30 + n);
    const { H, apply } = la.hessenberg(M, n);
    // apply(e_j) = Q^T e_j is column j of Q^T, i.e. row j of Q
    const Q = new Float64Array(n * n);
    for (let j = 0; j < n; j++) {
      const e = new Float64Array(n);
      e[j] = 1;
      Q.set(apply(e), j * n);
    }
    const I = new Float64Array(n * n);
    for (let i = 0; i < n; i++) I[i * n + i] = 1;
    assert.ok(maxAbsDiff(product(transpose(Q, n), Q, n), I) < 1e-14, `Q^T Q = I, n = ${n}`);
    assert.ok(maxAbsDiff(product(product(transpose(Q, n), M, n), Q, n), H) < 1e-13, `Q^T M Q = H, n = ${n}`);
    for (let i = 2; i < n; i++) for (let j = 0; j < i - 1; j++) assert.equal(H[i * n + j], 0);
  }
});

test("rowSpans and rowDot: the dot product over each row's nonzeros equals the full one", () => {
  const n = 9;
  const M = randomMatrix(n, 7);
  // block lower triangular, as a cascade's Phi: rows 0-3 use columns 0-3, rows 4-8 all
  for (let i = 0; i < 4; i++) for (let j = 4; j < n; j++) M[i * n + j] = 0;
  M[2 * n + 0] = 0; // a leading zero inside the block
  for (let j = 0; j < n; j++) M[6 * n + j] = 0; // a zero row
  const x = randomMatrix(3, 8).subarray(0, n);
  const { lo, hi } = la.rowSpans(M, n);
  assert.deepEqual([lo[0], hi[0], lo[2], hi[2], lo[6], hi[6], lo[8], hi[8]], [0, 4, 1, 4, 0, 0, 0, 9]);
  for (let i = 0; i < n; i++) {
    let full = 0;
    for (let j = 0; j < n; j++) full += M[i * n + j] * x[j];
    assert.ok(Math.abs(la.rowDot(M, x, i * n, lo[i], hi[i]) - full) < 1e-15, `row ${i}`);
  }
});
