"""fotools.widgets._esm.bundle: one self-contained ES module per explorer.

The bundler follows imports through shared modules (gain.js -> simulate.js ->
linalg.js) and inlines each module once, dependencies first. These tests bundle
small made-up module sets (``read=``) and run the result under node, so the
answer comes from executing the bundle, not from reading it; and they check the
package's real bundles the same way.
"""

from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path

import pytest

from fotools.widgets import GainExplorer
from fotools.widgets._esm import bundle

ROOT = Path(__file__).resolve().parents[1]
WIDGETS = ROOT / "src" / "fotools" / "widgets"


def _run_module(node, js: str, tmp_path, expr: str) -> str:
    """Import ``js`` as an ES module under node and print ``expr`` (m is the module)."""
    path = tmp_path / f"bundle-{abs(hash(js))}.mjs"
    path.write_text(js)
    proc = subprocess.run(
        [node, "--input-type=module", "-e",
         f"const m = await import({json.dumps(path.as_uri())}); "
         f"console.log(JSON.stringify({expr}))"],
        capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


# a diamond: main imports b and c, b imports c; c must be inlined once, before b
DIAMOND = {
    "main.js": ('import * as b from "./b.js";\n'
                'import { count, three, twice as double } from "./c.js";\n'
                "export const answer = b.sixPlus(1) + double(three);\n"
                "export const calls = count();\n"
                "export default { render() {} };\n"),
    "b.js": ('import { twice } from "./c.js";\n// a comment line, dropped\n'
             "export function sixPlus(x) { return twice(3) + x; }\n"),
    "c.js": ("let calls = 0;\nexport const three = 3;\n"
             "export function twice(x) { calls += 1; return 2 * x; }\n"
             "export function count() { return calls; }\n"),
}


def test_a_shared_module_imported_twice_is_inlined_once_before_its_importers(node, tmp_path):
    js = bundle("main.js", read=DIAMOND.__getitem__)
    assert js.count("const _fo_c = (() =>") == 1 and js.count("const _fo_b = (() =>") == 1
    assert js.index("const _fo_c =") < js.index("const _fo_b =")
    assert "import " not in js and "a comment line" not in js
    # 6 + 1 + 2 * 3 = 13; both importers share one c: its call counter saw both calls
    got = _run_module(node, js, tmp_path, "[m.answer, m.calls, typeof m.default.render]")
    assert got == [13, 2, "function"]


def test_named_imports_are_checked_against_the_exports():
    mods = {"main.js": 'import { nope } from "./c.js";\n', "c.js": DIAMOND["c.js"]}
    with pytest.raises(ValueError, match=r"main.js imports 'nope' from c.js, "
                                         r"which exports only three, twice, count$"):
        bundle("main.js", read=mods.__getitem__)


@pytest.mark.parametrize("mods, message", [
    ({"main.js": 'import * as a from "./a.js";\n',
      "a.js": 'import * as b from "./b.js";\nexport const x = 1;\n',
      "b.js": 'import * as a from "./a.js";\nexport const y = 2;\n'},
     r"circular import: a.js -> b.js -> a.js"),
    ({"main.js": 'import * as a from "./a.js";\nexport default {};\n',
      "a.js": 'import * as m from "./main.js";\n'},
     r"circular import: main.js -> a.js -> main.js"),
    ({"main.js": 'import * as a from "./a.js";\n', "a.js": "export default { render() {} };\n"},
     r"shared module a.js must not have a default export"),
    ({"main.js": 'import * as a from "./a.js";\n', "a.js": "const x = 1;\nexport { x };\n"},
     r"shared module a.js: cannot bundle 'export \{ x \};'"),
    ({"main.js": 'import a from "./a.js";\n', "a.js": "export const x = 1;\n"},
     r"main.js: only `import \* as NAME"),
    ({"main.js": "const _fo_a = 1;\n"}, r"main.js: names beginning with _fo_ are the bundler's"),
], ids=["cycle", "imports-main", "default-export", "export-list", "default-import",
        "reserved-name"])
def test_what_the_bundler_cannot_rewrite_is_an_error(mods, message):
    with pytest.raises(ValueError, match=message):
        bundle("main.js", read=mods.__getitem__)


@pytest.mark.parametrize("name", sorted(p.name for p in WIDGETS.glob("*.js")
                                        if "export default" in p.read_text()))
def test_each_explorer_bundle_inlines_every_module_it_reaches_once(name):
    js = bundle(name)
    reached, todo = set(), [name]
    while todo:  # the imports, followed by hand
        text = (WIDGETS / todo.pop()).read_text()
        for dep in re.findall(r'^import .* from "\./([\w-]+\.js)";$', text, re.M):
            if dep not in reached:
                reached.add(dep)
                todo.append(dep)
    inlined = re.findall(r"^const _fo_(\w+) = \(\(\) => \{$", js, re.M)
    assert sorted(inlined) == sorted(d.removesuffix(".js") for d in reached)
    assert name != "gain.js" or set(inlined) == {"ui", "linalg", "simulate"}


def test_the_gain_bundle_loads_and_runs_under_node(node, tmp_path):
    """The bundle (what the page runs) gives the same texts and axis as the source modules."""
    js = bundle("gain.js")
    assert GainExplorer._esm == js
    vectors = json.loads((ROOT / "tests" / "data" / "gain_vectors.json").read_text())
    pid = vectors["explorers"]["foptd"]["state"]["loops"][0]
    # a first-order lag 1 - exp(-t), sampled every 0.01 s for 100 s, settles (2 %) at 3.91 s:
    # the axis ends at 1.1 x 3.91 = 4.30 s rounded up to whole steps of niceAbove(4.30/4) = 2
    lag = "Array.from({length: 10001}, (_, k) => 1 - Math.exp(-k / 100))"
    got = _run_module(node, js, tmp_path,
                      f"[typeof m.default.render, m.LOOP_COLORS, "
                      f"m.unstableText({json.dumps(pid)}, 0.5, 2), "
                      f"m.plotHorizon([{lag}], 0.01, 100)]")
    assert got == ["function", ["#1f5f99", "#1a651a"], "unstable for K/K_n in (1.679, 2]", 6]
