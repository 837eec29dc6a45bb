"""The project's own JavaScript passes ESLint, pinned in package.json (eslint.config.mjs).

Linted: the explorers' front ends (src/fotools/widgets/*.js), their node tests
(tests/js/*.mjs), the site's classic script (_static/*.js) and the config itself.
Not marked book or browser, so ``make check`` runs it as well as ``make test``.
Without node_modules (``npm ci --ignore-scripts``) it skips and says so; under
CI=true it fails instead.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ESLINT = ROOT / "node_modules" / "eslint" / "bin" / "eslint.js"
PINS = {"eslint": "10.17.0", "@eslint/js": "10.0.1"}


@pytest.fixture(scope="module")
def eslint(node):
    """The command that runs the pinned ESLint (node and its bin script)."""
    if not ESLINT.exists():
        reason = ("node_modules has no eslint: the JavaScript is not linted "
                  "(run `npm ci --ignore-scripts`)")
        if os.environ.get("CI") == "true":
            pytest.fail(f"{reason} (CI=true: the linter must run)")
        pytest.skip(reason)
    return [node, str(ESLINT)]


def _run(eslint, *args, stdin: str | None = None):
    proc = subprocess.run([*eslint, "--format", "json", *args], cwd=ROOT, input=stdin,
                          capture_output=True, text=True, timeout=120)
    # exit 0: clean; 1: lint errors (reported as JSON); 2: ESLint itself failed (config, crash)
    assert proc.returncode in (0, 1), proc.stderr[-3000:]
    return proc, json.loads(proc.stdout)


def _problems(results) -> list[str]:
    return [f"{Path(r['filePath']).relative_to(ROOT).as_posix()}:{m['line']}:{m['column']} "
            f"{m.get('ruleId')}: {m['message']}" for r in results for m in r["messages"]]


def test_every_project_js_file_passes_eslint(eslint):
    proc, results = _run(eslint, "--max-warnings", "0", ".")
    linted = {Path(r["filePath"]).relative_to(ROOT).as_posix() for r in results}
    want = {p.relative_to(ROOT).as_posix() for pattern in
            ("src/fotools/widgets/*.js", "tests/js/*.mjs", "_static/*.js", "eslint.config.mjs")
            for p in ROOT.glob(pattern)}
    assert len(want) >= 15 and want <= linted, f"not linted: {sorted(want - linted)}"
    problems = _problems(results)
    assert not problems, "\n".join(problems)
    assert proc.returncode == 0


@pytest.mark.parametrize("filename, code, rules", [
    # a widget module: browser globals are known, but an undefined name, == and var are errors
    ("src/fotools/widgets/probe.js",
     "export function f(a) {\n  var x = document.title;\n  return a == 2 ? x : missing;\n}\n",
     {"no-var", "eqeqeq", "no-undef"}),
    # a node test has no DOM: document is an undefined name there
    ("tests/js/probe.test.mjs", 'import assert from "node:assert/strict";\nassert.ok(document);\n',
     {"no-undef"}),
    # an unused import and a let never reassigned
    ("src/fotools/widgets/probe.js", 'import * as ui from "./ui.js";\nexport function f() {\n'
     "  let y = 1;\n  return y;\n}\n", {"no-unused-vars", "prefer-const"}),
], ids=["widget", "node-test", "unused"])
def test_the_config_reports_errors_in_each_kind_of_file(eslint, filename, code, rules):
    proc, results = _run(eslint, "--stdin", "--stdin-filename", filename, stdin=code)
    assert proc.returncode == 1
    assert {m["ruleId"] for r in results for m in r["messages"]} == rules, _problems(results)


def test_eslint_is_pinned_exactly():
    pkg = json.loads((ROOT / "package.json").read_text())
    lock = json.loads((ROOT / "package-lock.json").read_text())
    for name, version in PINS.items():
        assert pkg["devDependencies"][name] == version  # an exact version, no range
        assert lock["packages"][f"node_modules/{name}"]["version"] == version
        installed = ROOT / "node_modules" / name / "package.json"
        if installed.exists():  # a stale node_modules would lint with another version
            assert json.loads(installed.read_text())["version"] == version, f"{name}: run `npm ci`"
