"""Notebooks that run anywhere, and the fotools wheel, on every build.

A local Sphinx extension (``_config.yml``, ``sphinx: local_extensions``). At
``build-finished`` it

1. builds the fotools wheel from ``pyproject.toml`` and ``src/`` into
   ``<html>/_downloads/`` (``fotools_isodamped-<version>-py3-none-any.whl``), with
   a PEP 503 index at ``_downloads/simple/`` as its stable address:
   ``pip install --extra-index-url <site>/_downloads/simple/ fotools-isodamped``;
2. collects what Sphinx knows about the book (titles, numbered labels,
   equations, citations, API objects) as JSON in ``<build>/notebooks/book.json``;
3. converts each executed chapter notebook with ``tools/notebooks.py`` (a pure
   converter: glue values filled in, cross-references as links to the site, no
   raw MyST, an install cell first) and writes it next to its page,
   ``<html>/<page>.ipynb``, and to ``_sources/<page>.ipynb``, where the page's
   download button points.

The notebooks link to the site at ``FOTOOLS_SITE_URL`` (``html_baseurl``, set by
``fotools_publish``) and install the wheel from there; without it, their links
are relative and they install fotools from the repository.
``python tools/notebooks.py --site-url URL`` re-converts a built site for another
address from ``book.json``.

:func:`executed_notebook` is the one place that knows where the build leaves the
executed notebooks.

The theme's ``.pdf`` entry opens the browser's print dialog for one page. When
the printed book exists (``make pdf`` writes ``_build/pdf/fotools-book.pdf``
next to the site), the build copies it into the site as ``fotools-book.pdf``
and that entry of every page becomes a link to it. The Pages workflow runs
``make pdf`` before ``make book``, so the published site carries the PDF. Whether
the PDF exists is a configuration value (``fotools_printed_book``) that rebuilds
the HTML: when it changes, Sphinx writes every page again even if no source
changed (a ``make book`` right after ``make pdf`` would otherwise copy the PDF
but link it from no page). Without the PDF, an older copy in the site is removed.
"""

from __future__ import annotations

import functools
import importlib.util
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

PDF_NAME = "fotools-book.pdf"
"""File name of the printed book, in ``_build/pdf/`` (``make pdf``) and in the site."""


def printed_book(outdir) -> Path | None:
    """The PDF ``make pdf`` wrote for the site in ``outdir`` (``_build/html``), if any."""
    pdf = Path(outdir).parent / "pdf" / PDF_NAME
    return pdf if pdf.is_file() else None


def _note_printed_book(app, config):
    # an "html" value: a change makes the html builder write every page again (.buildinfo)
    config.fotools_printed_book = PDF_NAME if printed_book(app.outdir) else ""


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
    if exception is not None or app.builder.format != "html":
        return
    pdf, site_copy = printed_book(app.outdir), Path(app.outdir) / PDF_NAME
    if pdf is not None:
        shutil.copy2(pdf, site_copy)
    else:  # no page links it now
        site_copy.unlink(missing_ok=True)


@functools.cache
def _converter():
    spec = importlib.util.spec_from_file_location("fotools_notebooks",
                                                  ROOT / "tools" / "notebooks.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("fotools_notebooks", mod)
    spec.loader.exec_module(mod)
    return mod


def executed_notebook(app, docname: str) -> Path:
    """The executed notebook of ``docname`` that this build wrote (myst-nb's folder)."""
    return Path(app.outdir).parent / "jupyter_execute" / f"{docname}.ipynb"


def _is_notebook(app, docname: str) -> bool:
    path = Path(app.env.doc2path(docname))
    if path.suffix != ".md":
        return False
    head = path.read_text(encoding="utf-8")[:600]
    return head.startswith("---") and "kernelspec:" in head


def _offer_ipynb(app, pagename, templatename, context, doctree):
    if doctree is not None and _is_notebook(app, pagename):
        context["ipynb_source"] = f"{pagename}.ipynb"


def _colab_to_published(app, pagename, templatename, context, doctree):
    """Point the Colab button at the generated notebook on the published branch (the
    theme would link the .md source, which Colab cannot open); drop it off GitHub."""
    repo = (app.config.html_theme_options or {}).get("repository_url", "")
    url = _converter().colab_url(repo, pagename)
    for button in context.get("header_buttons", []):
        items = button.get("buttons") if isinstance(button, dict) else None
        if not items:
            continue
        for item in list(items):
            if item.get("text") == "Colab":
                if url is None:
                    items.remove(item)
                else:
                    item["url"] = url


# ---- the wheel ------------------------------------------------------------------------

def project_version(root: Path = ROOT) -> tuple[str, str]:
    """(distribution name, version) from ``pyproject.toml``."""
    import tomllib

    project = tomllib.loads((root / "pyproject.toml").read_text())["project"]
    return project["name"], project["version"]


def build_wheel(dest: Path, root: Path = ROOT) -> Path:
    """Build the pure-Python wheel of fotools into ``dest`` (from a copy of the sources,
    so the checkout gets no ``build/`` or ``egg-info``); return its path."""
    dest.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "src-tree"
        tree.mkdir()
        for name in ("pyproject.toml", "README.md"):
            shutil.copy(root / name, tree / name)
        shutil.copytree(root / "src", tree / "src",
                        ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info"))
        out = Path(tmp) / "wheel"
        proc = subprocess.run(
            [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
             "--quiet", "-w", str(out), str(tree)], capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError("building the fotools wheel failed:\n" + proc.stderr[-2000:])
        (wheel,) = out.glob("*.whl")
        target = dest / wheel.name
        shutil.copy(wheel, target)
    return target


def write_simple_index(downloads: Path, dist: str, wheel: Path) -> Path:
    """A PEP 503 index ``downloads/simple/<dist>/`` listing ``wheel``: a stable address."""
    import hashlib

    sha = hashlib.sha256(wheel.read_bytes()).hexdigest()
    project = downloads / "simple" / dist
    project.mkdir(parents=True, exist_ok=True)
    (downloads / "simple" / "index.html").write_text(
        f'<!DOCTYPE html><html><body><a href="{dist}/">{dist}</a></body></html>\n')
    (project / "index.html").write_text(
        f'<!DOCTYPE html><html><body><a href="../../{wheel.name}#sha256={sha}" '
        f'data-requires-python="&gt;=3.11">{wheel.name}</a></body></html>\n')
    return project / "index.html"


# ---- what Sphinx knows, as JSON --------------------------------------------------------

def _number(nums) -> str:
    return ".".join(str(n) for n in nums)


def links_data(app) -> dict:
    """Titles, numbered labels, equations, citations and API objects of the book."""
    env = app.env
    std = env.domaindata["std"]
    figs = env.toc_fignumbers
    labels = {}
    for label, (doc, anchor) in std["anonlabels"].items():
        if doc not in env.titles:
            continue
        title = std["labels"].get(label, (doc, anchor, ""))[2]
        number, kind = "", ""
        for figtype, ids in figs.get(doc, {}).items():
            if anchor in ids:
                number, kind = _number(ids[anchor]), figtype
                break
        else:
            secs = env.toc_secnumbers.get(doc, {})
            nums = secs.get(f"#{anchor}")
            if nums is None and label.startswith("ch-") and title == env.titles[doc].astext():
                nums = secs.get("")
            if nums:
                number, kind = _number(nums), "section"
        if kind == "exercise":
            title = f"Exercise {number}"
        labels[label] = [doc, anchor, title, number, kind]
    equations = {}
    for label, (doc, eqno) in env.domaindata["math"]["objects"].items():
        anchor = f"equation-{label}"
        nums = figs.get(doc, {}).get("displaymath", {}).get(anchor)
        equations[label] = [doc, anchor, "", _number(nums) if nums else str(eqno), "equation"]
    from pybtex.richtext import Text

    citations = {}
    for c in env.domaindata.get("cite", {}).get("citations", []):
        people = [Text.from_latex(" ".join(p.prelast_names + p.last_names) or str(p))
                  .render_as("text") for p in c.entry.persons.get("author", [])]
        who = (people[0] if len(people) == 1 else " and ".join(people) if len(people) == 2
               else f"{people[0]} et al." if people else c.key)
        text = f"{who}, {c.entry.fields.get('year', 'n.d.')}"
        citations[c.key] = [c.bibliography_key.docname, c.citation_id, text, "", "citation"]
    objects = {name: [o.docname, o.node_id, "", "", o.objtype]
               for name, o in env.domaindata["py"]["objects"].items()}
    return {"docs": {doc: t.astext() for doc, t in env.titles.items()},
            "labels": labels, "equations": equations, "citations": citations,
            "objects": objects, "numfig_format": dict(app.config.numfig_format or {})}


def _write_notebooks(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    conv = _converter()
    outdir = Path(app.outdir)
    build_dir = outdir.parent
    dist, version = project_version()
    downloads = outdir / "_downloads"
    wheel = build_wheel(downloads)
    write_simple_index(downloads, dist, wheel)
    site_url = app.config.html_baseurl or None
    executed = {}
    for docname in sorted(app.env.found_docs):
        if _is_notebook(app, docname):
            path = executed_notebook(app, docname)
            if not path.exists():
                raise RuntimeError(f"no executed notebook for {docname} at {path}")
            executed[docname] = path.relative_to(build_dir).as_posix() \
                if path.is_relative_to(build_dir) else str(path)
    book = {**links_data(app), "executed": executed, "html": outdir.relative_to(build_dir)
            .as_posix(), "version": version, "wheel": wheel.name, "site_url": site_url,
            "repository_url": (app.config.html_theme_options or {}).get("repository_url"),
            "ref": (app.config.html_theme_options or {}).get("repository_branch") or "main"}
    store = build_dir / "notebooks"
    store.mkdir(parents=True, exist_ok=True)
    (store / conv.BOOK_JSON).write_text(json.dumps(book, indent=1, sort_keys=True))
    conv.write_site_notebooks(book, build_dir=build_dir, site_url=site_url)


def setup(app):
    # before sphinx-book-theme builds its header buttons (priority 500)
    app.connect("html-page-context", _offer_ipynb, priority=400)
    # after sphinx-book-theme's launch buttons (priority 501)
    app.connect("html-page-context", _colab_to_published, priority=900)
    app.connect("build-finished", _write_notebooks)
    app.add_config_value("fotools_printed_book", "", "html", types=[str])
    app.connect("config-inited", _note_printed_book)
    # after sphinx-book-theme has built them (priority 501)
    app.connect("html-page-context", _link_pdf, priority=600)
    app.connect("build-finished", _copy_pdf)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
