// linalg.js: dense row-major n x n Float64Array matrices for the in-page simulations
// (gain.js via simulate.js); no imports (fotools.widgets._esm inlines it). Checked by
// tests/js/linalg.test.mjs (closed forms) and tests/js/gain.test.mjs (scipy.linalg.expm).

/** The entries row .. row + n - 1 of M times x[0 .. n - 1] (four partial sums). */
export function dot(M, x, row, n) {
  let s0 = 0;
  let s1 = 0;
  let s2 = 0;
  let s3 = 0;
  let l = 0;
  for (; l + 3 < n; l += 4) {
    s0 += M[row + l] * x[l];
    s1 += M[row + l + 1] * x[l + 1];
    s2 += M[row + l + 2] * x[l + 2];
    s3 += M[row + l + 3] * x[l + 3];
  }
  for (; l < n; l++) s0 += M[row + l] * x[l];
  return (s0 + s1) + (s2 + s3);
}

/** The product A B of two n x n matrices (skips the zeros of A; the inner loop is
 * unrolled by four, the same sums about 1.7 times faster in V8). */
export function matmul(A, B, n) {
  const C = new Float64Array(n * n);
  for (let i = 0; i < n; i++) {
    const ri = i * n;
    for (let k = 0; k < n; k++) {
      const a = A[ri + k];
      const rk = k * n;
      if (a === 0) continue;
      let j = 0;
      for (; j + 3 < n; j += 4) {
        C[ri + j] += a * B[rk + j];
        C[ri + j + 1] += a * B[rk + j + 1];
        C[ri + j + 2] += a * B[rk + j + 2];
        C[ri + j + 3] += a * B[rk + j + 3];
      }
      for (; j < n; j++) C[ri + j] += a * B[rk + j];
    }
  }
  return C;
}

/** The row vector w times the n x n matrix M. */
export function vecMat(w, M, n) {
  const out = new Float64Array(n);
  for (let i = 0; i < n; i++) if (w[i] !== 0) for (let j = 0; j < n; j++) out[j] += w[i] * M[i * n + j];
  return out;
}

/** exp(A) of an n x n matrix: scaling and squaring around a Taylor series. A is halved s
 * times until its 1-norm is at most 1/8; there the series to the power 10 errs by less
 * than (1/8)^11/11! = 3e-18, below the rounding; the sum is then squared s times (Higham
 * 2005 bounds both steps; scipy.linalg.expm scales the same way around a Pade form). */
export function expm(A, n) {
  const cols = new Float64Array(n);
  A.forEach((v, k) => { cols[k % n] += Math.abs(v); });
  const norm = Math.max(0, ...cols);
  const s = norm > 0.125 ? Math.ceil(Math.log2(norm / 0.125)) : 0;
  const X = A.map((v) => v / 2 ** s);
  let E = Float64Array.from(X);
  for (let i = 0; i < n; i++) E[i * n + i] += 1;
  let term = X;
  for (let k = 2; k <= 10; k++) {
    term = matmul(term, X, n).map((v) => v / k);
    for (let i = 0; i < n * n; i++) E[i] += term[i];
  }
  for (let i = 0; i < s; i++) E = matmul(E, E, n);
  return E;
}
