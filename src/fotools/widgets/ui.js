// ui.js: controls and SVG plots shared by the fotools explorers.
//
// No imports (inlined into each widget's _esm by fotools.widgets._esm).
// Plots are SVG with a viewBox, so they scale to a phone-width screen.

const SVG = "http://www.w3.org/2000/svg";

/** Line colours, each with a contrast of at least 4.5:1 against white and against the
 * light grey (#ced6dd) that widget outputs sit on in the dark colour mode, so a curve
 * (WCAG 1.4.11, 3:1) and the same colour as text (1.4.3, 4.5:1) are legible in both
 * modes. tests/js/ui.test.mjs checks every colour. */
export const COLORS = ["#1f5f99", "#b0211f", "#1a651a", "#6a3d9a", "#8a4b00"];

/** Colour of the shaded band's edges and of its legend swatch (the band's own fill is a
 * light tint, so its edges carry the contrast). */
export const BAND_EDGE = "#1d6b5a";

/** Background colours the explorers are drawn on: white, and the light grey a widget
 * output has in the theme's dark mode. */
export const BACKGROUNDS = ["#ffffff", "#ced6dd"];

/** An SVG element with the given attributes and text (the one SVG helper of every explorer). */
export function svgEl(tag, attrs = {}, text = "") {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  if (text) e.textContent = text;
  return e;
}

/** An <svg> of width x height user units, appended to parent: as wide as its container
 * and no wider than width (px), scaling with it. */
export function svgBox(parent, width, height, attrs) {
  const svg = svgEl("svg", { viewBox: `0 0 ${width} ${height}`, width: "100%", preserveAspectRatio: "xMidYMid meet",
    ...attrs });
  Object.assign(svg.style, { maxWidth: `${width}px`, display: "block" });
  parent.appendChild(svg);
  return svg;
}

/** An id unique on the page (clip paths, radio groups), beginning with prefix. */
function uid(prefix) {
  return `${prefix}-${Math.random().toString(36).slice(2)}`;
}

/** An HTML element with the given attributes, text and inline style. */
function el(tag, attrs = {}, text = "", style = {}) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  if (text) e.textContent = text;
  Object.assign(e.style, style);
  return e;
}

/** Clamp x into [lo, hi]: {value, message}, the message naming the parameter, the bound
 * and the value received (empty if x was inside). */
export function clamp(x, lo, hi, name) {
  if (!Number.isFinite(x)) return { value: lo, message: `${name} must be a number; set to ${short(lo)}` };
  if (x < lo) return { value: lo, message: `${name} = ${short(x)} is below ${short(lo)}; clamped to ${short(lo)}` };
  if (x > hi) return { value: hi, message: `${name} = ${short(x)} is above ${short(hi)}; clamped to ${short(hi)}` };
  return { value: x, message: "" };
}

/** Format a number for the live readouts. */
export function fmt(x, digits = 4) {
  if (!Number.isFinite(x)) return "n/a";
  if (x !== 0 && (Math.abs(x) >= 1e5 || Math.abs(x) < 1e-3)) return x.toExponential(digits - 1);
  return x.toPrecision(digits);
}

/** A number for a message: 4 significant digits, no float noise (7.438e-5, not
 * 0.00007438158792232628). */
export function short(x) {
  return Number.isFinite(x) ? String(+x.toPrecision(4)) : String(x);
}

/** Plot geometry (SVG user units): the left margin holds the y tick labels, right-aligned
 * at left - 4, and the rotated y title, centred at titleX. */
export const AXIS = { left: 66, titleX: 10, tickFont: 11, titleFont: 12 };

/** A y tick label of at most 7 characters: large and tiny values in exponent form, so that
 * no label reaches the axis title (-60000 is "-6e4"). */
export function tickLabel(t) {
  if (t === 0) return "0";
  const big = Math.abs(t) >= 1e4;
  if (big || Math.abs(t) < 1e-2) {
    const [mant, exp] = t.toExponential(big ? 2 : 1).split("e");
    return `${+mant}e${+exp}`;
  }
  return String(+t.toPrecision(4));
}

/** The smallest "nice" number f 10^k >= v (v > 0), f one of factors. */
export function niceAbove(v, factors = [1, 2, 5, 10]) {
  const mag = Math.pow(10, Math.floor(Math.log10(v)));
  return factors.map((f) => f * mag).find((s) => s >= v);
}

/** "Nice" ticks for a linear axis. */
export function linTicks(lo, hi, count = 5) {
  const span = hi - lo || 1;
  const raw = span / count;
  const step = niceAbove(raw) || raw;
  const out = [];
  for (let t = Math.ceil(lo / step) * step; t <= hi + 1e-9 * span; t += step) out.push(+t.toPrecision(12));
  return out;
}

/** SVG path data for a polyline through (sx(x[i]), sy(y[i])), i in [from, to); non-finite
 * points break the line. Where the samples are denser than two per unit of x (a pixel),
 * each unit's column keeps its first, lowest, highest and last sample, in order: the
 * drawn line covers the same pixels with a few points per column instead of every
 * sample (a 3,000-step response on a 500 px axis). */
export function pathData(x, y, sx, sy, from = 0, to = x.length) {
  let d = "";
  let pen = false;
  const put = (i) => {
    d += (pen ? "L" : "M") + sx(x[i]).toFixed(2) + "," + sy(y[i]).toFixed(2);
    pen = true;
  };
  const span = to - from > 1 ? Math.abs(sx(x[to - 1]) - sx(x[from])) : 0;
  if (!(to - from > 2 * span + 4)) {
    for (let i = from; i < to; i++) {
      if (Number.isFinite(y[i])) put(i);
      else pen = false;
    }
    return d;
  }
  let col = NaN;
  let first = -1;
  let lo = -1;
  let hi = -1;
  let last = -1;
  const flush = () => {
    if (first < 0) return;
    let prev = -1;
    for (const i of [first, lo, hi, last].sort((a, b) => a - b)) {
      if (i !== prev) put(i);
      prev = i;
    }
    first = -1;
  };
  for (let i = from; i < to; i++) {
    if (!Number.isFinite(y[i])) {
      flush();
      pen = false;
      continue;
    }
    const c = Math.floor(sx(x[i]));
    if (c !== col || first < 0) {
      flush();
      col = c;
      first = lo = hi = i;
    }
    if (y[i] < y[lo]) lo = i;
    if (y[i] > y[hi]) hi = i;
    last = i;
  }
  flush();
  return d;
}

/**
 * A plot of series over the abscissae x: a log axis of frequency (the default), or a
 * linear one (xscale "linear", e.g. time), showing xlim (default: the ends of x).
 * ylim fixes the y-limits (default: fitted to each draw's data); label is the plot's
 * accessible name (default: ylabel); note: {cls, color} adds a status text in the top
 * right corner of the axes. plot.draw({series: [{y, color, dash, width, opacity, key}],
 * bands: [[lo, hi, color]], vlines: [[x, color]], hlines: [[y, color, dash]],
 * points: [[x, y, color]], ylim, note}) redraws it; a series with y null is not drawn, and
 * a vline [x, color, dash] is dashed "3 3" unless dash says otherwise. Only the samples
 * inside xlim (and one beyond each end) are drawn, and a series whose y array and
 * y-limits are those of the previous draw keeps its path (the faint traces of a step
 * plot are drawn once).
 */
export function makePlot(parent, { x, xlabel, ylabel, width = 560, height = 220, cls, xscale = "log", xlim,
  ylim: fixedYlim, label = ylabel, note }) {
  width = fitWidth(parent, width);
  // the axes' edges: left, right, top, bottom
  const [L, R, T, B] = [AXIS.left, width - 12, 10, height - 36];
  const svg = svgBox(parent, width, height, { class: `fo-plot ${cls || ""}`, role: "img", "aria-label": label });
  const log = xscale === "log";
  const [x0, x1] = xlim || [x[0], x[x.length - 1]];
  const fx = log ? Math.log10 : (v) => v;
  const fx0 = fx(x0);
  const fx1 = fx(x1);
  const sx = (v) => L + ((fx(v) - fx0) / (fx1 - fx0)) * (R - L);
  const area = { x: L, y: T, width: R - L, height: B - T };
  const clipId = uid("fo-clip");
  svg.appendChild(svgEl("clipPath", { id: clipId })).appendChild(svgEl("rect", area));
  const layers = {};
  for (const name of ["bands", "grid", "axes", "lines", "marks"]) {
    layers[name] = svg.appendChild(svgEl("g", { class: `fo-${name}` }));
    if (name === "lines" || name === "marks") layers[name].setAttribute("clip-path", `url(#${clipId})`);
  }
  const add = (layer, tag, attrs, text) => layers[layer].appendChild(svgEl(tag, attrs, text));
  // static x grid: decades (log), or nice ticks (linear)
  const xticks = [];
  if (log) for (let e = Math.ceil(fx0); e <= Math.floor(fx1); e++) xticks.push([Math.pow(10, e), `1e${e}`]);
  else for (const v of linTicks(x0, x1)) xticks.push([v, tickLabel(v)]);
  for (const [v, text] of xticks) {
    add("axes", "line", { x1: sx(v), x2: sx(v), y1: T, y2: B, stroke: log ? "#ddd" : "#eee" });
    add("axes", "text", { x: sx(v), y: B + 14, "text-anchor": "middle", "font-size": AXIS.tickFont }, text);
  }
  add("axes", "text", { x: (L + R) / 2, y: height - 4, "text-anchor": "middle", "font-size": AXIS.titleFont }, xlabel);
  add("axes", "text", {
    x: AXIS.titleX, y: (T + B) / 2, "text-anchor": "middle", "font-size": AXIS.titleFont,
    "dominant-baseline": "central", class: "fo-ytitle", transform: `rotate(-90 ${AXIS.titleX} ${(T + B) / 2})`,
  }, ylabel);
  add("axes", "rect", { ...area, fill: "none", stroke: "#666" });
  const noteText = note && svg.appendChild(svgEl("text", { x: R - 6, y: T + 16, "text-anchor": "end",
    "font-size": AXIS.titleFont, fill: note.color, class: note.cls }));
  const paths = [];
  const drawn = [];  // per path: the y array and y-limits its "d" was made from
  const inX = (X) => Number.isFinite(X) && X >= x0 && X <= x1;
  // the samples drawn: those inside [x0, x1], and one beyond each end
  let i0 = 0;
  while (i0 + 1 < x.length && x[i0 + 1] < x0) i0++;
  let i1 = x.length;
  while (i1 - 1 > i0 + 1 && x[i1 - 2] > x1) i1--;

  function draw({ series = [], bands = [], vlines = [], hlines = [], points = [], ylim = fixedYlim, note: text = "" }) {
    let lo = Infinity;
    let hi = -Infinity;
    if (ylim) [lo, hi] = ylim;
    else {
      for (const s of series) if (s.y) for (const v of s.y) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
      if (!Number.isFinite(lo)) [lo, hi] = [-1, 1];
      const pad = 0.06 * (hi - lo || 1);
      lo -= pad;
      hi += pad;
    }
    const span = hi - lo;
    // values far outside the axes are pinned just beyond them (the clip path hides them)
    const sy = (v) => T + ((hi - Math.min(Math.max(v, lo - span), hi + span)) / span) * (B - T);
    for (const name of ["grid", "bands", "marks"]) layers[name].replaceChildren();
    for (const t of linTicks(lo, hi)) {
      add("grid", "line", { x1: L, x2: R, y1: sy(t), y2: sy(t), stroke: "#eee" });
      add("grid", "text", { x: L - 4, y: sy(t) + 4, "text-anchor": "end", "font-size": AXIS.tickFont, class: "fo-ytick" },
        tickLabel(t));
    }
    for (const [Y, color, dash] of hlines) {
      if (Y >= lo && Y <= hi) {
        add("grid", "line", { x1: L, x2: R, y1: sy(Y), y2: sy(Y), stroke: color || "#666", "stroke-dasharray": dash || "2 3" });
      }
    }
    for (const [a, b, color] of bands) {
      const A = Math.max(sx(a), L);
      const E = Math.min(sx(b), R);
      if (!(Number.isFinite(a) && Number.isFinite(b) && E > A)) continue;
      add("bands", "rect", { x: A, y: T, width: E - A, height: B - T, fill: color || "#cde", opacity: 0.5, class: "fo-band" });
      for (const X of [A, E]) {
        add("bands", "line", { x1: X, x2: X, y1: T, y2: B, stroke: BAND_EDGE, "stroke-width": 1.5, class: "fo-band-edge" });
      }
    }
    while (paths.length < series.length) paths.push(add("lines", "path", { fill: "none", "stroke-width": 2 }));
    paths.forEach((p, i) => {
      const s = series[i];
      const y = s ? s.y : null;
      const last = drawn[i];
      if (!(last && last.y === y && y && last.lo === lo && last.hi === hi)) {
        p.setAttribute("d", y ? pathData(x, y, sx, sy, i0, i1) : "");
        drawn[i] = { y, lo, hi };
      }
      if (!s) return;
      p.setAttribute("stroke", s.color || COLORS[i % COLORS.length]);
      p.setAttribute("stroke-width", s.width || 2);
      if (s.opacity !== undefined) p.setAttribute("opacity", s.opacity);
      p.setAttribute("stroke-dasharray", s.dash || "");
      p.setAttribute("class", `fo-line fo-line-${s.key ?? i}`);
    });
    for (const [X, color, dash] of vlines) {
      if (inX(X)) add("marks", "line", { x1: sx(X), x2: sx(X), y1: T, y2: B, stroke: color || "#555", "stroke-dasharray": dash || "3 3" });
    }
    for (const [X, Y, color] of points) {
      if (inX(X) && Number.isFinite(Y)) add("marks", "circle", { cx: sx(X), cy: sy(Y), r: 4, fill: color || "#000" });
    }
    if (noteText) noteText.textContent = text;
  }
  return { svg, draw };
}

/** The phase and magnitude plots of a Bode diagram over the frequencies x (rad/s), the
 * magnitude plot in magParent (default: the same parent). */
export function bodePlots(parent, x, magParent = parent) {
  return [makePlot(parent, { x, xlabel: "omega (rad/s)", ylabel: "phase (deg)", cls: "fo-phase" }),
    makePlot(magParent, { x, xlabel: "omega (rad/s)", ylabel: "magnitude (dB)", cls: "fo-mag", height: 180 })];
}

/** Fixed y-limits around the first data drawn, padded by pad (dB): a gain slider then
 * moves the curve against the axes instead of relabelling them. */
export function paddedLimits(ys, pad) {
  let lo = Infinity;
  let hi = -Infinity;
  for (const y of ys) for (const v of y) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  if (!Number.isFinite(lo)) return [-pad, pad];
  return [Math.floor((lo - pad) / 10) * 10, Math.ceil((hi + pad) / 10) * 10];
}

/** A legend line under a plot: for each item a short line in its colour (dashed when
 * dash is true, dotted when it is "dotted") and its name in the text colour of the page. */
export function legend(parent, items) {
  const d = el("div", { class: "fo-legend" }, "", { fontSize: "0.85em" });
  for (const [name, color, dash] of items) {
    const s = el("span", { class: "fo-legend-item" }, "", { marginRight: "1em", whiteSpace: "normal" });
    const sw = el("span", { class: "fo-swatch", "aria-hidden": "true", "data-color": color }, "", {
      display: "inline-block", width: "1.6em", marginRight: "0.3em", verticalAlign: "middle",
      borderTop: `3px ${dash === "dotted" ? "dotted" : dash ? "dashed" : "solid"} ${color}` });
    s.append(sw, document.createTextNode(name));
    d.appendChild(s);
  }
  parent.appendChild(d);
  return d;
}

/** The width (SVG user units) a plot is drawn at: its natural width, or the width of
 * its container when that is narrower (a phone), so that tick labels keep their font
 * size instead of being scaled down with the whole drawing. */
export function fitWidth(parent, width, minWidth = 300) {
  const avail = (parent && parent.clientWidth) || (typeof window !== "undefined" ? window.innerWidth - 32 : width);
  return Math.round(Math.min(width, Math.max(minWidth, avail)));
}

/** A log slider's position mapping (spread it into slider's options). */
export const LOG = { toSlider: Math.log10, fromSlider: (x) => Math.pow(10, x) };

/** Text for a slider's aria-valuetext: the value (not the slider position) and its unit.
 * A unit given as [singular, plural] agrees with the value: "1 step", "3 steps". */
export function valueText(v, unit = "", digits = 4) {
  const text = Number.isInteger(v) ? String(v) : fmt(v, digits);
  const name = Array.isArray(unit) ? unit[v === 1 ? 0 : 1] : unit;
  return `${text}${name ? ` ${name}` : ""}`;
}

/** Whether a number box showing b (digits + 2 significant digits, as slider boxes show
 * their values) would show a: the box's own displayed value stands for the value. */
export function sameShown(a, b, digits = 4) {
  return Number.isFinite(a) && Number.isFinite(b) && +a.toPrecision(digits + 2) === +b.toPrecision(digits + 2);
}

/** The value of a slider position: fromSlider(position), except that a position within
 * half a step of either end gives that end exactly. A browser rounds the last position
 * down to a whole number of steps, so log10(3) = 0.47712 ends at 0.477, which would give
 * 10^0.477 - 1 = 1.9997 instead of 2. */
export function positionValue(pos, { min, max, step, toSlider, fromSlider }) {
  const lo = toSlider(min);
  const hi = toSlider(max);
  const s = Number(step) || 0;
  if (s > 0 && pos > hi - s + 1e-9 * s) return max;
  if (pos <= lo + s / 2 + 1e-12 * Math.abs(lo)) return min;
  return fromSlider(pos);
}

/** Minimum height (CSS px) of every pointer target of the explorers (WCAG 2.2, 2.5.8). */
export const TARGET_PX = 24;

/**
 * A labelled slider with a number box. Typed values outside [min, max] are clamped
 * and onMessage(text) is called with the reason. toSlider/fromSlider map a value to
 * the slider position (e.g. log10 for a log slider). whole: the value is a whole number
 * (a typed 2.5 is rounded, and the message says so); unit may be [singular, plural].
 * An empty or unparsable box keeps the previous value and says why; typing the value
 * the box shows (rounded to digits + 2 significant digits) keeps the exact value.
 */
export function slider(parent, { name, label, min, max, step, value, toSlider = (v) => v, fromSlider = (v) => v, digits = 4,
  unit = "", whole = false, text = (v) => valueText(v, unit, digits) },
  onChange, onMessage) {
  const row = el("div", { class: "fo-control", "data-name": name }, "", {
    display: "flex", flexWrap: "wrap", alignItems: "center", gap: "0.5em", margin: "0.2em 0" });
  const lab = el("label", {}, label, { minWidth: "5.5em" });
  const range = el("input", {
    type: "range", min: toSlider(min), max: toSlider(max), step: step, "aria-label": label, "data-name": name,
  }, "", { flex: "1 1 6em", height: `${TARGET_PX}px`, margin: "0" });  // label, slider, box: one line at 390 px
  const box = el("input", { type: "number", step: "any", "aria-label": `${label} value`, "data-name": name }, "",
    { width: "6.5em", minHeight: `${TARGET_PX}px`, boxSizing: "border-box" });
  const note = el("span", { class: "fo-note" }, "", { fontSize: "0.85em", color: "#555" });
  row.append(lab, range, box, note);
  parent.appendChild(row);
  // a slider whose range is a single value cannot move: show the value, say why
  const fixed = !(toSlider(max) > toSlider(min));
  if (fixed) {
    range.hidden = true;
    range.style.display = "none";
    box.readOnly = true;
    const why = el("span", { class: "fo-fixed" }, `fixed: only ${fmt(min, digits)} is possible here`,
      { fontSize: "0.85em" });
    row.insertBefore(why, note);
  }
  const ends = { min, max, step, toSlider, fromSlider };
  let current = value;
  const set = (v, note_ = "") => {
    current = v;
    range.value = String(toSlider(v));
    range.setAttribute("aria-valuetext", text(v));
    box.value = String(+v.toPrecision(digits + 2));
    note.textContent = note_;
  };
  set(value);
  // a valid value clears the message line (onMessage("")) before onChange, which may
  // set a message of its own
  range.addEventListener("input", () => {
    const v = positionValue(parseFloat(range.value), ends);
    range.setAttribute("aria-valuetext", text(v));
    box.value = String(+v.toPrecision(digits + 2));
    onMessage("");
    onChange(v);
  });
  box.addEventListener("change", () => {
    const typed = String(box.value).trim();
    const raw = typed === "" ? NaN : Number(typed);
    if (!Number.isFinite(raw)) {  // keep the value; say why (a number box gives "" for "abc")
      const bad = (box.validity && box.validity.badInput) || typed !== "";
      const kept = current;
      set(kept, note.textContent);
      onMessage(`${name}: ${bad ? "not a number" : "the box is empty"}; kept ${name} = ${short(kept)}`);
      return;
    }
    let v = sameShown(raw, current, digits) ? current : raw;
    let rounded = "";
    if (whole && !Number.isInteger(v)) {
      rounded = `${name} = ${short(v)} is not a whole number; using ${Math.round(v)}`;
      v = Math.round(v);
    }
    const c = clamp(v, min, max, name);
    onMessage([rounded, c.message].filter(Boolean).join("; "));
    set(c.value);
    onChange(c.value, raw);
  });
  return { row, range, box, note, set };
}

/** A row of radio buttons. */
export function choice(parent, { name, label, options, value }, onChange) {
  const group = uid(name);
  const row = el("div", { class: "fo-control", "data-name": name, role: "radiogroup", "aria-labelledby": `${group}-label` },
    "", { margin: "0.2em 0" });
  row.appendChild(el("span", { id: `${group}-label` }, `${label} `));
  const inputs = {};
  for (const [key, text] of options) {
    const lab = el("label", {}, "", { marginRight: "1em", display: "inline-flex", alignItems: "center",
      minHeight: `${TARGET_PX}px` });
    const r = el("input", { type: "radio", name: group, value: key, "data-name": name }, "", { margin: "0 0.3em 0 0" });
    if (key === value) r.checked = true;
    r.addEventListener("change", () => r.checked && onChange(key));
    lab.append(r, document.createTextNode(` ${text}`));
    row.appendChild(lab);
    inputs[key] = r;
  }
  parent.appendChild(row);
  return { row, set: (key) => { if (inputs[key]) inputs[key].checked = true; } };
}

/** A checkbox with its label (the whole label is the target, at least TARGET_PX high):
 * onChange(checked) on every change; returns {row, input, set(checked)}. */
export function toggle(parent, { name, label, value = false }, onChange) {
  const row = el("div", { class: "fo-control", "data-name": name }, "", { margin: "0.2em 0" });
  const lab = el("label", {}, "", { display: "inline-flex", alignItems: "center", minHeight: `${TARGET_PX}px`,
    cursor: "pointer" });
  const input = el("input", { type: "checkbox", "data-name": name }, "", { margin: "0 0.4em 0 0", width: "1.1em",
    height: "1.1em" });
  input.checked = Boolean(value);
  input.addEventListener("change", () => onChange(input.checked));
  lab.append(input, document.createTextNode(label));
  row.appendChild(lab);
  parent.appendChild(row);
  return { row, input, set: (v) => { input.checked = Boolean(v); } };
}

/** The block that stays in view while the reader scrolls through an explorer's controls
 * (position: sticky, below the page's own sticky header): the message line and the plot
 * the controls drive go in it. Controls scroll into view below it when focused
 * (scroll-margin-top, from its height). */
export function pinned(root) {
  const pin = el("div", { class: "fo-pin" });
  root.appendChild(pin);
  const fit = () => root.style.setProperty("--fo-pin-height", `${pin.offsetHeight || 0}px`);
  const Observer = globalThis.ResizeObserver;
  if (Observer) new Observer(fit).observe(pin);
  fit();
  return pin;
}

/** A line that only a printed page shows, in place of the live explorer (whose sliders
 * are for the screen): the values the static figure below it is drawn at. */
export function printNote(root, values) {
  const p = el("p", { class: "fo-print" },
    `On paper the live explorer is left out: the static figure below shows it at ${values}.`);
  root.appendChild(p);
  return p;
}

/** The live-number table: readout.set({key: [label, text]}). A polite live region: a
 * screen reader announces the numbers that changed, after the reader stops moving. */
export function readout(parent) {
  const box = el("div", { class: "fo-readout", "aria-live": "polite" }, "",
    { fontFamily: "monospace", fontSize: "0.9em", margin: "0.4em 0" });
  parent.appendChild(box);
  return {
    box,
    set(rows) {
      // rows are matched by key and only changed texts are written, so that the live
      // region announces what changed, not the whole table on every slider step
      const old = new Map([...box.children].map((line) => [line.dataset.key, line]));
      let prev = null;
      for (const [key, [label, text]] of Object.entries(rows)) {
        let line = old.get(key);
        if (line) {
          old.delete(key);
        } else {
          line = el("div", { "data-key": key });
          line.append(el("span", {}), el("span", { class: "fo-value", "data-key": key }));
        }
        if (line.firstChild.textContent !== `${label}: `) line.firstChild.textContent = `${label}: `;
        if (line.lastChild.textContent !== text) line.lastChild.textContent = text;
        const want = prev ? prev.nextSibling : box.firstChild;
        if (line !== want) box.insertBefore(line, want);
        prev = line;
      }
      for (const line of old.values()) line.remove();
    },
  };
}

/** An explorer's line for clamping and validity messages (a status region), showing the
 * model's "message" trait from the start: returns say(text), which shows text (the
 * front end's own messages). */
export function messages(parent, model) {
  const line = el("div", { class: "fo-message", role: "status", "aria-live": "polite" }, "",
    { color: "#a00", minHeight: "1.2em", fontSize: "0.9em" });
  parent.appendChild(line);
  const say = (text) => { line.textContent = text; };
  model.on("change:message", () => say(model.get("message")));
  say(model.get("message"));
  return say;
}

/** Set the model's trait name to value and send it to the kernel (a control's onChange). */
export function save(model, name, value) {
  model.set(name, value);
  model.save_changes();
}

/** The kernel's numbers (the model's "kernel" trait) when fotools computed them for
 * state, else null: the readout shows them only next to the numbers they check. */
export function kernelFor(model, state) {
  const k = model.get("kernel");
  return k && same(k.state, state) ? k : null;
}

/** The explorers' style sheet, added to the page once: the pinned block (sticky, on the
 * background the explorer sits on: --fo-bg, which the site sets for its colour modes),
 * pointer targets, and the printed view (the static figure's values, not the controls). */
export const STYLE = `
.fo-explorer .fo-pin { position: sticky; top: var(--fo-pin-top, 0px); z-index: 2;
  background: var(--fo-bg, var(--jp-layout-color0, #fff)); padding-bottom: 0.2em; }
.fo-explorer .fo-control { scroll-margin-top: calc(var(--fo-pin-top, 0px) + var(--fo-pin-height, 0px) + 0.5em); }
.fo-explorer .fo-print { display: none; }
@media print {
  .fo-explorer > :not(.fo-title):not(.fo-print) { display: none !important; }
  .fo-explorer .fo-print { display: block !important; margin: 0.2em 0 0; }
}`;

function addStyle(doc) {
  if (!doc || !doc.head || doc.getElementById("fo-explorer-style")) return;
  const style = doc.createElement("style");
  style.id = "fo-explorer-style";
  style.textContent = STYLE;
  doc.head.appendChild(style);
}

/** Outer container with a title. */
export function frame(elRoot, title) {
  addStyle(typeof document !== "undefined" ? document : null);
  const root = el("div", { class: "fo-explorer" }, "", { maxWidth: "600px", fontFamily: "system-ui, sans-serif" });
  root.appendChild(el("div", { class: "fo-title" }, title, { fontWeight: "bold" }));
  elRoot.appendChild(root);
  return root;
}

/** Plain element helper for the widgets. */
export function div(parent, cls) {
  const d = el("div", { class: cls || "" });
  parent.appendChild(d);
  return d;
}

/** Deep equality of plain JSON-like values (numbers compared with ===). */
export function same(a, b) {
  if (a === b) return true;
  if (typeof a !== "object" || typeof b !== "object" || a === null || b === null) return false;
  const ka = Object.keys(a);
  if (ka.length !== Object.keys(b).length) return false;
  return ka.every((k) => same(a[k], b[k]));
}
