"""The whole book builds, executing every chapter, with zero warnings and no cell errors.

This runs the same script as ``make book`` (tools/build_book.py), so the
test checks exactly what a reader gets. The built site is shared with the
browser tests through the ``built_site`` fixture in conftest.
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
