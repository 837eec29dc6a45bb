// fomath.js: the closed-form frequency responses behind the fotools explorers.
//
// A JavaScript port of the formulas in fotools (fractional.py, firstorder.py,
// shapers.py, _carlson.py), so the widgets can redraw in the browser with no
// kernel. tests/js/fomath.test.mjs checks every function against fotools on the
// shared vectors in tests/data/widget_vectors.json (1e-9 relative).
//
// No imports: the Python side inlines this module into each widget's _esm
// (fotools.widgets._esm), because anywidget loads _esm from a Blob URL.
//
// Complex numbers are [re, im] pairs. Polynomials are coefficient arrays,
// highest power first (as in numpy.polyval and python-control).

// ---- first-order forms (eq. 4-8) ------------------------------------------

/** alpha = (1 - q)/(1 + q) (eq. 6, 8 with fotools' sign convention). */
export function alphaFromQ(q) {
  return (1 - q) / (1 + q);
}

/** q = (1 - alpha)/(1 + alpha). */
export function qFromAlpha(alpha) {
  return (1 - alpha) / (1 + alpha);
}

/** First-order band [min(alpha, 1/alpha), max(alpha, 1/alpha)] (Section II-B). */
export function validBand(q) {
  const a = alphaFromQ(q);
  return [Math.min(a, 1 / a), Math.max(a, 1 / a)];
}

/** Radians to degrees. */
export function deg(rad) {
  return (rad * 180) / Math.PI;
}

// ---- complex arithmetic ---------------------------------------------------

export function cmul(a, b) {
  return [a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0]];
}

export function cdiv(a, b) {
  const d = b[0] * b[0] + b[1] * b[1];
  return [(a[0] * b[0] + a[1] * b[1]) / d, (a[1] * b[0] - a[0] * b[1]) / d];
}

export function cabs(a) {
  return Math.hypot(a[0], a[1]);
}

export function carg(a) {
  return Math.atan2(a[1], a[0]);
}

/** z^x on the principal branch, exp(x log z). */
export function cpow(z, x) {
  const r = Math.pow(cabs(z), x);
  const t = x * carg(z);
  return [r * Math.cos(t), r * Math.sin(t)];
}

/** Polynomial value at s = j*w (Horner). */
export function polyAtJw(coeffs, w) {
  let re = 0;
  let im = 0;
  for (const c of coeffs) {
    // (re + j im) * (j w) + c
    const nr = -im * w + c;
    im = re * w;
    re = nr;
  }
  return [re, im];
}

/** Product of two polynomials (numpy.polymul). */
export function polymul(a, b) {
  const out = new Array(a.length + b.length - 1).fill(0);
  a.forEach((x, i) => b.forEach((y, j) => { out[i + j] += x * y; }));
  return out;
}

/** Derivative coefficients of a polynomial (numpy.polyder). */
export function polyder(coeffs) {
  const n = coeffs.length - 1;
  const out = [];
  for (let i = 0; i < n; i++) out.push(coeffs[i] * (n - i));
  return out.length ? out : [0];
}

/** Roots of a real polynomial: exact zeros at the origin, closed forms up to degree 2,
 * Durand-Kerner beyond (the explorers' plants and controllers are of low order). */
export function polyRoots(coeffs) {
  const c = coeffs.slice();
  while (c.length && c[0] === 0) c.shift();
  const roots = [];
  while (c.length > 1 && c[c.length - 1] === 0) {
    c.pop();
    roots.push([0, 0]);
  }
  const n = c.length - 1;
  if (n <= 0) return roots;
  const a = c.map((x) => x / c[0]);
  if (n === 1) {
    roots.push([-a[1], 0]);
    return roots;
  }
  if (n === 2) {
    const disc = a[1] * a[1] - 4 * a[2];
    if (disc >= 0) {
      const r1 = -(a[1] + Math.sign(a[1] || 1) * Math.sqrt(disc)) / 2;
      roots.push([r1, 0], [r1 !== 0 ? a[2] / r1 : 0, 0]);
    } else {
      const im = Math.sqrt(-disc) / 2;
      roots.push([-a[1] / 2, im], [-a[1] / 2, -im]);
    }
    return roots;
  }
  let z = [];
  for (let k = 0; k < n; k++) z.push(cpow([0.4, 0.9], k));
  for (let it = 0; it < 500; it++) {
    let change = 0;
    const next = z.map((zk, k) => {
      let num = [1, 0];
      for (let i = 1; i <= n; i++) num = [num[0] * zk[0] - num[1] * zk[1] + a[i], num[0] * zk[1] + num[1] * zk[0]];
      let den = [1, 0];
      z.forEach((zj, j) => {
        if (j !== k) den = cmul(den, [zk[0] - zj[0], zk[1] - zj[1]]);
      });
      const step = cdiv(num, den);
      change = Math.max(change, cabs(step) / Math.max(1, cabs(zk)));
      return [zk[0] - step[0], zk[1] - step[1]];
    });
    z = next;
    if (change < 1e-16) break;
  }
  return roots.concat(z);
}

function wrap(x) {
  const t = (x + Math.PI) % (2 * Math.PI);
  return (t < 0 ? t + 2 * Math.PI : t) - Math.PI;
}

/** Angle of (j w - r), continuous in w: the branch follows the root's half-plane. */
function rootAngle(r, w) {
  const re = -r[0];
  const im = w - r[1];
  if (re > 0) return Math.atan(im / re);
  if (re < 0) return Math.PI - Math.atan(im / -re);
  return (Math.PI / 2) * Math.sign(im);
}

// ---- loops: rational part x fractional factors x delay ---------------------

/**
 * Prepare a loop for fast evaluation.
 *   spec = {gain, num, den, factors: [{q, a}], offsets: [{q, a, power}], delay}
 * factors are exact (s + a)^q (fotools.FractionalFactor); offsets are exact
 * (s^q + a)^power with power +1 or -1 (the shaper of eq. 9 and eq. 24).
 */
export function makeLoop(spec) {
  const num = spec.num ?? [1];
  const den = spec.den ?? [1];
  return {
    gain: spec.gain ?? 1,
    num,
    den,
    dnum: polyder(num),
    dden: polyder(den),
    zeros: polyRoots(num),
    poles: polyRoots(den),
    factors: spec.factors ?? [],
    offsets: spec.offsets ?? [],
    delay: spec.delay ?? 0,
  };
}

/** L(jw) as a complex pair. */
export function loopAt(loop, w) {
  let H = cdiv(polyAtJw(loop.num, w), polyAtJw(loop.den, w));
  H = [H[0] * loop.gain, H[1] * loop.gain];
  for (const f of loop.factors) H = cmul(H, cpow([f.a, w], f.q));
  for (const o of loop.offsets) {
    const s = cpow([0, w], o.q);
    const t = [s[0] + o.a, s[1]];
    H = o.power < 0 ? cdiv(H, t) : cmul(H, t);
  }
  if (loop.delay) H = cmul(H, [Math.cos(w * loop.delay), -Math.sin(w * loop.delay)]);
  return H;
}

/** Continuous phase in radians (as fotools.ExactLoop.phase_rad: root angles, snapped). */
export function loopPhase(loop, w) {
  let guess = loop.num[0] / loop.den[0] < 0 ? Math.PI : 0;
  for (const z of loop.zeros) guess += rootAngle(z, w);
  for (const p of loop.poles) guess -= rootAngle(p, w);
  const R = cdiv(polyAtJw(loop.num, w), polyAtJw(loop.den, w));
  let phase = guess + wrap(carg(R) - guess) + (loop.gain < 0 ? Math.PI : 0);
  for (const f of loop.factors) phase += f.q * Math.atan2(w, f.a);
  for (const o of loop.offsets) {
    const s = cpow([0, w], o.q);
    phase += Math.sign(o.power) * Math.atan2(s[1], s[0] + o.a);
  }
  return phase - w * loop.delay;
}

/** Analytic d ln L / d ln w (Im: phase slope in rad per neper; Re: magnitude slope). */
export function loopLogDerivative(loop, w) {
  const jw = [0, w];
  const dn = cdiv(polyAtJw(loop.dnum, w), polyAtJw(loop.num, w));
  const dd = cdiv(polyAtJw(loop.dden, w), polyAtJw(loop.den, w));
  let d = cmul(jw, [dn[0] - dd[0], dn[1] - dd[1]]);
  for (const f of loop.factors) {
    const t = cdiv([0, f.q * w], [f.a, w]);
    d = [d[0] + t[0], d[1] + t[1]];
  }
  for (const o of loop.offsets) {
    // d ln(s^q + a)/d ln s = q s^q / (s^q + a)
    const s = cpow(jw, o.q);
    const t = cdiv([o.q * s[0], o.q * s[1]], [s[0] + o.a, s[1]]);
    d = [d[0] + Math.sign(o.power) * t[0], d[1] + Math.sign(o.power) * t[1]];
  }
  return [d[0], d[1] - w * loop.delay];
}

/** Magnitude (dB) and continuous phase (deg) on a frequency grid. */
export function loopBode(loop, omega) {
  const n = omega.length;
  const magDb = new Float64Array(n);
  const phaseDeg = new Float64Array(n);
  for (let i = 0; i < n; i++) {
    magDb[i] = 20 * Math.log10(cabs(loopAt(loop, omega[i])));
    phaseDeg[i] = deg(loopPhase(loop, omega[i]));
  }
  return { magDb, phaseDeg };
}

/** Bisection in log w for f(w) = 0 with a sign change on [lo, hi]. */
export function bisectLog(f, lo, hi, iters = 80) {
  let flo = f(lo);
  for (let i = 0; i < iters; i++) {
    const mid = Math.sqrt(lo * hi);
    const fm = f(mid);
    if (fm === 0) return mid;
    if (Math.sign(fm) === Math.sign(flo)) {
      lo = mid;
      flo = fm;
    } else {
      hi = mid;
    }
    if (hi / lo - 1 < 1e-15) break;
  }
  return Math.sqrt(lo * hi);
}

/** First gain crossover (|L| falls through 1) on the grid, refined; NaN if none. */
export function gainCrossover(loop, omega) {
  const f = (w) => Math.log(cabs(loopAt(loop, w)));
  let prev = f(omega[0]);
  for (let i = 1; i < omega.length; i++) {
    const cur = f(omega[i]);
    if (prev >= 0 && cur < 0) return bisectLog(f, omega[i - 1], omega[i]);
    prev = cur;
  }
  return NaN;
}

/** Phase margin in degrees at the crossover wgc: 180 + phase. */
export function phaseMarginDeg(loop, wgc) {
  return 180 + deg(loopPhase(loop, wgc));
}

/** Phase slope at w in degrees per decade (Im d ln L/d ln w, scaled). */
export function phaseSlopeDegPerDecade(loop, w) {
  return deg(loopLogDerivative(loop, w)[1]) * Math.LN10;
}

/**
 * Widest interval around wgc where the phase stays within tolDeg of its value at
 * wgc, searched on [omega[0], omega[last]]: [lo, hi] in rad/s (edges refined).
 */
export function flatBand(loop, wgc, tolDeg, omega) {
  const p0 = loopPhase(loop, wgc);
  const tol = (tolDeg * Math.PI) / 180;
  const g = (w) => Math.abs(loopPhase(loop, w) - p0) - tol;
  const n = omega.length;
  let i = 0;
  while (i < n && omega[i] < wgc) i++;
  let hi = omega[n - 1];
  for (let k = i; k < n; k++) {
    if (g(omega[k]) > 0) {
      hi = bisectLog(g, k > i ? omega[k - 1] : wgc, omega[k]);
      break;
    }
  }
  let lo = omega[0];
  for (let k = i - 1; k >= 0; k--) {
    if (g(omega[k]) > 0) {
      lo = bisectLog(g, omega[k], k < i - 1 ? omega[k + 1] : wgc);
      break;
    }
  }
  return [lo, hi];
}

// ---- shifted shapers (eq. 9-13) --------------------------------------------

/** First-order realisation of K(s^q + a): K((1 + a alpha)s + (a + alpha))/(alpha s + 1) (eq. 9). */
export function offsetShaperTf(alpha, a, K = 1) {
  return { num: [K * (1 + a * alpha), K * (a + alpha)], den: [alpha, 1] };
}

/** First-order realisation of K(s + a)^q: K(s + alpha + a)/(alpha s + 1 + alpha a) (eq. 11). */
export function shiftedShaperTf(alpha, a, K = 1) {
  return { num: [K, K * (alpha + a)], den: [alpha, 1 + alpha * a] };
}

/** Peak of the phase of a section (s + z)/(s + p), z, p > 0: frequency sqrt(z p),
 * phase atan((p - z)/(2 sqrt(z p))) (negative for z > p, a trough). */
function leadLagPeak(z, p) {
  const w = Math.sqrt(z * p);
  return { omega: w, phaseRad: Math.atan((p - z) / (2 * w)) };
}

/** Peak frequency (eq. 10) and peak phase of K(s^q + a), first order (eq. 9).
 * Zero at (a + alpha)/(1 + a alpha), pole at 1/alpha. The peak phase is
 * atan((1 - alpha^2)/(2 alpha (1 + a alpha) w_r)); eq. 12 as printed lacks the
 * factor (1 + a alpha), which belongs to this form only. */
export function offsetPeak(alpha, a) {
  return leadLagPeak((a + alpha) / (1 + a * alpha), 1 / alpha);
}

/** Peak frequency (eq. 13) and peak phase (eq. 12) of K(s + a)^q, first order (eq. 11).
 * Zero at alpha + a, pole at (1 + alpha a)/alpha. */
export function shiftedPeak(alpha, a) {
  return leadLagPeak(alpha + a, (1 + alpha * a) / alpha);
}

/** Exact K(jw + a)^q (fotools.fractional_response). */
export function fractionalAt(q, a, K, w) {
  const z = cpow([a, w], q);
  return [K * z[0], K * z[1]];
}

/** Exact K((jw)^q + a). */
export function offsetExactAt(q, a, K, w) {
  const s = cpow([0, w], q);
  return [K * (s[0] + a), K * s[1]];
}

// ---- Carlson's iteration ----------------------------------------------------

/**
 * Carlson's approximant of s^q, q = sign * m/p, after n Newton steps, at s = jw,
 * evaluated pointwise (the recurrence composes rational functions, so evaluating
 * it at one s gives the value of the expanded transfer function, without its
 * huge coefficients). The 1/p root comes from
 *   H <- H ((p - 1) H^p + (p + 1) G) / ((p + 1) H^p + (p - 1) G),  H0 = 1, G = s,
 * and is raised to the m-th power (order m ((p + 1)^n - 1)/p); q < 0 is the
 * reciprocal. Returns {value: [re, im], phaseRad} with the phase continuous:
 * the 1/p root's phase stays in (0, pi/2), so it is m * arg(H) exactly.
 */
export function carlsonAt(m, p, n, w, sign = 1) {
  const G = [0, w];
  let H = [1, 0];
  for (let i = 0; i < n; i++) {
    const Hp = cpow(H, p);
    const num = [(p - 1) * Hp[0] + (p + 1) * G[0], (p - 1) * Hp[1] + (p + 1) * G[1]];
    const den = [(p + 1) * Hp[0] + (p - 1) * G[0], (p + 1) * Hp[1] + (p - 1) * G[1]];
    H = cmul(H, cdiv(num, den));
  }
  const mag = Math.pow(cabs(H), sign * m);
  const phaseRad = sign * m * carg(H);
  return { value: [mag * Math.cos(phaseRad), mag * Math.sin(phaseRad)], phaseRad, mag };
}

/** Order of Carlson's approximant of s^(m/p) after n steps: m((p + 1)^n - 1)/p. */
export function carlsonOrder(m, p, n) {
  return (m * (Math.pow(p + 1, n) - 1)) / p;
}

/** Band around 1 rad/s where Carlson's phase is within tolDeg of q*90 deg: [lo, hi].
 * Searched on [wmin, wmax]; an edge at the search limit means "beyond". */
export function carlsonBand(m, p, n, sign, tolDeg, wmin, wmax) {
  const exact = (sign * m * Math.PI) / (2 * p);
  const tol = (tolDeg * Math.PI) / 180;
  const g = (w) => Math.abs(carlsonAt(m, p, n, w, sign).phaseRad - exact) - tol;
  if (g(1) > 0) return [NaN, NaN];
  const steps = 200;
  const edge = (target) => {
    const r = Math.pow(target, 1 / steps);
    let w = 1;
    for (let k = 0; k < steps; k++) {
      const next = w * r;
      if (g(next) > 0) return bisectLog(g, Math.min(w, next), Math.max(w, next));
      w = next;
    }
    return target;
  };
  return [edge(wmin), edge(wmax)];
}

/** n log-spaced frequencies from lo to hi (rad/s). */
export function logspace(lo, hi, n) {
  const out = new Float64Array(n);
  const a = Math.log10(lo);
  const b = Math.log10(hi);
  for (let i = 0; i < n; i++) out[i] = Math.pow(10, a + ((b - a) * i) / (n - 1));
  return out;
}
