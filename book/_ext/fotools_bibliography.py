"""The bibliography renders the math of its entries' titles.

A local Sphinx extension (``_config.yml``, ``sphinx: local_extensions``).
sphinxcontrib-bibtex formats each entry with pybtex, which turns a title's LaTeX into
plain text: accents become letters, but ``$...$`` stays as dollar signs, and the braces
inside it go, so ``$(1/s)^{1/n}$`` comes out as ``$(1/s)^1/n$``, with the exponent
misstated, and ``{$H_\\infty$}`` as ``$H_\\infty $``. At ``doctree-resolved`` this extension
replaces every ``$...$`` of a citation's text by a math node holding the TeX as the
``.bib`` file writes it (:func:`bib_math`), which MathJax typesets like the book's own
inline math. A ``$...$`` that the ``.bib`` files do not explain is a build warning.

The notebooks' reference lists (``book/_ext/fotools_downloads.py``) read the raw fields
themselves and keep the math as written.
"""

from __future__ import annotations

import re
from pathlib import Path

from docutils import nodes
from sphinx.util import logging

_log = logging.getLogger(__name__)

__all__ = ["bib_math", "math_runs", "setup"]

_MATH = re.compile(r"\$([^$]+)\$")


def _key(tex: str) -> str:
    """What is left of a ``$...$`` once pybtex has rendered it: no braces, no spaces."""
    return re.sub(r"[{}\s]", "", tex)


def bib_math(bibfiles) -> dict[str, str]:
    """``{rendered key: TeX}`` of every ``$...$`` in every field of the given ``.bib`` files.

    The key is the math as it appears in the rendered entry with braces and blanks
    removed (:func:`_key`), the value the TeX as written in the file.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> bib = pathlib.Path(tempfile.mkdtemp()) / "x.bib"
    >>> _ = bib.write_text("@article{a, title = {Capacitors $(1/s)^{1/n}$ and {$H_\\\\infty$}}}")
    >>> bib_math([bib])
    {'(1/s)^1/n': '(1/s)^{1/n}', 'H_\\\\infty': 'H_\\\\infty'}
    """
    from pybtex.database import parse_file

    found: dict[str, str] = {}
    for path in bibfiles:
        for entry in parse_file(str(path)).entries.values():
            for value in entry.fields.values():
                for tex in _MATH.findall(str(value)):
                    found[_key(tex)] = tex.strip()
    return found


def math_runs(text: str, known: dict[str, str]):
    """Split ``text`` into plain strings and ``(tex,)`` math pieces, and list the unknown.

    Examples
    --------
    >>> math_runs("Capacitors $(1/s)^1/n$ by", {"(1/s)^1/n": "(1/s)^{1/n}"})
    (['Capacitors ', ('(1/s)^{1/n}',), ' by'], [])
    """
    pieces, unknown = [], []
    for i, part in enumerate(_MATH.split(text)):
        if i % 2 == 0:
            if part:
                pieces.append(part)
            continue
        tex = known.get(_key(part))
        if tex is None:
            unknown.append(part)
            tex = part.strip()
        pieces.append((tex,))
    return pieces, unknown


def _typeset_citations(app, doctree, docname):
    cites = list(doctree.findall(nodes.citation))
    if not cites:
        return
    known, typeset = app.fotools_bib_math, False
    for cite in cites:
        for para in list(cite.findall(nodes.paragraph)):
            children = list(para.children)
            i = 0
            while i < len(children):  # runs of adjacent text nodes (pybtex splits them)
                if not isinstance(children[i], nodes.Text):
                    i += 1
                    continue
                j = i
                while j < len(children) and isinstance(children[j], nodes.Text):
                    j += 1
                run = "".join(str(t) for t in children[i:j])
                if "$" in run:
                    pieces, unknown = math_runs(run, known)
                    for tex in unknown:
                        _log.warning(f"{docname}: the math ${tex}$ of a citation is not in the "
                                     "bibliography's .bib files as written", location=cite)
                    new = [nodes.math(p[0], p[0]) if isinstance(p, tuple) else nodes.Text(p)
                           for p in pieces]
                    at = para.index(children[i])
                    for old in children[i:j]:
                        para.remove(old)
                    for k, node in enumerate(new):
                        para.insert(at + k, node)
                    typeset = True
                i = j
    if typeset:  # sphinx.ext.mathjax loads MathJax only on pages that it saw math on
        app.env.get_domain("math").data["has_equations"][docname] = True


def _read_bib(app):
    app.fotools_bib_math = bib_math(Path(app.srcdir) / f for f in app.config.bibtex_bibfiles)


def setup(app):
    app.connect("builder-inited", _read_bib)
    app.connect("doctree-resolved", _typeset_citations)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
