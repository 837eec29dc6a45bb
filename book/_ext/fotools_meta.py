"""Page metadata for the fotools book: an ``og:`` description on every page.

A local Sphinx extension (``_config.yml``, ``sphinx: local_extensions``). At
``html-page-context`` it adds ``og:title``, ``og:type`` and ``og:description``
meta tags to each page, and ``og:url`` when the site's address is known
(``html_baseurl``, which ``fotools_publish`` takes from ``FOTOOLS_SITE_URL``).
The description is the page's own first paragraph (for a chapter, the first
paragraph of its Overview), cut at a word boundary, so it always says what that
page is about and never drifts from it.
"""

from __future__ import annotations

import html
import re

from docutils import nodes

MAX_CHARS = 200
FALLBACK = ("An interactive textbook on fractional-order phase shapers that make PID "
            "loops iso-damped, with a tested Python package.")


def _first_paragraph(doctree) -> str:
    for para in doctree.findall(nodes.paragraph):
        # inline math reads as words: \alpha -> alpha, braces dropped
        text = re.sub(r"\\([A-Za-z]+)", r"\1", para.astext()).replace("{", "").replace("}", "")
        text = " ".join(text.split())
        if len(text) > 40:  # skip captions, labels and one-word lines
            return text
    return ""


def _shorten(text: str, limit: int = MAX_CHARS) -> str:
    if len(text) <= limit:
        return text
    cut = text[:limit].rsplit(" ", 1)[0]
    return re.sub(r"[,;:.\s]+$", "", cut) + "..."


def _add_meta(app, pagename, templatename, context, doctree):
    description = _shorten(_first_paragraph(doctree)) if doctree is not None else ""
    description = description or FALLBACK
    title = re.sub(r"<[^>]+>", "", context.get("title") or app.config.project)
    tags = [
        f'<meta property="og:title" content="{html.escape(title, quote=True)}" />',
        '<meta property="og:type" content="website" />',
        f'<meta property="og:description" content="{html.escape(description, quote=True)}" />',
        f'<meta name="description" content="{html.escape(description, quote=True)}" />',
    ]
    if context.get("pageurl"):
        url = html.escape(context["pageurl"], quote=True)
        tags.append(f'<meta property="og:url" content="{url}" />')
    context["metatags"] = context.get("metatags", "") + "\n".join(tags) + "\n"


def setup(app):
    app.connect("html-page-context", _add_meta)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
