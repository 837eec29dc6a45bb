"""`make pdf`: every chapter printed by headless Chromium, joined into one PDF.

Checks that the pages are not blank (rendered with pdftoppm) and that the
equations are typeset, not left as raw LaTeX (no ``\\frac`` in the text layer);
and that ``make book`` after ``make pdf`` (the Pages workflow's order) publishes the
PDF in the site and links it from every page.
"""

import os
import shutil
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from conftest import copy_of_build, load_script, toc_pages

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.browser


def _need(tool: str):
    if shutil.which(tool) is None:
        if os.environ.get("CI") == "true":
            pytest.fail(f"{tool} is missing under CI; .ci/run must install it")
        pytest.skip(f"{tool} is not installed (apt-get install -y chromium poppler-utils)")


@pytest.fixture(scope="module")
def book_pdf(built_site):
    proc, _ = built_site
    assert proc.returncode == 0, "the book must build before it can be printed"
    for tool in ("chromium", "pdfunite", "pdftoppm", "pdftotext"):
        _need(tool)
    run = subprocess.run([sys.executable, "tools/pdf.py"], cwd=ROOT, capture_output=True,
                         text=True, timeout=900)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    pdf = ROOT / "_build" / "pdf" / "fotools-book.pdf"
    assert pdf.exists()
    return pdf


def test_pages_are_not_blank(book_pdf, tmp_path):
    from PIL import Image

    subprocess.run(["pdftoppm", "-r", "30", "-png", str(book_pdf), str(tmp_path / "p")],
                   check=True)
    pages = sorted(tmp_path.glob("p-*.png"))
    assert len(pages) >= 10  # one or more pages per chapter of the TOC
    for page in pages:
        grey = np.asarray(Image.open(page).convert("L"), dtype=float)
        dark = np.mean(grey < 200)  # share of pixels with ink on them
        # blank is no ink at all (0 %): a sheet with the last two lines of a doctest that
        # ran over from the sheet before has 0.11 % at 30 dpi, and is not blank
        assert dark > 0.0002, f"{page.name} looks blank ({dark:.4%} ink)"


def test_equations_are_typeset(book_pdf):
    text = subprocess.run(["pdftotext", str(book_pdf), "-"], capture_output=True, text=True,
                          check=True).stdout
    assert "Routh" in text and "Carlson" in text
    assert "\\frac" not in text, "raw LaTeX in the PDF: MathJax did not typeset the page"
    assert "$$" not in text


@pytest.fixture(scope="module")
def book_after_pdf(book_pdf, tmp_path_factory):
    """``make book`` again after ``make pdf`` (book_pdf), on a copy of the session's build
    (its ``_build`` with the PDF; the other tests keep reading pages that are never
    rewritten under them): the chapters come from the cache, and Sphinx writes every page
    again because the PDF appeared (``book/_ext/fotools_downloads.py``), though no source
    changed."""
    out = tmp_path_factory.mktemp("after-pdf")
    copy_of_build(ROOT / "_build", out)
    proc = load_script(ROOT / "tools" / "build_book.py").build(path_output=out)
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert not proc.execution.executed, "nothing changed, yet chapters were executed"
    return out / "_build" / "html"


class _PdfButton(HTMLParser):
    """The ``href`` of the theme's download-menu entry for the PDF, if it is a link."""

    def __init__(self):
        super().__init__()
        self.found = []  # (tag, href) of every element with the button's class

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if "btn-download-pdf-button" in (attrs.get("class") or "").split():
            self.found.append((tag, attrs.get("href")))


def test_make_book_after_make_pdf_links_the_pdf_from_every_page(book_after_pdf, book_pdf):
    site_copy = book_after_pdf / book_pdf.name
    assert site_copy.read_bytes() == book_pdf.read_bytes(), "the site's PDF is not the print"
    pages = toc_pages()
    assert len(pages) >= 10
    for page in pages:
        html = book_after_pdf / f"{page}.html"
        parser = _PdfButton()
        parser.feed(html.read_text(encoding="utf-8"))
        assert len(parser.found) == 1, f"{page}: {parser.found}"
        tag, href = parser.found[0]
        assert tag == "a" and href, f"{page}: the .pdf entry is a {tag}, not a link"
        target = (html.parent / href).resolve()
        assert target == site_copy.resolve(), f"{page}: links {href}, not the book's PDF"


def _print(args, name):
    run = subprocess.run([sys.executable, "tools/pdf.py", "--only", "book/carlson",
                          "--out", name, *args], cwd=ROOT, capture_output=True, text=True,
                         timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    out = ROOT / "_build" / "pdf" / name
    return subprocess.run(["pdftotext", str(out), "-"], capture_output=True, text=True,
                          check=True).stdout


def test_lecturer_print_expands_the_solutions(book_pdf):
    # a sentence that stands only inside the folded solution of ex-carlson-1
    marker = "The bands are"
    src = (ROOT / "book" / "carlson.md").read_text()
    solution = src.split("{solution-start} ex-carlson-1", 1)[1].split("{solution-end}", 1)[0]
    assert marker in solution and marker not in src.replace(solution, "")
    student = " ".join(_print([], "carlson-student.pdf").split())
    lecturer = " ".join(_print(["--lecturer"], "carlson-lecturer.pdf").split())
    assert "Solution to" in student  # the folded title is printed ...
    assert marker not in student  # ... but not what it hides
    assert marker in lecturer
