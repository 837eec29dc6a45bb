"""`make pdf`: every chapter printed by headless Chromium, joined into one PDF.

Checks that the pages are not blank (rendered with pdftoppm) and that the
equations are typeset, not left as raw LaTeX (no ``\\frac`` in the text layer).
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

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
        assert dark > 0.002, f"{page.name} looks blank ({dark:.4%} ink)"


def test_equations_are_typeset(book_pdf):
    text = subprocess.run(["pdftotext", str(book_pdf), "-"], capture_output=True, text=True,
                          check=True).stdout
    assert "Routh" in text and "Carlson" in text
    assert "\\frac" not in text, "raw LaTeX in the PDF: MathJax did not typeset the page"
    assert "$$" not in text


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
