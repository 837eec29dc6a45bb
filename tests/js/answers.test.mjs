// The answer boxes' checker (_static/fotools-answers.js): the parser and the comparison
// edge cases, on hand-made records shaped as src/fotools/paper/exercises/_web.py exports them.
// tests/test_answers.py compares it with fotools.exercises.check on every boxed exercise.
// Run: node --test tests/js/answers.test.mjs
import { test } from "node:test";
import assert from "node:assert/strict";
import { loadAnswers } from "./answers_node.mjs";

const A = loadAnswers();

const NUMBER = {
  kind: "number", what: "K_m", expected: "a real number (int or float)", reference: 20,
  shape: [], rtol: 1e-3, atol: 0, tolerance: "relative 0.001", notebook_hints: false,
  mistakes: [
    { hint: "That is w_pc.", wrong: 5, shape: [] },
    { hint: "Stable for every K.", wrong: "inf", shape: [] },
  ],
};
const ARRAY = {
  kind: "array", what: "[a, b]", expected: "an array of numbers (list or numpy.ndarray)",
  reference: [4, -2], shape: [2], rtol: 0.01, atol: 0.5, tolerance: "relative 0.01 + absolute 0.5",
  notebook_hints: false,
  mistakes: [
    { hint: "Wrong order.", wrong: [-2, 4], shape: [2] },
    { hint: "Too many.", wrong: [4, -2, 1], shape: [3] },  // another shape never matches
    { hint: "a near 1.", band: { low: "-inf", high: 1e-3, centres: [1], relative: false, entry: 0, closed: false } },
  ],
};

test("entries: commas, spaces, brackets, and nothing", () => {
  assert.deepEqual(A.entries(" 1, 2 3 "), ["1", "2", "3"]);
  assert.deepEqual(A.entries("[1,2]"), ["1", "2"]);
  assert.deepEqual(A.entries("(1 ,  2)"), ["1", "2"]);
  assert.deepEqual(A.entries(""), []);
  assert.deepEqual(A.entries("  [ ] "), []);
  assert.deepEqual(A.entries("1,,2"), ["1", "", "2"]);  // an empty entry, refused by parse
});

test("parseNumber: decimal forms and infinities, nothing else", () => {
  for (const [t, x] of [["2", 2], ["-0.5", -0.5], [".5", 0.5], ["5.", 5], ["+1e-3", 0.001],
    ["1E3", 1000], ["inf", Infinity], ["-inf", -Infinity], ["+Infinity", Infinity],
    ["1e400", Infinity], ["4.882352941176472", 4.882352941176472]]) {
    assert.equal(A.parseNumber(t), x, t);
  }
  for (const t of ["", "nan", "NaN", "1/3", "pi", "0x10", "1_000", "1,5", "2+1j", "e5", "--1", "1e", "infinite", "Infinityx"]) {
    assert.equal(A.parseNumber(t), null, t);
  }
});

test("parse: what is expected and what was received", () => {
  assert.deepEqual(A.parse("2.5", NUMBER), { value: 2.5 });
  assert.deepEqual(A.parse(" 4, -2 ", ARRAY), { value: [4, -2] });
  const cases = [
    [NUMBER, "", "expects K_m as a real number (int or float); got an empty answer."],
    [NUMBER, "abc", 'got "abc", which is not a number.'],
    [NUMBER, "1/3", "write a fraction as a decimal number"],
    [NUMBER, "2+1j", "the answer is real"],
    [NUMBER, "1, 2", "got 2 numbers."],
    [NUMBER, "0,5", "with a point, not a comma"],
    [ARRAY, "4", "your array has 1 entries, the answer has 2."],
    [ARRAY, "4 -2 1", "your array has 3 entries, the answer has 2."],
    [ARRAY, "inf, 2", "your array has non-finite entries."],
    [ARRAY, "1,,2", 'got "", which is not a number.'],
    [ARRAY, "x".repeat(100), '"xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx..."'],
  ];
  for (const [spec, text, words] of cases) {
    const r = A.parse(text, spec);
    assert.ok(r.error && r.error.includes(words), `${text}: ${r.error}`);
    assert.ok(r.error.startsWith(`this exercise expects ${spec.what} as ${spec.expected}`));
  }
});

test("compare: the tolerance atol + rtol |ref| is inclusive, infinities only equal", () => {
  const exact = { ...NUMBER, rtol: 0.25, atol: 0.5 };   // binary fractions: no rounding
  assert.ok(A.compare(exact, 10.5, 8, []) && A.compare(exact, 5.5, 8, []));  // |x - 8| = 2.5
  assert.ok(!A.compare(exact, 10.500000000000002, 8, []));
  assert.ok(A.compare({ ...ARRAY, rtol: 0, atol: 0.5 }, [4.5, -2.5], [4, -2], [2]));
  assert.ok(!A.compare({ ...ARRAY, rtol: 0, atol: 0.5 }, [4.5, -2.5000000000000004], [4, -2], [2]));
  assert.ok(!A.compare(NUMBER, 20.0201, 20, []));
  assert.ok(A.compare(NUMBER, Infinity, Infinity, []));
  assert.ok(!A.compare(NUMBER, 1e308, Infinity, []));
  assert.ok(!A.compare(NUMBER, Infinity, 20, []));
  assert.ok(!A.compare(NUMBER, -Infinity, Infinity, []));
  assert.ok(A.compare(ARRAY, [4.54, -2.52], [4, -2], [2]));  // 0.5 + 0.01*4 = 0.54
  assert.ok(!A.compare(ARRAY, [4.55, -2], [4, -2], [2]));
  assert.ok(!A.compare(ARRAY, [4, -2], [4, -2, 1], [3]));    // shapes differ
});

test("inBand: open and closed ends, relative, several centres, an entry", () => {
  const band = (b) => ({ low: "-inf", high: "inf", centres: null, relative: false, entry: null, closed: false, ...b });
  assert.ok(A.inBand(band({ low: 4, high: 4, closed: true }), 4));
  assert.ok(!A.inBand(band({ low: 4, high: 4, closed: true }), 4.000000000000001));
  assert.ok(A.inBand(band({ low: 0 }), 21.6));
  assert.ok(!A.inBand(band({ low: 0 }), Infinity));          // 0 < x < inf is open
  assert.ok(!A.inBand(band({ low: 0 }), 0));
  const rel = band({ low: 0, high: 0.15, centres: [10], relative: true });
  assert.ok(A.inBand(rel, 11) && A.inBand(rel, 8.6));
  assert.ok(!A.inBand(rel, 10));                             // the worked answer itself: d = 0
  assert.ok(!A.inBand(rel, 11.6) && !A.inBand(rel, 8.4));   // d > 0.15
  assert.ok(!A.inBand(band({ low: 0, high: 0.5, centres: [2], relative: true }), 3)); // d = 0.5, open
  const two = band({ high: 1e-3, centres: [1 / 3, 3] });
  assert.ok(A.inBand(two, 1 / 3) && A.inBand(two, 3.0009) && !A.inBand(two, 3.0011));
  assert.ok(A.inBand(ARRAY.mistakes[2].band, [1.0005, 99]));
  assert.ok(!A.inBand(ARRAY.mistakes[2].band, [99, 1]));
});

test("check: correct, each mistake in order, then the gap words", () => {
  const say = (spec, text) => A.check(text, spec);
  assert.deepEqual(say(NUMBER, "20.01"),
    { passed: true, message: "correct: matches the worked solution (tolerance: relative 0.001)." });
  assert.deepEqual(say(NUMBER, "5"), { passed: false, message: "not yet. That is w_pc.", hint: "That is w_pc." });
  assert.equal(say(NUMBER, "inf").hint, "Stable for every K.");
  assert.equal(say(NUMBER, "30").message, "not yet: that is too large (tolerance: relative 0.001).");
  assert.equal(say(NUMBER, "-inf").message, "not yet: that is too small.");
  assert.equal(say(ARRAY, "-2, 4").hint, "Wrong order.");
  assert.equal(say(ARRAY, "1, 99").hint, "a near 1.");
  assert.equal(say(ARRAY, "4, 9").message,
    "not yet: entries 1 (counting from 0) are off (tolerance: relative 0.01 + absolute 0.5).");
  assert.equal(say(ARRAY, "9, 9").message.split(" (tol")[0], "not yet: entries 0, 1 (counting from 0) are off");
  assert.equal(say(ARRAY, "").passed, false);
  // an answer that two mistakes recognise gets the first one's hint, as in run_check
  const both = { ...NUMBER, mistakes: [{ hint: "First.", band: { low: 0, high: 10, centres: null, relative: false, entry: null, closed: false } }, ...NUMBER.mistakes] };
  assert.equal(say(both, "5").hint, "First.");
});

test("check: no input throws, and a verdict never shows the worked answer", () => {
  const junk = ["", " ", "[", "]", "()", "[[1,2]]", "1e999999", "-", ".", "e", "∞", "４", "\u0000",
    "1 2 3 4 5 6 7 8 9", "NaN, NaN", "null", "undefined", "{}", "__proto__", "1;2", "\n4\n-2\n"];
  for (const spec of [NUMBER, ARRAY]) {
    for (const text of junk) {
      const r = A.check(text, spec);
      assert.equal(typeof r.passed, "boolean", text);
      assert.ok(r.message.startsWith(r.passed ? "correct" : "not yet"), r.message);
      if (!r.passed) assert.ok(!/\b20\b|\b4, -2\b/.test(r.message), r.message);
    }
  }
  assert.equal(A.check("\n4\n-2\n", ARRAY).passed, true);   // new lines separate entries too
});
