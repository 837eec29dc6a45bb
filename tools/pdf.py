"""Print every chapter to PDF with headless Chromium and join them (``make pdf``).

Each page of ``_toc.yml`` is printed by Debian's Chromium (``--print-to-pdf``,
no LaTeX, no download) from a local server, after MathJax has typeset it, and
the pages are joined with poppler's ``pdfunite`` into
``_build/pdf/fotools-book.pdf``. ``--lecturer`` prints the lecturer's copy:
every folded solution expanded (``_static/print.css``).
"""

from __future__ import annotations

import argparse
import functools
import http.server
import shutil
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
HTML = ROOT / "_build" / "html"
OUT = ROOT / "_build" / "pdf"
CHROMIUM_ARGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
    "--disable-component-update", "--no-first-run", "--disable-sync", "--disable-quic",
    "--no-pdf-header-footer", "--run-all-compositor-stages-before-draw",
    "--virtual-time-budget=20000",
]


def toc_pages(toc_file: Path = ROOT / "_toc.yml") -> list[str]:
    """Page names of the book (``book/index``, ...) in reading order, each chapter's
    sections after it (the API reference's pages, one per module)."""
    toc = yaml.safe_load(toc_file.read_text())

    def with_sections(entries):
        return [page for entry in entries
                for page in [entry["file"], *with_sections(entry.get("sections", []))]]

    pages = [toc["root"]]
    for part in toc.get("parts", []):
        pages += with_sections(part.get("chapters", []))
    pages += with_sections(toc.get("chapters", []))
    return pages


def _without_blank_tail(pdf: Path, work: Path) -> Path:
    """The printed page without a blank last sheet: Chromium adds one when the content ends
    at a sheet's foot (its bottom margin spills over), and a blank sheet in a book is a
    fault. A sheet is blank when its rendering has no dark pixel at all."""
    info = subprocess.run(["pdfinfo", str(pdf)], capture_output=True, text=True, check=True)
    n = int(next(ln.split()[-1] for ln in info.stdout.splitlines() if ln.startswith("Pages:")))
    if n < 2:
        return pdf
    png = work / f"{pdf.stem}-last"
    subprocess.run(["pdftoppm", "-r", "30", "-gray", "-f", str(n), "-l", str(n), "-singlefile",
                    str(pdf), str(png)], check=True)
    data = (png.with_suffix(".pgm")).read_bytes()
    pixels = data.split(b"\n", 3)[3]  # P5 header: magic, size, maxval, then the pixels
    if min(pixels) < 200:
        return pdf
    trimmed = pdf.with_name(pdf.stem + "-trimmed.pdf")
    pages = []
    for k in range(1, n):
        one = work / f"{pdf.stem}-p{k}.pdf"
        subprocess.run(["pdfseparate", "-f", str(k), "-l", str(k), str(pdf), str(one)],
                       check=True)
        pages.append(one)
    subprocess.run(["pdfunite", *map(str, pages), str(trimmed)], check=True)
    return trimmed


def find_chromium() -> str:
    """Path of the Chromium binary, or a clear error."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    raise SystemExit("make pdf needs Chromium: apt-get install -y chromium")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--lecturer", action="store_true", help="expand every solution")
    parser.add_argument("--only", nargs="+", metavar="PAGE", default=None,
                        help="print only these pages (e.g. book/carlson); for tests")
    parser.add_argument("--out", default=None, help="name of the joined PDF in _build/pdf")
    parser.add_argument("--html", default=str(HTML), help="the built site (default _build/html)")
    args = parser.parse_args()
    html = Path(args.html)
    if not (html / "index.html").exists():
        raise SystemExit(f"no built site in {html}: run `make book` first")
    if shutil.which("pdfunite") is None:
        raise SystemExit("make pdf needs pdfunite: apt-get install -y poppler-utils")
    chromium = find_chromium()
    OUT.mkdir(parents=True, exist_ok=True)
    handler = functools.partial(_QuietHandler, directory=str(html))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    base = f"http://127.0.0.1:{server.server_address[1]}"
    query = "?lecturer=1" if args.lecturer else ""
    parts = []
    # the pages and Chromium's profile in a folder of this run: two prints at once (or a
    # profile lock a killed Chromium left behind) never meet
    work = Path(tempfile.mkdtemp(prefix="pages-", dir=OUT))
    try:
        pages = toc_pages()
        if args.only:
            unknown = sorted(set(args.only) - set(pages))
            if unknown:
                raise SystemExit(f"--only: not pages of the book: {unknown}")
            pages = [p for p in pages if p in args.only]
        for i, page in enumerate(pages):
            pdf = work / f"{i:02d}-{Path(page).name}.pdf"
            cmd = [chromium, *CHROMIUM_ARGS, f"--user-data-dir={work / 'chromium'}",
                   f"--print-to-pdf={pdf}", f"{base}/{page}.html{query}"]
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
            if proc.returncode != 0 or not pdf.exists():
                sys.stderr.write(proc.stderr[-2000:])
                raise SystemExit(f"printing {page} failed")
            parts.append(_without_blank_tail(pdf, work))
            print(f"printed {page}", flush=True)
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise
    finally:
        server.shutdown()
    name = args.out or ("fotools-book-lecturer.pdf" if args.lecturer else "fotools-book.pdf")
    book = OUT / name
    try:
        subprocess.run(["pdfunite", *map(str, parts), str(work / name)], check=True)
        (work / name).replace(book)  # whole, never half written
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"book PDF: {book}")
    return 0


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format, *args):  # one line per request is noise here
        pass


if __name__ == "__main__":
    raise SystemExit(main())
