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

test("expm: rotations exp([[0, -t], [t, 0]]) = [[cos t, -sin t], [sin t, cos t]] and exp(diag) = diag(exp)", () => {
  // t = 0.01 to 30: no scaling (t <= 1/8) and up to 8 squarings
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

test("dot and vecMat: a row of M times x, and w M, equal the sums by the definition", () => {
  const n = 9;
  const M = randomMatrix(n, 7);
  for (let j = 0; j < n; j++) M[6 * n + j] = 0; // a zero row (vecMat skips it)
  const x = randomMatrix(3, 8).subarray(0, n);
  for (let i = 0; i < n; i++) {
    let full = 0;
    for (let j = 0; j < n; j++) full += M[i * n + j] * x[j];
    assert.ok(Math.abs(la.dot(M, x, i * n, n) - full) < 1e-15, `row ${i}`);
  }
  assert.equal(la.dot(M, x, 0, 0), 0);
  const w = la.vecMat(x, M, n);
  for (let j = 0; j < n; j++) {
    let full = 0;
    for (let i = 0; i < n; i++) full += x[i] * M[i * n + j];
    assert.ok(Math.abs(w[j] - full) < 1e-15, `column ${j}`);
  }
});
