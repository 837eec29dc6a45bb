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

/** WCAG 2.1 relative luminance of a #rrggbb colour. */
export function luminance(hex) {
  const c = [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16) / 255)
    .map((v) => (v <= 0.04045 ? v / 12.92 : Math.pow((v + 0.055) / 1.055, 2.4)));
  return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}

/** WCAG 2.1 contrast ratio of two #rrggbb colours (1 to 21). */
export function contrast(a, b) {
  const [hi, lo] = [luminance(a), luminance(b)].sort((x, y) => y - x);
  return (hi + 0.05) / (lo + 0.05);
}

/** An SVG element with the given attributes (the one SVG helper of every explorer). */
export function svgEl(tag, attrs = {}) {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  return e;
}

function el(tag, attrs = {}, text = "") {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  if (text) e.textContent = text;
  return e;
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

/** "Nice" ticks for a linear axis. */
export function linTicks(lo, hi, count = 5) {
  const span = hi - lo || 1;
  const raw = span / count;
  const mag = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 5, 10].map((f) => f * mag).find((s) => s >= raw) || raw;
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
 * A log-x plot. plot.draw({series: [{y, color, dash, name}], bands: [[lo, hi, color]],
 * vlines: [[x, color]], points: [[x, y, color]], ylim}) redraws it.
 */
export function makePlot(parent, { x, xlabel, ylabel, width = 560, height = 220, cls }) {
  width = fitWidth(parent, width);
  const m = { l: AXIS.left, r: 12, t: 10, b: 36 };
  const svg = svgEl("svg", {
    viewBox: `0 0 ${width} ${height}`,
    width: "100%",
    preserveAspectRatio: "xMidYMid meet",
    class: `fo-plot ${cls || ""}`,
    role: "img",
    "aria-label": ylabel,
  });
  svg.style.maxWidth = `${width}px`;
  svg.style.display = "block";
  parent.appendChild(svg);
  const lx0 = Math.log10(x[0]);
  const lx1 = Math.log10(x[x.length - 1]);
  const sx = (v) => m.l + ((Math.log10(v) - lx0) / (lx1 - lx0)) * (width - m.l - m.r);
  const clipId = `fo-clip-${Math.random().toString(36).slice(2)}`;
  const clip = svgEl("clipPath", { id: clipId });
  clip.appendChild(svgEl("rect", { x: m.l, y: m.t, width: width - m.l - m.r, height: height - m.t - m.b }));
  svg.appendChild(clip);
  const layers = {};
  for (const name of ["bands", "grid", "axes", "lines", "marks"]) {
    layers[name] = svgEl("g", { class: `fo-${name}` });
    if (name === "lines" || name === "marks") layers[name].setAttribute("clip-path", `url(#${clipId})`);
    svg.appendChild(layers[name]);
  }
  // static x grid: decades
  for (let e = Math.ceil(lx0); e <= Math.floor(lx1); e++) {
    const X = sx(Math.pow(10, e));
    layers.axes.appendChild(svgEl("line", { x1: X, x2: X, y1: m.t, y2: height - m.b, stroke: "#ddd" }));
    const t = svgEl("text", { x: X, y: height - m.b + 14, "text-anchor": "middle", "font-size": 11 });
    t.textContent = `1e${e}`;
    layers.axes.appendChild(t);
  }
  const xl = svgEl("text", { x: (m.l + width - m.r) / 2, y: height - 4, "text-anchor": "middle", "font-size": 12 });
  xl.textContent = xlabel;
  const yl = svgEl("text", {
    x: AXIS.titleX, y: (m.t + height - m.b) / 2, "text-anchor": "middle", "font-size": AXIS.titleFont,
    "dominant-baseline": "central", class: "fo-ytitle",
    transform: `rotate(-90 ${AXIS.titleX} ${(m.t + height - m.b) / 2})`,
  });
  yl.textContent = ylabel;
  layers.axes.append(xl, yl, svgEl("rect", {
    x: m.l, y: m.t, width: width - m.l - m.r, height: height - m.t - m.b, fill: "none", stroke: "#666",
  }));
  const paths = [];

  function draw({ series = [], bands = [], vlines = [], points = [], ylim }) {
    let lo = Infinity;
    let hi = -Infinity;
    if (ylim) [lo, hi] = ylim;
    else {
      for (const s of series) for (const v of s.y) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
      if (!Number.isFinite(lo)) [lo, hi] = [-1, 1];
      const pad = 0.06 * (hi - lo || 1);
      lo -= pad;
      hi += pad;
    }
    const span = hi - lo;
    // values far outside the axes are pinned just beyond them (the clip path hides them)
    const sy = (v) => m.t + ((hi - Math.min(Math.max(v, lo - span), hi + span)) / span) * (height - m.t - m.b);
    layers.grid.replaceChildren();
    for (const t of linTicks(lo, hi)) {
      const Y = sy(t);
      layers.grid.appendChild(svgEl("line", { x1: m.l, x2: width - m.r, y1: Y, y2: Y, stroke: "#eee" }));
      const lab = svgEl("text", { x: m.l - 4, y: Y + 4, "text-anchor": "end", "font-size": AXIS.tickFont, class: "fo-ytick" });
      lab.textContent = tickLabel(t);
      layers.grid.appendChild(lab);
    }
    layers.bands.replaceChildren();
    for (const [a, b, color] of bands) {
      if (!(Number.isFinite(a) && Number.isFinite(b))) continue;
      const A = Math.max(sx(a), m.l);
      const B = Math.min(sx(b), width - m.r);
      if (B > A) {
        layers.bands.appendChild(svgEl("rect", {
          x: A, y: m.t, width: B - A, height: height - m.t - m.b, fill: color || "#cde", opacity: 0.5, class: "fo-band",
        }));
        for (const E of [A, B]) layers.bands.appendChild(svgEl("line", {
          x1: E, x2: E, y1: m.t, y2: height - m.b, stroke: BAND_EDGE, "stroke-width": 1.5, class: "fo-band-edge",
        }));
      }
    }
    while (paths.length < series.length) {
      const p = svgEl("path", { fill: "none", "stroke-width": 2 });
      layers.lines.appendChild(p);
      paths.push(p);
    }
    paths.forEach((p, i) => {
      const s = series[i];
      if (!s) return p.setAttribute("d", "");
      p.setAttribute("d", pathData(x, s.y, sx, sy));
      p.setAttribute("stroke", s.color || COLORS[i % COLORS.length]);
      p.setAttribute("stroke-dasharray", s.dash || "");
      p.setAttribute("class", `fo-line fo-line-${i}`);
    });
    layers.marks.replaceChildren();
    for (const [X, color] of vlines) {
      if (!Number.isFinite(X) || X < x[0] || X > x[x.length - 1]) continue;
      layers.marks.appendChild(svgEl("line", {
        x1: sx(X), x2: sx(X), y1: m.t, y2: height - m.b, stroke: color || "#555", "stroke-dasharray": "3 3",
      }));
    }
    for (const [X, Y, color] of points) {
      if (!Number.isFinite(X) || !Number.isFinite(Y) || X < x[0] || X > x[x.length - 1]) continue;
      layers.marks.appendChild(svgEl("circle", { cx: sx(X), cy: sy(Y), r: 4, fill: color || "#000" }));
    }
  }
  return { svg, draw };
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
  const d = el("div", { class: "fo-legend" });
  d.style.fontSize = "0.85em";
  for (const [name, color, dash] of items) {
    const s = el("span", { class: "fo-legend-item" });
    s.style.marginRight = "1em";
    s.style.whiteSpace = "normal";
    const sw = el("span", { class: "fo-swatch", "aria-hidden": "true", "data-color": color });
    sw.style.display = "inline-block";
    sw.style.width = "1.6em";
    sw.style.marginRight = "0.3em";
    sw.style.verticalAlign = "middle";
    sw.style.borderTop = `3px ${dash ? "dashed" : "solid"} ${color}`;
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
  const row = el("div", { class: "fo-control", "data-name": name });
  row.style.display = "flex";
  row.style.flexWrap = "wrap";
  row.style.alignItems = "center";
  row.style.gap = "0.5em";
  row.style.margin = "0.2em 0";
  const lab = el("label", {}, label);
  lab.style.minWidth = "5.5em";
  const range = el("input", {
    type: "range", min: toSlider(min), max: toSlider(max), step: step, "aria-label": label, "data-name": name,
  });
  range.style.flex = "1 1 10em";
  const box = el("input", { type: "number", step: "any", "aria-label": `${label} value`, "data-name": name });
  box.style.width = "6.5em";
  const note = el("span", { class: "fo-note" });
  note.style.fontSize = "0.85em";
  note.style.color = "#555";
  row.append(lab, range, box, note);
  parent.appendChild(row);
  // a slider whose range is a single value cannot move: show the value, say why
  const fixed = !(toSlider(max) > toSlider(min));
  if (fixed) {
    range.hidden = true;
    range.style.display = "none";
    box.readOnly = true;
    const why = el("span", { class: "fo-fixed" }, `fixed: only ${fmt(min, digits)} is possible here`);
    why.style.fontSize = "0.85em";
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
    let v = raw;
    let msg = "";
    if (!Number.isFinite(raw)) {
      v = min;
      msg = `${name} must be a number; set to ${short(min)}`;
    } else if (raw < min) {
      v = min;
      msg = `${name} = ${short(raw)} is below ${short(min)}; clamped to ${short(min)}`;
    } else if (raw > max) {
      v = max;
      msg = `${name} = ${short(raw)} is above ${short(max)}; clamped to ${short(max)}`;
    }
    onMessage(msg);
    set(v);
    onChange(v, raw);
  });
  return { row, range, box, note, set };
}

/** A row of radio buttons. */
export function choice(parent, { name, label, options, value }, onChange) {
  const uid = `${name}-${Math.random().toString(36).slice(2)}`;
  const row = el("div", { class: "fo-control", "data-name": name, role: "radiogroup", "aria-labelledby": `${uid}-label` });
  row.style.margin = "0.2em 0";
  row.appendChild(el("span", { id: `${uid}-label` }, `${label} `));
  const inputs = {};
  for (const [key, text] of options) {
    const lab = el("label", {});
    lab.style.marginRight = "1em";
    const r = el("input", { type: "radio", name: uid, value: key, "data-name": name });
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
  const box = el("div", { class: "fo-readout", "aria-live": "polite" });
  box.style.fontFamily = "monospace";
  box.style.fontSize = "0.9em";
  box.style.margin = "0.4em 0";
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

/** A line for clamping and validity messages. */
export function messageLine(parent) {
  const m = el("div", { class: "fo-message", role: "status" });
  m.style.color = "#a00";
  m.style.minHeight = "1.2em";
  m.style.fontSize = "0.9em";
  parent.appendChild(m);
  return m;
}

/** Outer container with a title. */
export function frame(elRoot, title) {
  const root = el("div", { class: "fo-explorer" });
  root.style.maxWidth = "600px";
  root.style.fontFamily = "system-ui, sans-serif";
  const h = el("div", { class: "fo-title" }, title);
  h.style.fontWeight = "bold";
  root.appendChild(h);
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
