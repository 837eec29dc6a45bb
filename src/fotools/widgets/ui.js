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

/** SVG path data for a polyline through (sx(x[i]), sy(y[i])); non-finite points break the line. */
export function pathData(x, y, sx, sy) {
  let d = "";
  let pen = false;
  for (let i = 0; i < x.length; i++) {
    if (!Number.isFinite(y[i])) {
      pen = false;
      continue;
    }
    d += (pen ? "L" : "M") + sx(x[i]).toFixed(2) + "," + sy(y[i]).toFixed(2);
    pen = true;
  }
  return d;
}

/**
 * A plot of series over the abscissae x: a log axis of frequency (the default), or a
 * linear one (xscale "linear", e.g. time), showing xlim (default: the ends of x).
 * ylim fixes the y-limits (default: fitted to each draw's data); label is the plot's
 * accessible name (default: ylabel); note: {cls, color} adds a status text in the top
 * right corner of the axes. plot.draw({series: [{y, color, dash, width, opacity, key}],
 * bands: [[lo, hi, color]], vlines: [[x, color]], hlines: [[y, color, dash]],
 * points: [[x, y, color]], ylim, note}) redraws it; a series with y null is not drawn.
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
  const inX = (X) => Number.isFinite(X) && X >= x0 && X <= x1;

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
      if (!s) return p.setAttribute("d", "");
      p.setAttribute("d", s.y ? pathData(x, s.y, sx, sy) : "");
      p.setAttribute("stroke", s.color || COLORS[i % COLORS.length]);
      p.setAttribute("stroke-width", s.width || 2);
      if (s.opacity !== undefined) p.setAttribute("opacity", s.opacity);
      p.setAttribute("stroke-dasharray", s.dash || "");
      p.setAttribute("class", `fo-line fo-line-${s.key ?? i}`);
    });
    for (const [X, color] of vlines) {
      if (inX(X)) add("marks", "line", { x1: sx(X), x2: sx(X), y1: T, y2: B, stroke: color || "#555", "stroke-dasharray": "3 3" });
    }
    for (const [X, Y, color] of points) {
      if (inX(X) && Number.isFinite(Y)) add("marks", "circle", { cx: sx(X), cy: sy(Y), r: 4, fill: color || "#000" });
    }
    if (noteText) noteText.textContent = text;
  }
  return { svg, draw };
}

/** The phase and magnitude plots of a Bode diagram over the frequencies x (rad/s). */
export function bodePlots(parent, x) {
  return [makePlot(parent, { x, xlabel: "omega (rad/s)", ylabel: "phase (deg)", cls: "fo-phase" }),
    makePlot(parent, { x, xlabel: "omega (rad/s)", ylabel: "magnitude (dB)", cls: "fo-mag", height: 180 })];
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
 * dash is set) and its name in the text colour of the page. */
export function legend(parent, items) {
  const d = el("div", { class: "fo-legend" }, "", { fontSize: "0.85em" });
  for (const [name, color, dash] of items) {
    const s = el("span", { class: "fo-legend-item" }, "", { marginRight: "1em", whiteSpace: "normal" });
    const sw = el("span", { class: "fo-swatch", "aria-hidden": "true", "data-color": color }, "", {
      display: "inline-block", width: "1.6em", marginRight: "0.3em", verticalAlign: "middle",
      borderTop: `3px ${dash ? "dashed" : "solid"} ${color}` });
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

/** Text for a slider's aria-valuetext: the value (not the slider position) and its unit. */
export function valueText(v, unit = "", digits = 4) {
  return `${fmt(v, digits)}${unit ? ` ${unit}` : ""}`;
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

/**
 * A labelled slider with a number box. Typed values outside [min, max] are clamped
 * and onMessage(text) is called with the reason. toSlider/fromSlider map a value to
 * the slider position (e.g. log10 for a log slider).
 */
export function slider(parent, { name, label, min, max, step, value, toSlider = (v) => v, fromSlider = (v) => v, digits = 4,
  unit = "", text = (v) => valueText(v, unit, digits) },
  onChange, onMessage) {
  const row = el("div", { class: "fo-control", "data-name": name }, "", {
    display: "flex", flexWrap: "wrap", alignItems: "center", gap: "0.5em", margin: "0.2em 0" });
  const lab = el("label", {}, label, { minWidth: "5.5em" });
  const range = el("input", {
    type: "range", min: toSlider(min), max: toSlider(max), step: step, "aria-label": label, "data-name": name,
  }, "", { flex: "1 1 10em" });
  const box = el("input", { type: "number", step: "any", "aria-label": `${label} value`, "data-name": name }, "",
    { width: "6.5em" });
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
  const set = (v, note_ = "") => {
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
    const raw = parseFloat(box.value);
    const c = clamp(raw, min, max, name);
    onMessage(c.message);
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
    const lab = el("label", {}, "", { marginRight: "1em" });
    const r = el("input", { type: "radio", name: group, value: key, "data-name": name });
    if (key === value) r.checked = true;
    r.addEventListener("change", () => r.checked && onChange(key));
    lab.append(r, document.createTextNode(` ${text}`));
    row.appendChild(lab);
    inputs[key] = r;
  }
  parent.appendChild(row);
  return { row, set: (key) => { if (inputs[key]) inputs[key].checked = true; } };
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
  const line = el("div", { class: "fo-message", role: "status" }, "", { color: "#a00", minHeight: "1.2em", fontSize: "0.9em" });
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

/** Outer container with a title. */
export function frame(elRoot, title) {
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
