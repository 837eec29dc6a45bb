// Loads the site's answer checker (_static/fotools-answers.js, a classic script, here
// without a DOM) and returns its functions (globalThis.foAnswers).
// Run as a script, it checks a batch for tests/test_answers.py: JSON on stdin,
// {"specs": {label: record}, "cases": [[label, text], ...]}, and on stdout one
// {passed, message, hint} per case (or {error} where check itself threw).
import { readFileSync } from "node:fs";
import { fileURLToPath } from "node:url";
import vm from "node:vm";

const SCRIPT = new URL("../../_static/fotools-answers.js", import.meta.url);

export function loadAnswers() {
  vm.runInThisContext(readFileSync(SCRIPT, "utf8"), { filename: fileURLToPath(SCRIPT) });
  return globalThis.foAnswers;
}

function main() {
  const { specs, cases } = JSON.parse(readFileSync(0, "utf8"));
  const answers = loadAnswers();
  const results = cases.map(([label, text]) => {
    try {
      const r = answers.check(text, specs[label]);
      return { passed: r.passed, message: r.message, hint: r.hint ?? null };
    } catch (err) {
      return { error: String(err && err.stack ? err.stack : err) };
    }
  });
  process.stdout.write(JSON.stringify(results));
}

if (process.argv[1] === fileURLToPath(import.meta.url)) main();
