"""Accessibility fixes for the theme's own markup (WCAG 2.1 AA, checked by axe-core).

A local Sphinx extension (``_config.yml``, ``sphinx: local_extensions``). The
theme stack of jupyter-book 1.0.4 (pydata-sphinx-theme, sphinx-book-theme,
myst-nb, docutils) writes markup that axe-core flags on every page;
``tests/test_a11y.py`` runs axe on every page of the built site. The fixes are
made where the markup is written, not by excluding axe rules:

* **Search and colour-mode buttons** (``label-content-name-mismatch``): the
  templates in ``book/_ext/templates/`` override pydata-sphinx-theme's
  ``search-button-field.html`` and ``theme-switcher.html``. The search button is
  named by its visible word "Search" (its ``Ctrl+K`` hint is hidden from screen
  readers and announced as ``aria-keyshortcuts``); the colour-mode icons, whose
  titles were text inside a button named "Color mode", are marked decorative.
* **"Toggle hidden content" summaries** (``label-content-name-mismatch``):
  myst-nb's hidden-input cells open with ``<summary aria-label="Toggle hidden
  content">`` around the visible words "Show code cell source". The summary is
  written without the aria-label, so its name is what a reader sees.
* **The sidebar's section toggles** (``summary-name``, serious): a chapter with
  sections in ``_toc.yml`` (the API reference's pages) gets a ``<summary>`` that
  holds only a chevron marked ``role="presentation"``, so the toggle has no name.
  The sidebar (pydata-sphinx-theme's ``generate_toctree_html``) is handed back with
  each such summary named after its chapter (:func:`name_nav_toggles`).
* **The bibliography** (``aria-required-children``, critical): docutils wraps
  citations in ``role="list"`` and gives each the deprecated DPUB role
  ``doc-biblioentry``, which is not a list item. Each citation is written as
  ``role="listitem"``.

* **Figures** (WCAG 1.1.1): Sphinx gives an image without alt text its file
  path as alt ("../_images/a6ae….png"). Every figure cell of a chapter gives its image a
  short plain-language description of its own (``mystnb: image: alt:``), which a
  screen reader reads before the caption, so it must not repeat it. A figure image
  without one is a build warning (the build runs with ``-W``, so it fails); it
  gets its caption meanwhile. An image with neither caption nor alt is marked
  decorative (``alt=""``) and logged.
* **Sharp figures**: the chapters' kernels draw matplotlib figures at twice
  their pixel size (IPython's ``InlineBackend.figure_formats = {"retina"}``),
  shown at their normal size, so they are sharp on a 2x screen. The setting
  reaches every kernel the build starts through ``IPYTHONDIR``, a folder under
  the build output holding one ``ipython_kernel_config.py``, written by
  ``tools/execute.py`` (``kernel_profile``) for the pre-step's kernels and here
  for any kernel Sphinx starts; no chapter and no reader's own IPython profile
  changes.

Contrast fixes (links inside exercise boxes) are in ``_static/fotools.css``.
"""

from __future__ import annotations

import importlib.util
import os
import sys
from html import escape
from pathlib import Path

from docutils import nodes
from sphinx.util import logging

_log = logging.getLogger(__name__)

__all__ = ["setup", "TEMPLATES"]

TEMPLATES = Path(__file__).resolve().parent / "templates"
"""Folder of the theme template overrides (searched before the theme's own)."""


def _add_templates(app, config):
    path = str(TEMPLATES)
    if path not in config.templates_path:
        config.templates_path.insert(0, path)


def _retina_kernels(app, config):
    """Point the kernels Sphinx starts at the book's IPython profile (2x figures, figure
    check): the one the pre-step's kernels use (``tools/execute.py``)."""
    spec = importlib.util.spec_from_file_location(
        "fotools_execute_tool", Path(__file__).resolve().parents[2] / "tools" / "execute.py")
    tool = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = tool  # dataclasses look their module up by name
    spec.loader.exec_module(tool)
    os.environ["IPYTHONDIR"] = str(tool.kernel_profile())


def figure_alt_texts(doctree) -> int:
    """Give every image in a figure without alt text its caption; return how many changed.

    An image whose alt is missing or is its own path (Sphinx's fallback) counts as
    having none. Images outside figures with no alt are marked decorative.
    """
    changed = 0
    for fig in doctree.findall(nodes.figure):
        caps = [c for c in fig.children if isinstance(c, nodes.caption)]
        text = " ".join(caps[0].astext().split()) if caps else ""
        for img in fig.findall(nodes.image):
            alt = img.get("alt", "")
            if text and (not alt or alt == img.get("uri")):
                img["alt"] = text
                changed += 1
    for img in doctree.findall(nodes.image):
        if not img.get("alt") or img.get("alt") == img.get("uri"):
            img["alt"] = ""
            img["classes"].append("fo-decorative")
    return changed


def _alt_texts(app, doctree, docname):
    for fig in doctree.findall(nodes.figure):
        for img in fig.findall(nodes.image):
            if not img.get("alt") or img.get("alt") == img.get("uri"):
                _log.warning(f"{docname}: the figure {fig.get('ids')} has no alt text of its own; "
                             "give its cell `mystnb: image: alt:` a short description that "
                             "does not repeat the caption", location=fig)
    figure_alt_texts(doctree)
    for img in doctree.findall(nodes.image):
        if "fo-decorative" in img["classes"]:
            _log.info(f"{docname}: image {img.get('uri')} has no caption or alt; marked decorative")


def visit_hide_cell_input(self, node):
    """myst-nb's ``HideCodeCellNode`` visitor, without the summary's aria-label."""
    classes = " ".join(node["classes"])
    self.body.append(f'<details class="admonition hide {classes}">\n')
    self.body.append("<summary>\n")
    self.body.append(f'<p class="collapsed admonition-title">{escape(node["prompt_show"])}</p>\n')
    self.body.append(f'<p class="expanded admonition-title">{escape(node["prompt_hide"])}</p>\n')
    self.body.append("</summary>\n")


def depart_hide_cell_input(self, node):
    self.body.append("</details>\n")


def visit_citation(self, node):
    """docutils' HTML5 citation, as a list item of its ``role="list"`` wrapper."""
    if not isinstance(node.previous_sibling(), type(node)):
        self.body.append('<div role="list" class="citation-list">\n')
    self.body.append(self.starttag(node, "div", classes=[node.tagname], role="listitem"))


def depart_citation(self, node):
    self.body.append("</div>\n")
    if not isinstance(node.next_node(descend=False, siblings=True), type(node)):
        self.body.append("</div>\n")


def name_nav_toggles(soup):
    """Give every section toggle of the sidebar (a ``<summary>`` with no text, after its
    chapter's link) the name ``"<chapter>: its pages"``; ``soup`` is the theme's
    BeautifulSoup of the sidebar, changed in place and returned.

    >>> from bs4 import BeautifulSoup
    >>> str(name_nav_toggles(BeautifulSoup(
    ...     '<li class="has-children"><a class="reference internal" href="api.html">API '
    ...     '<em>ref</em></a><details><summary><span class="toctree-toggle" '
    ...     'role="presentation"></span></summary><ul></ul></details></li>',
    ...     "html.parser")))  # doctest: +ELLIPSIS
    '...<summary aria-label="API ref: its pages"><span...'
    """
    for summary in soup.find_all("summary"):
        link = summary.find_parent("li")
        link = link and link.find("a", class_="reference", recursive=False)
        if not summary.get_text(strip=True) and not summary.get("aria-label") and link:
            summary["aria-label"] = f"{' '.join(link.get_text().split())}: its pages"
    return soup


def _named_toctree(app, pagename, templatename, context, doctree):
    generate = context.get("generate_toctree_html")
    if generate is None or getattr(generate, "fotools_named", False):
        return

    def named(kind, *args, **kwargs):
        out = generate(kind, *args, **kwargs)
        return name_nav_toggles(out) if hasattr(out, "find_all") else out

    named.fotools_named = True
    context["generate_toctree_html"] = named


def setup(app):
    from myst_nb.sphinx_ import HideCodeCellNode

    app.connect("config-inited", _add_templates)
    app.connect("config-inited", _retina_kernels)
    app.connect("doctree-resolved", _alt_texts)
    # after pydata-sphinx-theme puts generate_toctree_html into the context (priority 500)
    app.connect("html-page-context", _named_toctree, priority=900)
    app.add_node(HideCodeCellNode, override=True,
                 html=(visit_hide_cell_input, depart_hide_cell_input))
    app.add_node(nodes.citation, override=True, html=(visit_citation, depart_citation))
    return {"parallel_read_safe": True, "parallel_write_safe": True}
