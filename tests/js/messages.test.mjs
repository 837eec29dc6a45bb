// The explorers' message line: clamping messages show rounded values and clear once the
// value is valid again (issue 15). ui.slider against a minimal stand-in for the DOM.
// Run: node --test tests/js/messages.test.mjs
import { test } from "node:test";
import assert from "node:assert/strict";
import * as ui from "../../src/fotools/widgets/ui.js";

class FakeNode {
  constructor(tag) {
    Object.assign(this, { tag, children: [], attrs: {}, style: {}, listeners: {}, textContent: "", value: "" });
  }
  setAttribute(k, v) { this.attrs[k] = v; }
  appendChild(c) { this.children.push(c); return c; }
  append(...cs) { this.children.push(...cs); }
  addEventListener(type, f) { (this.listeners[type] ||= []).push(f); }
  fire(type) { for (const f of this.listeners[type] || []) f(); }
}
globalThis.document = {
  createElement: (tag) => new FakeNode(tag),
  createElementNS: (_ns, tag) => new FakeNode(tag),
  createTextNode: (text) => Object.assign(new FakeNode("#text"), { textContent: text }),
};

function makeSlider(onChange = () => {}) {
  const root = new FakeNode("div");
  const say = ui.messages(root, { get: () => "", on: () => {} });
  const line = root.children[0];
  const s = ui.slider(root, { name: "q", label: "q", min: 0.01, max: 0.99, step: 0.01, value: 0.5 },
    onChange, say);
  return { s, line };
}

test("short: four significant digits, no float noise", () => {
  assert.equal(ui.short(0.00007438158792232628), "0.00007438");
  assert.equal(ui.short(1 / 3), "0.3333");
  assert.equal(ui.short(123456.789), "123500");
  assert.equal(ui.short(2), "2");
  assert.equal(ui.short(NaN), "NaN");
});

test("a typed value out of range gives a rounded message that clears when valid again", () => {
  const { s, line } = makeSlider();
  s.box.value = "0.00007438158792232628";
  s.box.fire("change");
  assert.equal(line.textContent, "q = 0.00007438 is below 0.01; clamped to 0.01");
  s.box.value = "0.4";                      // a valid typed value clears the message
  s.box.fire("change");
  assert.equal(line.textContent, "");
  s.box.value = "5";
  s.box.fire("change");
  assert.match(line.textContent, /^q = 5 is above 0.99; clamped to 0.99$/);
  s.range.value = "0.3";                    // so does a slider move
  s.range.fire("input");
  assert.equal(line.textContent, "");
});

test("a message set by onChange itself survives (it is set after the clearing)", () => {
  const { s, line } = makeSlider(() => { line.textContent = "q = 0.01 is too close to 0"; });
  s.range.value = "0.01";
  s.range.fire("input");
  assert.equal(line.textContent, "q = 0.01 is too close to 0");
});

test("clamp (the slider's number box uses it) rounds the values it reports", () => {
  assert.equal(ui.clamp(0.00007438158792232628, 0.01, 1, "q").message,
    "q = 0.00007438 is below 0.01; clamped to 0.01");
  assert.deepEqual(ui.clamp(2 / 3 + 1, 0, 1, "a"), { value: 1, message: "a = 1.667 is above 1; clamped to 1" });
  assert.deepEqual(ui.clamp(NaN, 0.5, 1, "a"), { value: 0.5, message: "a must be a number; set to 0.5" });
  assert.deepEqual(ui.clamp(0.5, 0, 1, "q"), { value: 0.5, message: "" });
  assert.deepEqual(ui.clamp(0, 0, 1, "q"), { value: 0, message: "" });  // the bounds are inside
});

test("messages: the line shows the model's message from the start and follows it", () => {
  const handlers = {};
  const traits = { message: "K = 9 is above 2; clamped to 2" };
  const model = { get: (k) => traits[k], on: (ev, f) => { handlers[ev] = f; } };
  const root = new FakeNode("div");
  const say = ui.messages(root, model);
  const line = root.children[0];
  assert.equal(line.attrs.role, "status");
  assert.equal(line.textContent, "K = 9 is above 2; clamped to 2");
  traits.message = "";
  handlers["change:message"]();
  assert.equal(line.textContent, "");
  say("q = 0.01 is too close to 0");
  assert.equal(line.textContent, "q = 0.01 is too close to 0");
});

// ---- number boxes: empty or unparsable input, the box's own value, rounding (issue 30) ----

function box(opts, onChange = () => {}) {
  const root = new FakeNode("div");
  const say = ui.messages(root, { get: () => "", on: () => {} });
  const line = root.children[0];
  const s = ui.slider(root, { step: 0.01, ...opts }, onChange, say);
  return { s, line };
}

test("an empty or unparsable box keeps the value and says why; it never sets the lower bound", () => {
  const got = [];
  const { s, line } = box({ name: "K", label: "loop gain K", min: 0.001, max: 1e5, value: 300, ...ui.LOG },
    (v) => got.push(v));
  s.box.value = "";                         // cleared
  s.box.fire("change");
  assert.equal(line.textContent, "K: the box is empty; kept K = 300");
  assert.equal(s.box.value, "300");
  assert.deepEqual(got, []);                // the model is not touched: K stays 300, not 0.001
  s.box.value = "";                         // a number box reports "abc" as "" with badInput
  s.box.validity = { badInput: true };
  s.box.fire("change");
  assert.equal(line.textContent, "K: not a number; kept K = 300");
  s.box.validity = { badInput: false };
  s.box.value = "12 rad";
  s.box.fire("change");
  assert.equal(line.textContent, "K: not a number; kept K = 300");
  assert.deepEqual(got, []);
  s.box.value = "250";                      // a valid value clears the message
  s.box.fire("change");
  assert.equal(line.textContent, "");
  assert.deepEqual(got, [250]);
});

test("the box's own displayed value is the exact value; other values are taken as typed", () => {
  const got = [];
  const { s, line } = box({ name: "q", label: "q", min: -0.99, max: 0.99, value: 5 / 6 }, (v) => got.push(v));
  assert.equal(s.box.value, "0.833333");
  s.box.fire("change");                     // typed what it shows
  assert.deepEqual(got, [5 / 6]);
  assert.equal(line.textContent, "");
  s.box.value = "0.83";
  s.box.fire("change");
  assert.deepEqual(got, [5 / 6, 0.83]);
});

test("a whole-number box reports its rounding; the slider's text agrees in number", () => {
  const got = [];
  const { s, line } = box({ name: "n", label: "n steps", min: 1, max: 4, step: 1, value: 1, digits: 1,
    unit: ["step", "steps"], whole: true }, (v) => got.push(v));
  assert.equal(s.range.attrs["aria-valuetext"], "1 step");
  s.box.value = "2.5";
  s.box.fire("change");
  assert.equal(line.textContent, "n = 2.5 is not a whole number; using 3");
  assert.deepEqual(got, [3]);
  assert.equal(s.range.attrs["aria-valuetext"], "3 steps");
  s.box.value = "7.4";                      // rounded, then clamped: both said
  s.box.fire("change");
  assert.equal(line.textContent, "n = 7.4 is not a whole number; using 7; n = 7 is above 4; clamped to 4");
  assert.deepEqual(got, [3, 4]);
  s.range.value = "1";
  s.range.fire("input");
  assert.equal(s.range.attrs["aria-valuetext"], "1 step");
  assert.equal(ui.valueText(1, ["stage", "stages"]), "1 stage");
  assert.equal(ui.valueText(2, ["stage", "stages"]), "2 stages");
});
