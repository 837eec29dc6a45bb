"""The whole book builds, executing every chapter, with zero warnings and no cell errors.

This runs the same script as ``make book`` (tools/build_book.py), so the
test checks exactly what a reader gets. The built site is shared with the
browser tests through the ``built_site`` fixture in conftest, which builds with
``MPLBACKEND=Agg`` set. The chapters are executed by the parallel pre-step
(tools/execute.py) or come from its cache; Sphinx must execute none itself.
"""

import re

import pytest
from conftest import toc_pages

pytestmark = pytest.mark.book


def test_book_builds_without_warnings(built_site):
    proc, html = built_site
    log = proc.stdout + proc.stderr
    # Sphinx and myst-nb warnings; the kernel's own start-up notice about its
    # TCP transport is not about the book and is left out.
    warnings = [
        ln for ln in log.splitlines()
        if re.search(r"\b(WARNING|ERROR)\b", ln) and not ln.startswith("[IPKernelApp]")
    ]
    assert proc.returncode == 0, "book build failed:\n" + log[-4000:]
    assert not warnings, "build warnings:\n" + "\n".join(warnings[:40])
    assert (html / "index.html").exists()


def test_every_toc_page_exists(built_site):
    _, html = built_site
    pages = toc_pages()
    assert len(pages) >= 10  # the book has not lost its chapters
    for page in pages:
        assert (html / f"{page}.html").exists(), page


def test_sphinx_executed_no_chapter_itself(built_site):
    proc, html = built_site
    assert proc.returncode == 0, "the book must build"
    report = proc.execution
    assert report is not None and not report.failed
    assert {o.status for o in report.outcomes} <= {"executed", "cached"}
    root = html.parents[1]
    notebooks = [p for p in toc_pages()  # pages with a kernelspec; api.md, for one, has none
                 if "kernelspec:" in (root / f"{p}.md").read_text().split("\n---", 1)[0]]
    assert sorted(o.docname for o in report.outcomes) == sorted(notebooks)
    log = (html.parent / "sphinx.log").read_text()  # the full log is kept
    assert "Running Sphinx" in log
    assert "Executing notebook" not in log, "myst-nb missed the cache and executed a chapter"


def test_every_glued_value_is_stated_on_its_page(site_html):
    """Glue only what the text uses (issue 16): every key a chapter's cells glue (the
    build's ``<page>.glue.json``) is read by a glue role of that chapter."""
    import json

    root = site_html.parents[1]
    folder = site_html.parent / "jupyter_execute"
    pages = sorted(folder.rglob("*.glue.json"))
    assert len(pages) >= 10, "the build wrote no glue data"
    unused = {}
    for path in pages:
        docname = path.relative_to(folder).as_posix().removesuffix(".glue.json")
        text = (root / f"{docname}.md").read_text()
        roles = set(re.findall(r"\{glue(?::\w*)?\}`([^`:]+)", text))
        if extra := sorted(set(json.loads(path.read_text())) - roles):
            unused[docname] = extra
    assert not unused, f"glued but never stated: {unused}"
