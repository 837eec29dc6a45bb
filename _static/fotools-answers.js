// Answer boxes of the book's exercises, checked in the page: the site has no Python.
// book/_ext/fotools_answers.py writes a box (a labelled input, a Check button and a polite
// live output) after each exercise whose answer is a number or an array of numbers, and
// once per page the exercises' records, <script type="application/json"
// id="fo-answers-data">, exported from the registered exercises by
// src/fotools/exercises/_web.py. check() follows fotools.exercises.check for those kinds:
// the same tolerance, the same mistakes in the same order (a wrong value, compared as the
// answer is, or a band), the same gap words. tests/test_answers.py runs both on the same
// answers; tests/js/answers.test.mjs tests the parser and the comparisons.
(function () {
  "use strict";

  const NUMBER = /^[+-]?(?:\d+\.?\d*|\.\d+)(?:e[+-]?\d+)?$/i;
  const INFINITY = /^([+-]?)inf(?:inity)?$/i;
  // a word on the commonest entries that are not numbers (no digits: a canned number
  // could be the worked answer of some exercise)
  const ADVICE = [
    [/\d[ij]$/i, "; the answer is real"],
    [/\//, "; write a fraction as a decimal number"],
    [/pi/i, "; write pi as a decimal number"],
  ];

  /** A record's number: JSON has no infinity, the export writes "inf" and "-inf". */
  function decode(x) {
    if (Array.isArray(x)) return x.map(decode);
    return x === "inf" ? Infinity : x === "-inf" ? -Infinity : x;
  }

  /** One typed entry as a number ("inf" and "-inf" included), or null. */
  function parseNumber(token) {
    if (NUMBER.test(token)) return Number(token);
    const inf = INFINITY.exec(token);
    if (inf) return inf[1] === "-" ? -Infinity : Infinity;
    return null;
  }

  /** The entries of a typed answer: separated by commas or spaces, in [] or () or bare. */
  function entries(text) {
    let t = String(text).trim();
    if (/^\[[^]*\]$|^\([^]*\)$/.test(t)) t = t.slice(1, -1).trim();
    return t === "" ? [] : t.split(/\s*,\s*|\s+/);
  }

  function quoted(text) {
    const t = String(text);
    return JSON.stringify(t.length > 40 ? t.slice(0, 37) + "..." : t);
  }

  /**
   * The typed answer as the exercise's kind: {value} (a number, or an array of numbers)
   * or {error}, a sentence naming what is expected and what was typed.
   */
  function parse(text, spec) {
    const want = `this exercise expects ${spec.what} as ${spec.expected}`;
    const parts = entries(text);
    if (parts.length === 0) return { error: `${want}; got an empty answer.` };
    const values = [];
    for (const part of parts) {
      const x = parseNumber(part);
      if (x === null) {
        const advice = ADVICE.find(([pattern]) => pattern.test(part));
        return { error: `${want}; got ${quoted(part)}, which is not a number${advice ? advice[1] : ""}.` };
      }
      values.push(x);
    }
    if (spec.kind === "number") {
      if (values.length === 1) return { value: values[0] };
      const comma = /\d,\d/.test(String(text)) ? " (write decimals with a point, not a comma)" : "";
      return { error: `${want}; got ${values.length} numbers${comma}.` };
    }
    if (!values.every(Number.isFinite)) return { error: `${want}; your array has non-finite entries.` };
    const size = spec.shape.reduce((n, k) => n * k, 1);
    if (values.length !== size) {
      return { error: `${want}; your array has ${values.length} entries, the answer has ${size}.` };
    }
    return { value: values };
  }

  function within(x, r, spec) {
    return Math.abs(x - r) <= spec.atol + spec.rtol * Math.abs(r);
  }

  /** Whether a parsed answer matches ``ref`` (of shape ``shape``), as _core._compare. */
  function compare(spec, value, ref, shape) {
    if (spec.kind === "number") {
      if (Math.abs(ref) === Infinity || Math.abs(value) === Infinity) return value === ref;
      return within(value, ref, spec);
    }
    if (shape.join() !== spec.shape.join()) return false;
    return value.every((x, i) => within(x, ref[i], spec));
  }

  /** Whether a parsed answer lies in a mistake's band, as _core.band_matches. */
  function inBand(band, value) {
    const x = band.entry === null ? value : value[band.entry];
    const low = decode(band.low);
    const high = decode(band.high);
    const gaps = band.centres === null ? [x]
      : band.centres.map((c) => (band.relative ? Math.abs(x / c - 1) : Math.abs(x - c)));
    return gaps.some((d) => (band.closed ? low <= d && d <= high : low < d && d < high));
  }

  /** How the answer misses, as _core._gap_words (it never tells the worked answer). */
  function gapWords(spec, value, ref) {
    if (spec.kind === "number") return value > ref ? "that is too large" : "that is too small";
    const bad = [];
    value.forEach((x, i) => {
      if (Math.abs(x - ref[i]) > spec.atol + spec.rtol * Math.abs(ref[i])) bad.push(i);
    });
    return `entries ${bad.slice(0, 6).join(", ")} (counting from 0) are off`;
  }

  /**
   * Check a typed answer against an exercise's record: {passed, message}, and the
   * mistake's ``hint`` when the answer matches a known mistake.
   */
  function check(text, spec) {
    const got = parse(text, spec);
    if (got.error) return { passed: false, message: `not yet: ${got.error}` };
    const ref = decode(spec.reference);
    const tolerance = `(tolerance: ${spec.tolerance})`;
    if (compare(spec, got.value, ref, spec.shape)) {
      return { passed: true, message: `correct: matches the worked solution ${tolerance}.` };
    }
    for (const m of spec.mistakes) {
      const hit = m.band ? inBand(m.band, got.value)
        : compare(spec, got.value, decode(m.wrong), m.shape);
      if (hit) return { passed: false, message: `not yet. ${m.hint}`, hint: m.hint };
    }
    const infinite = spec.kind === "number" && (Math.abs(ref) === Infinity || Math.abs(got.value) === Infinity);
    return { passed: false, message: `not yet: ${gapWords(spec, got.value, ref)}${infinite ? "" : " " + tolerance}.` };
  }

  /** Wire one box: Check (or Enter) writes the verdict into its live output. */
  function wire(box, spec) {
    const input = box.querySelector("input");
    const button = box.querySelector("button");
    const output = box.querySelector(".fo-answer-result");
    if (!input || !button || !output) return;
    const run = () => {
      let result;
      try {
        result = check(input.value, spec);
      } catch (err) {
        console.warn("fotools-answers:", err);
        result = { passed: false, message: "not yet: this answer could not be checked here; check it in the notebook." };
      }
      output.textContent = result.message;
      output.dataset.state = result.passed ? "correct" : "not-yet";
    };
    button.addEventListener("click", run);
    input.addEventListener("keydown", (event) => {
      if (event.key === "Enter") {
        event.preventDefault();
        run();
      }
    });
    box.hidden = false;
  }

  function init() {
    const data = document.getElementById("fo-answers-data");
    if (!data) return;
    const specs = JSON.parse(data.textContent);
    for (const box of document.querySelectorAll(".fo-answer[data-label]")) {
      const spec = specs[box.dataset.label];
      if (spec) wire(box, spec);
    }
  }

  globalThis.foAnswers = { parse, parseNumber, entries, compare, inBand, gapWords, check };
  if (typeof document !== "undefined") {
    if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", init);
    else init();
  }
})();
