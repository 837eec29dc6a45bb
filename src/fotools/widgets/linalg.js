// linalg.js: dense linear algebra for the in-page simulations (gain.js via simulate.js).
//
// Matrices are row-major Float64Array, n x n. No imports of its own; the Python side
// inlines it into the widget's _esm (fotools.widgets._esm). tests/js/gain.test.mjs
// checks expm against scipy.linalg.expm (every Pade degree) and the simulations built
// on these routines against fotools.closed_loop_step.

/** The product A B of two n x n matrices (skips the zeros of A). Each entry of C sums
 * a_ik b_kj over k in order; the inner loop is unrolled by four (the same sums, about
 * 1.7 times faster in V8). */
export function matmul(A, B, n) {
  const C = new Float64Array(n * n);
  for (let i = 0; i < n; i++) {
    const ri = i * n;
    for (let k = 0; k < n; k++) {
      const a = A[ri + k];
      if (a === 0) continue;
      const rk = k * n;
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

/** The row vector w times the n x n matrix M, into out (length n). */
export function vecMat(w, M, n, out = new Float64Array(n)) {
  out.fill(0);
  for (let i = 0; i < n; i++) {
    const a = w[i];
    if (a === 0) continue;
    const ri = i * n;
    for (let j = 0; j < n; j++) out[j] += a * M[ri + j];
  }
  return out;
}

/** M^(2^k) of an n x n matrix, by k squarings. */
export function squarings(M, n, k) {
  let P = M;
  for (let i = 0; i < k; i++) P = matmul(P, P, n);
  return P;
}

/** The 1-norm (largest column sum of magnitudes) of an n x n matrix. */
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
export function solve(P, Q, n) {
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
  return squarings(solve(lin([[1, V], [-1, U]]), lin([[1, V], [1, U]]), n), n, s);
}

/** Row ranges [lo, hi) of the nonzeros of a row-major n x n matrix (a cascade's Phi is
 * block triangular: the products skip the zeros). */
export function rowSpans(M, n) {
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
export function rowDot(M, x, row, a, b) {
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
