"""Site polish on the built book: og: metadata, logo, favicon, notebook downloads, make serve.

The 404 page and the repository link: tests/test_publish.py.

Static checks on the HTML that `make book` writes (the browser tests drive the
same pages in Chromium).
"""

import re
from pathlib import Path

import pytest
from conftest import toc_pages

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def html(built_site):
    proc, path = built_site
    assert proc.returncode == 0, "the book must build"
    return path


@pytest.mark.parametrize("page", toc_pages())
def test_every_page_has_its_own_description(html, page):
    text = (html / f"{page}.html").read_text()
    match = re.search(r'<meta property="og:description" content="([^"]+)"', text)
    assert match, f"{page} has no og:description"
    description = match.group(1)
    assert 40 <= len(description) <= 210
    assert "\\" not in description, "raw LaTeX in the description"
    assert '<meta property="og:title"' in text


def test_logo_and_favicon(html):
    text = (html / "book" / "carlson.html").read_text()
    assert "logo.svg" in text
    assert re.search(r'rel="icon" href="[^"]*favicon\.svg"', text)
    # the repository link: tests/test_publish.py
    assert (html / "_static" / "logo.svg").exists()


@pytest.mark.parametrize("page", [p for p in toc_pages()
                                  if "kernelspec:" in (ROOT / f"{p}.md").read_text()[:600]])
def test_every_chapter_offers_its_notebook(html, page):
    import nbformat

    text = (html / f"{page}.html").read_text()
    name = Path(page).name
    match = re.search(rf'href="([^"]*_sources/{re.escape(page)}\.ipynb)"', text)
    assert match, f"{page} has no .ipynb download"
    nb = nbformat.read(html / "_sources" / f"{page}.ipynb", as_version=4)
    assert nb.metadata["kernelspec"]["name"] == "python3", name
    assert any(c.cell_type == "code" for c in nb.cells)
    # the executed chapter, converted (tools/notebooks.py): outputs kept (checked in
    # tests/test_anywhere.py), and a first cell that installs fotools where it is missing
    assert "fotools-install" in nb.cells[0].metadata.get("tags", [])


def test_make_serve_prints_its_port_and_stops_cleanly(html):
    import signal
    import subprocess
    import sys
    import time
    import urllib.request

    proc = subprocess.Popen([sys.executable, "tools/serve.py"], cwd=ROOT, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        line = proc.stdout.readline()
        match = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
        assert match, line
        for _ in range(50):
            try:
                with urllib.request.urlopen(match.group(0) + "book/carlson.html") as resp:
                    assert resp.status == 200
                    break
            except OSError:
                time.sleep(0.1)
        else:
            pytest.fail("the server did not answer")
        proc.send_signal(signal.SIGINT)  # what Ctrl-C sends
        out, err = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    assert "stopped" in out
    assert "Traceback" not in err


#: The largest HTML page the site may serve. The API reference on one page (1.15 MB, 865
#: entries) made Chromium miss Playwright's 30 s load timeout on a busy 2-core machine;
#: it is one page per module now (book/api/), and no page may grow back past this.
MAX_PAGE_BYTES = 300_000


def test_no_html_page_exceeds_300_kb(site_html):
    sizes = {p.relative_to(site_html).as_posix(): p.stat().st_size
             for p in site_html.rglob("*.html") if "_static" not in p.parts}
    for page in toc_pages():  # every page of the book is among them, the API's included
        assert f"{page}.html" in sizes, page
    big = {page: size for page, size in sizes.items() if size > MAX_PAGE_BYTES}
    assert not big, "pages over 300 kB: " + ", ".join(
        f"{page} ({size / 1000:.0f} kB)" for page, size in sorted(big.items()))
