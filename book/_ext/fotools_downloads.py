"""A ``.ipynb`` download for every chapter page.

A local Sphinx extension (``_config.yml``, ``sphinx: local_extensions``). The
chapters are MyST Markdown notebooks, so Sphinx's download button offers only
the ``.md`` source. This extension converts each notebook page with jupytext
at the end of the build (the text stays the only source; nothing is
committed twice) into ``_sources/<page>.ipynb``, without outputs so that it
runs fresh in JupyterLab, and points sphinx-book-theme's ``.ipynb`` download
entry at it.
"""

from __future__ import annotations

from pathlib import Path

import jupytext
import nbformat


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
    return {"parallel_read_safe": True, "parallel_write_safe": True}
