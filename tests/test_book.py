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


# ---- what a reader sees on the built pages --------------------------------------------

#: a Python object's repr where the page means math or a table
REPRS = re.compile(r"<(?:TransferFunction|StateSpace|FrequencyResponseData|LinearIOSystem)\b"
                   r"|\bobject at 0x[0-9a-f]+|<fotools\.[\w.]+ at 0x")
#: TeX left as text: a dollar sign, or a control word such as \infty or \frac
RAW_TEX = re.compile(r"\$|\\[A-Za-z]+")


class _PageText:
    """The text a reader sees on a built page: no scripts, styles or code cells' source,
    and each math element (``span.math``, ``div.math``) apart, as MathJax typesets it."""

    def __init__(self, html: str):
        from html.parser import HTMLParser

        text, math, stack = [], [], []

        class Parser(HTMLParser):
            def handle_starttag(self, tag, attrs):
                classes = (dict(attrs).get("class") or "").split()
                if tag in ("script", "style"):
                    kind = "skip"
                elif tag in ("span", "div") and "math" in classes:
                    kind = "math"
                elif "cell_input" in classes or "highlight" in classes:
                    kind = "skip"
                else:
                    kind = stack[-1] if stack else "text"
                if tag not in ("br", "img", "meta", "link", "input", "hr", "source", "wbr"):
                    stack.append(kind)

            def handle_endtag(self, tag):
                if tag not in ("br", "img", "meta", "link", "input", "hr", "source", "wbr") \
                        and stack:
                    stack.pop()

            def handle_data(self, data):
                kind = stack[-1] if stack else "text"
                (math if kind == "math" else text if kind == "text" else []).append(data)

        Parser().feed(html)
        self.text, self.math = " ".join(" ".join(text).split()), math


def _pages(site_html):
    pages = sorted(site_html.rglob("*.html"))
    assert len(pages) >= 15, f"only {len(pages)} pages built"
    return pages


def test_no_page_shows_a_python_repr(site_html):
    """No cell output shows an object's repr (``<TransferFunction sys[0]: ...>``) where the
    reader should see a formula or a table (issue 30)."""
    found = {}
    for page in _pages(site_html):
        hits = REPRS.findall(_PageText(page.read_text(encoding="utf-8")).text)
        if hits:
            found[page.relative_to(site_html).as_posix()] = hits[:3]
    assert not found, found


def test_the_bibliography_typesets_its_math(site_html):
    """pybtex writes a title's $...$ as text and drops its braces; the page must show no
    dollar sign or TeX command as text, and the math as the .bib file writes it."""
    page = _PageText((site_html / "book" / "bibliography.html").read_text(encoding="utf-8"))
    body = page.text[page.text.find("References"):]
    assert "Carlson" in body and "Newton process" in body  # the entries are there
    assert not RAW_TEX.findall(body), RAW_TEX.findall(body)[:5]
    math = [" ".join(m.split()) for m in page.math]
    assert r"\((1/s)^{1/n}\)" in math and r"\(H_\infty\)" in math, math


def test_the_page_checks_see_what_they_check():
    """The page checks above would pass vacuously on a parser that finds nothing."""
    page = _PageText('<p>Formula <span class="math">\\(x^{1/n}\\)</span> and $y$</p>'
                     '<div class="cell_input"><pre>G = ct.tf(1, 2)</pre></div>'
                     '<div class="output text_html">&lt;TransferFunction sys[0]: [] -&gt; []&gt;'
                     '</div><script>var a = "$b$ object at 0x1";</script>')
    assert page.math == ["\\(x^{1/n}\\)"]
    assert RAW_TEX.findall(page.text) == ["$", "$"]
    assert REPRS.findall(page.text) == ["<TransferFunction"]
    assert "ct.tf" not in page.text and "0x1" not in page.text
    assert REPRS.findall("<fotools.report.LoopReport object at 0x7f00>") == ["object at 0x7f00"]
