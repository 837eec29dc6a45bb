// fomath.js: the one evaluator of the explorers' loops, a product of factors. Python
// describes a loop as a list of factors (fotools.widgets.describe: the rational part,
// FractionalFactor, OffsetFactor, ZpkFactor, FopidFactor, delay); an explorer adds the
// factors its sliders move (stage, gain) and evaluates the product at s = jw: value,
// continuous phase and logarithmic derivative, term by term as fotools.Loop sums them
// (tests/js/fomath.test.mjs: against fotools on tests/data/widget_vectors.json). No imports
// (fotools.widgets._esm inlines it). Complex numbers are [re, im] pairs; polynomials are
// coefficient arrays, highest power first (as in numpy.polyval).

const add = (a, b) => [a[0] + b[0], a[1] + b[1]];
const mul = (a, b) => [a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0]];
const scale = (a, k) => [k * a[0], k * a[1]];
const arg = (z) => Math.atan2(z[1], z[0]);
function div(a, b) {
  const d = b[0] * b[0] + b[1] * b[1];
  return [(a[0] * b[0] + a[1] * b[1]) / d, (a[1] * b[0] - a[0] * b[1]) / d];
}
/** z^x on the principal branch, exp(x log z). */
function pow(z, x) {
  const r = Math.pow(Math.hypot(z[0], z[1]), x);
  return [r * Math.cos(x * arg(z)), r * Math.sin(x * arg(z))];
}
const polyval = (c, s) => c.reduce((v, x) => add(mul(v, s), [x, 0]), [0, 0]);
/** The principal value of an angle in [-pi, pi) (fotools._angles.wrap). */
const wrap = (x) => x - 2 * Math.PI * Math.floor((x + Math.PI) / (2 * Math.PI));

/** Radians to degrees. */
export const deg = (rad) => (rad * 180) / Math.PI;

/** Angle of (jw - r), continuous in w: the branch follows the root's half-plane
 * (fotools._angles.root_angle). */
function rootAngle(r, w) {
  const re = -r[0];
  const im = w - r[1];
  return re === 0 ? (Math.PI / 2) * Math.sign(im) : Math.atan(im / re) + (re < 0 ? Math.PI : 0);
}

/** The zeros' angles minus the poles', and the sum of +-jw/(jw - r): the phase and the
 * logarithmic derivative that the roots of a rational factor contribute at s = jw. */
function roots(f, w) {
  let [phase, re, im] = [0, 0, 0];
  f.zeros.concat(f.poles).forEach((r, k) => {
    const sign = k < f.zeros.length ? 1 : -1;
    const a = -r[0];
    const b = w - r[1];
    const d = (sign * w) / (a * a + b * b); // jw/(jw - r) = w (b + j a)/(a^2 + b^2)
    phase += sign * rootAngle(r, w);
    re += d * b;
    im += d * a;
  });
  return { phase, dlog: [re, im] };
}

/** The low-frequency phase of a rational factor: pi if its Bode gain (the ratio of its
 * lowest coefficients) is negative, less its roots' angles at w = 0 (kept per factor). */
const anchors = new WeakMap();
function anchor(f) {
  const low = (c) => c.filter((x) => x !== 0).pop();
  if (!anchors.has(f)) anchors.set(f, (low(f.num) / low(f.den) < 0 ? Math.PI : 0) - roots(f, 0).phase);
  return anchors.get(f);
}

/** Each kind of factor at s = jw: [value, continuous phase in rad, d ln F/d ln w]. */
const KINDS = {
  // the rational part: its roots' angles from its low-frequency phase, snapped to the
  // angle of N/D, as fotools.Loop.phase_rad does
  rational(f, s, w) {
    const v = div(polyval(f.num, s), polyval(f.den, s));
    const r = roots(f, w);
    const guess = anchor(f) + r.phase;
    return [v, guess + wrap(arg(v) - guess), r.dlog];
  },
  zpk(f, s, w) { // gain prod(s - z)/prod(s - p)
    let v = [f.gain, 0];
    for (const z of f.zeros) v = mul(v, [s[0] - z[0], s[1] - z[1]]);
    for (const p of f.poles) v = div(v, [s[0] - p[0], s[1] - p[1]]);
    const r = roots(f, w);
    return [v, r.phase + (f.gain < 0 ? Math.PI : 0), r.dlog];
  },
  fractional(f, s, w) { // K (s + a)^q
    const sa = add(s, [f.a, 0]);
    return [scale(pow(sa, f.q), f.K), f.q * Math.atan2(w, f.a) + (f.K < 0 ? Math.PI : 0),
      scale(div(s, sa), f.q)];
  },
  offset(f, s) { // (K (s^q + a))^power: the angle of s^q + a lies between 0 and q pi/2
    const sq = pow(s, f.q);
    const inner = scale(add(sq, [f.a, 0]), f.K);
    return [f.power > 0 ? inner : div([1, 0], inner), f.power * arg(inner),
      scale(div(sq, add(sq, [f.a, 0])), f.power * f.q)];
  },
  fopid(f, s) { // Kp + Ki s^-lam + Kd s^mu: every term has a real part >= 0
    let [v, d] = [[0, 0], [0, 0]];
    for (const [k, e] of [[f.Kp, 0], [f.Ki, -f.lam], [f.Kd, f.mu]]) {
      [v, d] = [add(v, scale(pow(s, e), k)), add(d, scale(pow(s, e), e * k))];
    }
    return [v, arg(v), div(d, v)];
  },
  delay: (f, s, w) => [[Math.cos(w * f.L), -Math.sin(w * f.L)], -w * f.L, [0, -w * f.L]],
};

/**
 * The product of the factors at s = jw: {value: [re, im], mag, phase (rad, continuous),
 * dlog: d ln L/d ln w} (the imaginary part of dlog is the phase slope in rad per neper,
 * its real part the magnitude slope).
 */
export function at(factors, w) {
  const [r, s] = [{ value: [1, 0], phase: 0, dlog: [0, 0] }, [0, w]];
  for (const f of factors) {
    if (!KINDS[f.kind]) throw new Error(`unknown factor kind ${f.kind}`);
    const [v, p, d] = KINDS[f.kind](f, s, w);
    r.value = mul(r.value, v);
    r.phase += p;
    r.dlog = add(r.dlog, d);
  }
  r.mag = Math.hypot(r.value[0], r.value[1]);
  return r;
}

/** Magnitude (dB) and continuous phase (deg) of the product on a frequency grid. */
export function bode(factors, omega) {
  const r = Array.from(omega, (w) => at(factors, w));
  return { magDb: Float64Array.from(r, (x) => 20 * Math.log10(x.mag)),
    phaseDeg: Float64Array.from(r, (x) => deg(x.phase)) };
}

// ---- factors that the sliders move ------------------------------------------------

/** alpha = (1 - q)/(1 + q) of the first-order form (eq. 6, 8), and q from alpha. */
export const alphaFromQ = (q) => (1 - q) / (1 + q);
export const qFromAlpha = (alpha) => (1 - alpha) / (1 + alpha);
/** A constant gain K, as a factor. */
export const gain = (K) => ({ kind: "zpk", zeros: [], poles: [], gain: K });
/** The first-order section (num[0] s + num[1])/(den[0] s + den[1]), as a factor. */
const section = (num, den) => ({ kind: "rational", num, den, zeros: [[-num[1] / num[0], 0]],
  poles: [[-den[1] / den[0], 0]] });

/** One shaper stage as a factor: exact, K(s^q + a)^power ("offset", OffsetFactor) or
 * K(s + a)^(power q) ("shifted", FractionalFactor); or its first-order realisation
 * (fotools.shapers), eq. 9: K((1 + a alpha)s + (a + alpha))/(alpha s + 1), and eq. 11:
 * K(s + alpha + a)/(alpha s + 1 + alpha a), inverted for power -1. */
export function stage({ q, a, form, power = 1, K = 1 }, firstOrder = false) {
  if (!firstOrder) {
    return form === "offset" ? { kind: "offset", q, a, K, power } : { kind: "fractional", q: power * q, a, K };
  }
  const al = alphaFromQ(q);
  const [num, den] = form === "offset" ? [[K * (1 + a * al), K * (a + al)], [al, 1]]
    : [[K, K * (al + a)], [al, 1 + al * a]];
  return power > 0 ? section(num, den) : section(den, num);
}

// ---- measured on the product: crossover and flat band (fotools.isodamping) -----------

/** Bisection in log w for f(w) = 0 with a sign change on [lo, hi]. */
export function bisectLog(f, lo, hi) {
  let flo = f(lo);
  for (let i = 0; i < 80 && hi / lo - 1 >= 1e-15; i++) {
    const mid = Math.sqrt(lo * hi);
    const fm = f(mid);
    if (fm === 0) return mid;
    if (Math.sign(fm) === Math.sign(flo)) [lo, flo] = [mid, fm];
    else hi = mid;
  }
  return Math.sqrt(lo * hi);
}

/** The first gain crossover (|L| falls through 1 between two grid points, magDb the
 * magnitude there, from bode), refined; NaN if none. */
export function gainCrossover(factors, omega, magDb) {
  const i = magDb.findIndex((v, k) => k > 0 && magDb[k - 1] >= 0 && v < 0);
  return i < 0 ? NaN : bisectLog((w) => Math.log(at(factors, w).mag), omega[i - 1], omega[i]);
}

/**
 * Widest interval around wgc where the phase stays within tolDeg of its value at
 * wgc, searched on [omega[0], omega[last]]: [lo, hi] in rad/s (edges refined).
 */
export function flatBand(factors, wgc, tolDeg, omega) {
  const p0 = at(factors, wgc).phase;
  const g = (w) => Math.abs(at(factors, w).phase - p0) - (tolDeg * Math.PI) / 180;
  // walk the grid out from wgc; the first point beyond the tolerance brackets the edge
  const edge = (ws, end) => {
    let prev = wgc;
    for (const w of ws) {
      if (g(w) > 0) return bisectLog(g, Math.min(prev, w), Math.max(prev, w));
      prev = w;
    }
    return end;
  };
  const grid = Array.from(omega);
  const above = grid.filter((w) => w >= wgc);
  const below = grid.filter((w) => w < wgc).reverse();
  return [edge(below, grid[0]), edge(above, grid[grid.length - 1])];
}

/** n log-spaced frequencies from lo to hi (rad/s). */
export function logspace(lo, hi, n) {
  const [a, b] = [Math.log10(lo), Math.log10(hi)];
  return Float64Array.from({ length: n }, (_, i) => Math.pow(10, a + ((b - a) * i) / (n - 1)));
}
