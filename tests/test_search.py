"""The site search lists a private module's results after every other result (issue 30).

``fotools._carlson`` and ``fotools._oustaloup`` have API pages (their functions are
exported under public names), so Sphinx's search found them by their page title
(``_carlson``), and ranked that page above chapters. ``_static/fotools-search.js`` gives
every result of a private module a penalty. The private modules are told here from the
package (book/_ext/fotools_modmap.py's list of API pages), not from the script's patterns:

* under Node, the script's scorer is fed every API page, its entries and the chapters, each
  as Sphinx's search builds a result, with the private ones scored highest;
* in Chromium, on the built site, a search for "Carlson" and for "Oustaloup" opens with a
  chapter, and lists the private modules' pages and entries last.
"""

from __future__ import annotations

import importlib
import json
import re
import subprocess
from pathlib import Path

import pytest
from conftest import load_script, toc_pages

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "_static" / "fotools-search.js"
MODMAP = load_script(ROOT / "book" / "_ext" / "fotools_modmap.py")

#: runs the script as the page does (a classic script, after the DOM is ready) with
#: Sphinx's Search and Scorer stubbed, then prints Scorer.score of each result on stdin
_NODE = r"""
const fs = require("fs");
const vm = require("vm");
const [script] = process.argv.slice(1);
const results = JSON.parse(fs.readFileSync(0, "utf8"));
const sandbox = {
  Search: { htmlToText: () => "" },
  Scorer: { score: (result) => result[4] },
  document: { readyState: "complete" },
  DOMParser: class {},
};
vm.runInNewContext(fs.readFileSync(script, "utf8"), sandbox, { filename: script });
process.stdout.write(JSON.stringify(results.map((r) => sandbox.Scorer.score(r))));
"""


def _private(module: str) -> bool:
    """Whether a module of the package is private: a part of its name after the package's
    starts with an underscore (``fotools._carlson``)."""
    return any(part.startswith("_") for part in module.split(".")[1:])


def _chapters() -> list[tuple[str, str]]:
    """(docname, title) of every page of the table of contents that is not an API page."""
    found = []
    for doc in toc_pages():
        if doc.startswith(MODMAP.API_DIR + "/"):
            continue
        heading = re.search(r"^# (.+)$", (ROOT / f"{doc}.md").read_text(), re.M)
        found.append((doc, heading.group(1) if heading else doc))
    return found


def _results() -> list[tuple[bool, list]]:
    """(private?, result) for every API page, a section of it, each entry it documents,
    and every chapter, as Sphinx's searchtools.js builds a result: [docname, title,
    anchor, description, score, filename]. Private results get the higher raw score."""
    out = []
    for page in MODMAP.api_pages():
        hidden = _private(page.module)
        raw = 100 if hidden else 10
        file = f"{page.docname}.md"
        out.append((hidden, [page.docname, page.title, "", None, raw, file]))
        out.append((hidden, [page.docname, f"{page.title} > Contents", "#contents", None, raw,
                             file]))
        module = importlib.import_module(page.module)
        names = page.members or getattr(module, "__all__", ())
        out.append((hidden, [page.docname, page.module, f"#module-{page.module}", "module",
                             raw, file]))
        out += [(hidden, [page.docname, f"{page.module}.{name}", f"#{page.module}.{name}",
                          "Python function", raw, file]) for name in names]
    out += [(False, [doc, title, "", None, 5, f"{doc}.md"]) for doc, title in _chapters()]
    return out


def test_the_scorer_puts_every_private_result_below_every_other(node):
    results = _results()
    hidden = [r for private, r in results if private]
    shown = [r for private, r in results if not private]
    # the package has private modules with pages, and public ones (the check is not empty)
    assert len({r[0] for r in hidden}) >= 2 and len({r[0] for r in shown}) >= 20
    proc = subprocess.run([node, "-e", _NODE, str(SCRIPT)], input=json.dumps(
        [r for _, r in results]), capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-2000:]
    scored = list(zip(results, json.loads(proc.stdout), strict=True))
    lowest_shown = min(s for (private, _), s in scored if not private)
    above = [r[1] for (private, r), s in scored if private and s >= lowest_shown]
    assert not above, f"private results not ranked below the rest: {above[:5]}"
    # every other result keeps Sphinx's own score
    changed = [r[1] for (private, r), s in scored if not private and s != r[4]]
    assert not changed, changed[:5]


def test_the_private_modules_are_told_from_their_names():
    assert _private("fotools._carlson") and _private("fotools.paper.exercises._core")
    assert not _private("fotools.approximations") and not _private("fotools.paper.cases")


def _wait_for_search(page):
    page.wait_for_function("""() => {
        const status = document.querySelector('#search-results .search-summary');
        return status && /^Search finished|did not match/.test(status.textContent);
    }""")


@pytest.mark.browser
@pytest.mark.parametrize("word", ["Carlson", "Oustaloup"])
def test_a_search_lists_private_modules_after_every_other_result(open_page, word):
    private_pages = {f"{p.docname}.html" for p in MODMAP.api_pages() if _private(p.module)}
    chapters = {f"{doc}.html" for doc, _ in _chapters()}
    page, log = open_page(f"search.html?q={word}")
    _wait_for_search(page)  # the list is complete, so its order is final
    hrefs = page.locator("#search-results li > a").evaluate_all(
        "links => links.map((a) => a.getAttribute('href'))")
    paths = [h.split("#", 1)[0].split("?", 1)[0] for h in hrefs]
    private = [i for i, p in enumerate(paths) if p in private_pages]
    assert private, f"no result from {sorted(private_pages)}: {hrefs[:10]}"
    assert paths[0] in chapters, hrefs[:5]
    assert private == list(range(len(paths) - len(private), len(paths))), hrefs
    assert not log.problems()
