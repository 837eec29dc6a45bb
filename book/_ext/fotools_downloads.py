"""Notebooks that run anywhere, and the fotools wheel, on every build.

A local Sphinx extension (``_config.yml``, ``sphinx: local_extensions``). At
``build-finished`` it

1. builds the fotools wheel from ``pyproject.toml`` and ``src/`` into
   ``<html>/_downloads/`` (``fotools_isodamped-<version>-py3-none-any.whl``), with
   ``fotools/_build.json`` naming its build (:func:`build_id`, a content hash), and a
   PEP 503 index at ``_downloads/simple/`` (for ``pip --index-url``/``--find-links``;
   not ``--extra-index-url``, which would also ask the registry for the name);
2. collects what Sphinx knows about the book (titles, numbered labels,
   equations, citations and their entries, API objects) as JSON in
   ``<build>/notebooks/book.json``;
3. converts each executed chapter notebook with ``tools/notebooks.py`` (a pure
   converter: glue values filled in, cross-references as links, no raw MyST, a first
   cell that carries the wheel and installs it) and writes it next to its page,
   ``<html>/<page>.ipynb``, and to ``_sources/<page>.ipynb``, where the page's
   download button points;
4. writes the student kit and the lecturer's kit (tools/student.py) and copies their
   zips into ``_downloads/``, where the ``{kit}`` role of the index and the lecturer's
   page links them.

The notebooks link to the site at ``FOTOOLS_SITE_URL`` (``html_baseurl``, set by
``fotools_publish``) when it is set; without it, they link each other's notebooks. Either
way they install fotools from themselves, never from an address.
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
def _tool(stem: str):
    """The script ``tools/<stem>.py`` as a module (``fotools_<stem>``), loaded once."""
    spec = importlib.util.spec_from_file_location(f"fotools_{stem}",
                                                  ROOT / "tools" / f"{stem}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault(f"fotools_{stem}", mod)
    spec.loader.exec_module(mod)
    return mod


def _converter():
    """tools/notebooks.py, the notebook converter."""
    return _tool("notebooks")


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
    """Point the Colab and Binder buttons at the generated notebook on the published branch
    (the theme would link the .md source, whose glued numbers only Sphinx fills in, and
    which Colab cannot open at all); drop them off GitHub."""
    options = app.config.html_theme_options or {}
    repo = options.get("repository_url", "")
    hub = (options.get("launch_buttons") or {}).get("binderhub_url") or "https://mybinder.org"
    urls = {"Colab": _converter().colab_url(repo, pagename),
            "Binder": _converter().binder_url(repo, pagename, binderhub=hub)}
    for button in context.get("header_buttons", []):
        items = button.get("buttons") if isinstance(button, dict) else None
        if not items:
            continue
        for item in list(items):
            if item.get("text") in urls:
                if urls[item["text"]] is None:
                    items.remove(item)
                else:
                    item["url"] = urls[item["text"]]


# ---- the wheel ------------------------------------------------------------------------

def project_version(root: Path = ROOT) -> tuple[str, str]:
    """(distribution name, version) from ``pyproject.toml``."""
    import tomllib

    project = tomllib.loads((root / "pyproject.toml").read_text())["project"]
    return project["name"], project["version"]


BUILD_FILE = "_build.json"
"""The file inside the wheel's ``fotools/`` folder that names its build (:func:`build_id`)."""


def build_id(tree: Path) -> str:
    """The build of a source tree: SHA-256 of ``pyproject.toml`` and every file of
    ``src/fotools`` (paths and bytes, in sorted order), the wheel's content.

    A notebook's first cell compares it with the ``_build.json`` of the installed
    ``fotools``: the same version with other code is another build.
    """
    import hashlib

    digest = hashlib.sha256()
    files = [tree / "pyproject.toml", *sorted(p for p in (tree / "src" / "fotools").rglob("*")
                                              if p.is_file() and p.name != BUILD_FILE)]
    for path in files:
        digest.update(path.relative_to(tree).as_posix().encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()


def build_wheel(dest: Path, root: Path = ROOT) -> Path:
    """Build the pure-Python wheel of fotools into ``dest`` (from a copy of the sources,
    so the checkout gets no ``build/`` or ``egg-info``); return its path.

    The copy's ``fotools/_build.json`` holds ``{"version", "build"}`` (:func:`build_id`),
    so an installed ``fotools`` tells which build it is.
    """
    dest.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "src-tree"
        tree.mkdir()
        for name in ("pyproject.toml", "README.md"):
            shutil.copy(root / name, tree / name)
        shutil.copytree(root / "src", tree / "src",
                        ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info",
                                                      BUILD_FILE))
        (tree / "src" / "fotools" / BUILD_FILE).write_text(json.dumps(
            {"version": project_version(root)[1], "build": build_id(tree)}, sort_keys=True))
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
    citations, references = {}, {}
    for c in env.domaindata.get("cite", {}).get("citations", []):
        people = [_latex_braces(" ".join(p.prelast_names + p.last_names) or str(p))
                  for p in c.entry.persons.get("author", [])]
        who = (people[0] if len(people) == 1 else " and ".join(people) if len(people) == 2
               else f"{people[0]} et al." if people else c.key)
        text = f"{who}, {c.entry.fields.get('year', 'n.d.')}"
        citations[c.key] = [c.bibliography_key.docname, c.citation_id, text, "", "citation"]
        references[c.key] = reference_text(c.entry)
    objects = {name: [o.docname, o.node_id, "", "", o.objtype]
               for name, o in env.domaindata["py"]["objects"].items()}
    return {"docs": {doc: t.astext() for doc, t in env.titles.items()},
            "labels": labels, "equations": equations, "citations": citations,
            "references": references, "objects": objects,
            "numfig_format": dict(app.config.numfig_format or {})}


def _latex_braces(text: str) -> str:
    """A BibTeX field as Markdown: accents written in LaTeX become their letters, braces
    that only protect case go, and math stays as written."""
    import codecs

    import latexcodec  # noqa: F401 - registers the "ulatex" codec (a pybtex dependency)

    parts = text.split("$")
    for i in range(0, len(parts), 2):  # outside $...$: {N}ewton, {\'a}, {\AA}str{\"o}m
        part = parts[i]
        core = codecs.decode(part.strip(), "ulatex") if part.strip() else ""
        lead, trail = part[:len(part) - len(part.lstrip())], part[len(part.rstrip()):]
        parts[i] = lead + core.replace("{", "").replace("}", "") + trail
    return "$".join(parts)


def reference_text(entry) -> str:
    """One bibliography entry in Markdown (authors, year, title, where, pages, DOI), for the
    reference list a downloaded notebook ends with."""
    people = [" ".join(p.first_names + p.middle_names + p.prelast_names + p.last_names)
              for p in entry.persons.get("author", [])]
    who = ", ".join(people[:-1]) + f" and {people[-1]}" if len(people) > 1 else "".join(people)
    f = entry.fields
    where = f.get("journal") or f.get("booktitle") or f.get("publisher") or f.get("school", "")
    volume = f.get("volume", "") + (f"({f['number']})" if f.get("number") else "")
    parts = [f"{_latex_braces(who)} ({f.get('year', 'n.d.')}).",
             f"{_latex_braces(f.get('title', ''))}." if f.get("title") else "",
             f"*{_latex_braces(where)}*" + (f", {volume}" if volume else "")
             + (f", {f['pages'].replace('--', '–')}" if f.get("pages") else "") + "."
             if where else "",
             f"doi:{f['doi']}" if f.get("doi") else ""]
    return " ".join(p for p in parts if p)


def widget_modules(root: Path = ROOT) -> list[str]:
    """The import names of the ``widgets`` extra of ``pyproject.toml`` (anywidget, ...)."""
    import re
    import tomllib

    project = tomllib.loads((root / "pyproject.toml").read_text())["project"]
    return [re.match(r"[A-Za-z0-9_.-]+", req).group(0).replace("-", "_")
            for req in project["optional-dependencies"]["widgets"]]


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
    import zipfile

    with zipfile.ZipFile(wheel) as z:
        build = json.loads(z.read(f"fotools/{BUILD_FILE}"))["build"]
    book = {**links_data(app), "executed": executed, "html": outdir.relative_to(build_dir)
            .as_posix(), "version": version, "wheel": wheel.name, "build": build,
            "dist": dist, "widget_modules": widget_modules(), "site_url": site_url,
            "repository_url": (app.config.html_theme_options or {}).get("repository_url"),
            "ref": (app.config.html_theme_options or {}).get("repository_branch") or "main"}
    store = build_dir / "notebooks"
    store.mkdir(parents=True, exist_ok=True)
    (store / conv.BOOK_JSON).write_text(json.dumps(book, indent=1, sort_keys=True))
    conv.write_site_notebooks(book, build_dir=build_dir, site_url=site_url)
    write_kits(build_dir, downloads)


def write_kits(build_dir: Path, downloads: Path) -> list[Path]:
    """The student kit and the lecturer's kit (tools/student.py), made from this build
    into ``<build>/kits/`` and copied into the site's ``_downloads/`` (the {kit} role's
    links): the published site always offers the current kits."""
    student = _tool("student")
    kits = Path(build_dir) / "kits"
    shutil.rmtree(kits, ignore_errors=True)
    made = [student.build(kits / "student", build_dir=build_dir)[1],
            student.build_lecturer(kits / "lecturer", build_dir=build_dir)[1]]
    for z in made:
        shutil.copy2(z, downloads / z.name)
    return [downloads / z.name for z in made]


def _kit_role(name, rawtext, text, lineno, inliner, options=None, content=None):
    """``{kit}`student``` or ``{kit}`lecturer```: a link to that kit's zip on the site."""
    from docutils import nodes

    kits = _converter().KITS
    if text not in kits:
        msg = inliner.reporter.error(f"kit must be one of {', '.join(kits)}, got {text!r}",
                                     line=lineno)
        return [inliner.problematic(rawtext, rawtext, msg)], [msg]
    docname = inliner.document.settings.env.docname
    uri = "../" * docname.count("/") + "_downloads/" + kits[text]
    return [nodes.reference(rawtext, kits[text], refuri=uri,
                            classes=["fotools-kit"])], []


def setup(app):
    # before sphinx-book-theme builds its header buttons (priority 500)
    app.connect("html-page-context", _offer_ipynb, priority=400)
    # after sphinx-book-theme's launch buttons (priority 501)
    app.connect("html-page-context", _colab_to_published, priority=900)
    app.connect("build-finished", _write_notebooks)
    app.add_role("kit", _kit_role)
    app.add_config_value("fotools_printed_book", "", "html", types=[str])
    app.connect("config-inited", _note_printed_book)
    # after sphinx-book-theme has built them (priority 501)
    app.connect("html-page-context", _link_pdf, priority=600)
    app.connect("build-finished", _copy_pdf)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
