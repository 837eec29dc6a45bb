"""A ``.ipynb`` download for every chapter page.

A local Sphinx extension (``_config.yml``, ``sphinx: local_extensions``). The
chapters are MyST Markdown notebooks, so Sphinx's download button offers only
the ``.md`` source. This extension converts each notebook page with jupytext
at the end of the build (the text stays the only source; nothing is
committed twice) into ``_sources/<page>.ipynb``, without outputs so that it
runs fresh in JupyterLab, and points sphinx-book-theme's ``.ipynb`` download
entry at it.

The theme's ``.pdf`` entry opens the browser's print dialog for one page. When
the printed book exists (``make pdf`` writes ``_build/pdf/fotools-book.pdf``
next to the site), the build copies it into the site as ``fotools-book.pdf``
and that entry of every page becomes a link to it. The Pages workflow runs
``make pdf`` before ``make book``, so the published site carries the PDF.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import jupytext
import nbformat

PDF_NAME = "fotools-book.pdf"
"""File name of the printed book, in ``_build/pdf/`` (``make pdf``) and in the site."""


def printed_book(outdir) -> Path | None:
    """The PDF ``make pdf`` wrote for the site in ``outdir`` (``_build/html``), if any."""
    pdf = Path(outdir).parent / "pdf" / PDF_NAME
    return pdf if pdf.is_file() else None


def _link_pdf(app, pagename, templatename, context, doctree):
    if printed_book(app.outdir) is None:
        return
    for group in context.get("header_buttons", []):
        for i, button in enumerate(group.get("buttons", [])):
            if button.get("label") == "download-pdf-button":
                group["buttons"][i] = {
                    "type": "link", "url": context["pathto"](PDF_NAME, 1), "text": ".pdf",
                    "tooltip": "Download the whole book (PDF)", "icon": "fas fa-file-pdf",
                    "label": "download-pdf-button",
                }


def _copy_pdf(app, exception):
    pdf = printed_book(app.outdir)
    if exception is None and app.builder.format == "html" and pdf is not None:
        shutil.copy2(pdf, Path(app.outdir) / PDF_NAME)


def _notebook_source(app, docname: str) -> Path | None:
    path = Path(app.env.doc2path(docname))
    if path.suffix != ".md":
        return None
    head = path.read_text(encoding="utf-8")[:600]
    return path if head.startswith("---") and "kernelspec:" in head else None


def _offer_ipynb(app, pagename, templatename, context, doctree):
    if doctree is not None and _notebook_source(app, pagename) is not None:
        context["ipynb_source"] = f"{pagename}.ipynb"


def _write_notebooks(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    out = Path(app.outdir) / "_sources"
    for docname in sorted(app.env.found_docs):
        src = _notebook_source(app, docname)
        if src is None:
            continue
        nb = jupytext.read(src)
        target = out / f"{docname}.ipynb"
        target.parent.mkdir(parents=True, exist_ok=True)
        nbformat.write(nb, target)


def setup(app):
    # before sphinx-book-theme builds its header buttons (priority 500)
    app.connect("html-page-context", _offer_ipynb, priority=400)
    app.connect("build-finished", _write_notebooks)
    # after sphinx-book-theme has built them (priority 501)
    app.connect("html-page-context", _link_pdf, priority=600)
    app.connect("build-finished", _copy_pdf)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
