"""Turn an executed MyST chapter notebook into a plain ``.ipynb`` that runs anywhere.

The book's chapters are MyST Markdown notebooks. Executed by the build, their
Markdown cells still hold MyST: glue roles that only Sphinx fills in,
cross-references, admonitions, gated exercise and solution directives. A reader who
downloads the notebook, or opens it in JupyterLab, VS Code or Colab, would see
that raw text. :func:`convert` is a pure function from one executed notebook (and
the facts Sphinx knows about the book, collected in a :class:`Links`) to a
notebook with

* every ``{glue:text}``, ``{glue:}``, ``{glue:any}`` and ``{glue:md}`` role
  replaced by the value the build computed (from the ``scrapbook`` outputs of the
  notebook itself or from ``glue=``, myst-nb's ``<page>.glue.json``), formatted
  as myst-nb formats it;
* ``{doc}``, ``{ref}``, ``{numref}``, ``{eq}``, ``{cite}`` and the Python roles
  turned into Markdown links to the site (absolute when ``Links.site_url`` is
  known, else relative to the page), with the numbers and titles of the built
  book; ``{math}`` into ``$...$``; labelled equations numbered with ``\\tag``;
* admonitions as blockquotes headed by their titles; each exercise under a plain
  "Exercise N.M" heading, its solution text folded in an HTML ``<details>`` block
  and its code cells collapsed (JupyterLab's ``source_hidden``/``outputs_hidden``);
* figure captions (``mystnb: figure:``) as a Markdown cell under the figure;
* all outputs kept, except the widget views: an explorer needs its kernel, so its
  output becomes a one-line note, and its static figure (the cell below it in
  every chapter) stays;
* a first code cell that installs fotools only when it is missing or of another
  version (see :func:`install_cell`). The code cells are copied as they are: the
  chapters glue with :func:`fotools.paper.book.glue`, which writes myst-nb's record
  without myst-nb, so the notebook runs where myst-nb is not installed (a code
  cell that imports myst_nb raises :class:`ConversionError`).

No raw MyST survives: an unknown role or directive raises
:class:`ConversionError`, and :data:`MYST_PATTERNS` is what the tests look for in
every generated notebook.

The student edition (``tools/student.py``) calls the same function with
``solutions=False`` and an ``answer_cells`` callback.
"""

from __future__ import annotations

import ast
import copy
import html
import posixpath
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import nbformat

DIST_NAME = "fotools-isodamped"
"""The distribution name on PyPI-style indexes; the import name is ``fotools``."""

#: What raw MyST looks like in Markdown: the tests assert none of these matches any
#: Markdown cell (or Markdown output) of a generated notebook.
MYST_PATTERNS = {
    "role": re.compile(r"(?<!`)\{[A-Za-z][\w:.+-]*\}`"),
    "directive": re.compile(r"^\s*(`{3,}|:{3,}|~{3,})\s*\{[\w:.+-]+\}", re.M),
    "target": re.compile(r"^\s*\([\w.:-]+\)=\s*$", re.M),
    "labelled equation": re.compile(r"\$\$\s*\([\w.:-]+\)\s*$", re.M),
    "directive option": re.compile(r"^:[\w-]+:(\s|$)", re.M),
    "substitution": re.compile(r"\{\{[^}]*\}\}"),
}


class ConversionError(ValueError):
    """A MyST construct the converter does not know (so it would stay raw)."""


@dataclass(frozen=True)
class Target:
    """Where a label points: its page, its HTML anchor, its title and its number."""

    docname: str
    anchor: str = ""
    title: str = ""
    number: str = ""       # "2.1" for a numbered figure, exercise, section or equation
    kind: str = ""         # "figure", "exercise", "section", "equation", ...


@dataclass(frozen=True)
class Links:
    """What Sphinx knows about the book, as plain data (see fotools_downloads.py).

    ``site_url`` is the site's address (``https://host/path/``): links then go to its
    pages. ``None`` (the site's address unknown at build time) links each chapter's
    notebook, ``carlson.ipynb`` relative to ``docname``'s, which sits beside it on the site,
    in the student kit and in a download folder; a page that has no notebook (the API
    reference, the bibliography) is then named, not linked. ``numfig_format`` maps a kind
    to its numbered text ("Fig. %s"). ``references`` holds each citation key's entry in
    Markdown, for the reference list a notebook ends with.
    """

    docname: str
    site_url: str | None = None
    docs: Mapping[str, str] = field(default_factory=dict)          # docname -> title
    labels: Mapping[str, Target] = field(default_factory=dict)     # ref / numref labels
    equations: Mapping[str, Target] = field(default_factory=dict)  # eq labels
    citations: Mapping[str, Target] = field(default_factory=dict)  # key -> its entry
    objects: Mapping[str, Target] = field(default_factory=dict)    # python full name
    notebooks: frozenset = frozenset()                             # docnames with a notebook
    references: Mapping[str, str] = field(default_factory=dict)    # key -> entry (Markdown)
    numfig_format: Mapping[str, str] = field(default_factory=lambda: {
        "figure": "Fig. %s", "table": "Table %s", "code-block": "Listing %s",
        "section": "Section %s", "exercise": "Exercise %s", "equation": "(%s)"})

    def url(self, docname: str, anchor: str = "") -> str | None:
        """The address of a page (and anchor): absolute on the site, else the page's
        notebook relative to this one, else ``None`` (no link)."""
        if self.site_url:
            base = self.site_url.rstrip("/") + "/" + docname + ".html"
        elif docname == self.docname and anchor:
            return f"#{anchor}"
        elif docname in self.notebooks:
            here = posixpath.dirname(self.docname) or "."
            base = posixpath.relpath(docname + ".ipynb", here)
        else:
            return None
        return base + (f"#{anchor}" if anchor else "")

    def link(self, text: str, docname: str, anchor: str = "") -> str:
        """``[text](address)``, or ``text`` alone where :meth:`url` has no address."""
        url = self.url(docname, anchor)
        return f"[{text}]({url})" if url else text


@dataclass(frozen=True)
class Install:
    """The fotools build a notebook carries in its first cell (see :func:`install_cell`).

    ``wheel`` is the wheel file's bytes and ``wheel_name`` its file name; ``build`` is the
    content hash the wheel's ``fotools/_build.json`` holds (fotools_downloads.build_id);
    ``widget_modules`` are the import names of the ``widgets`` extra.
    """

    version: str
    build: str
    wheel_name: str
    wheel: bytes = field(repr=False)
    widget_modules: tuple[str, ...] = ("anywidget", "traitlets", "ipywidgets", "comm")


_INSTALL_CODE = '''\
#@title Set-up, run me first: the fotools this notebook was made with
# Makes sure that this build of fotools is installed (the "{dist}" package, version
# {version}, build {short}{with_widgets}), and installs it if not. The wheel
# travels inside this cell, so the notebook needs no site and no repository: only the
# package registry, for numpy, scipy and fotools' other dependencies.
def _set_up_fotools(wheel_base64):
    import base64, importlib.metadata, importlib.util, json, pathlib, subprocess, sys, tempfile

    want = {{"version": "{version}",
            "build": "{build}"}}
    # the explorers' packages (fotools' [widgets] extra), if this notebook has explorers
    needs = {needs!r}
    build = f"fotools {{want['version']}} (build {{want['build'][:12]}})"

    def dist(name):
        try:
            return importlib.metadata.distribution(name)
        except importlib.metadata.PackageNotFoundError:
            return None

    def pip(*args):
        subprocess.run([sys.executable, "-m", "pip", *args, "--quiet",
                        "--disable-pip-version-check"], check=True)

    ours, unrelated = dist("{dist}"), dist("fotools")
    spec = importlib.util.find_spec("fotools")
    try:
        have = json.loads(pathlib.Path(spec.origin).with_name("_build.json").read_text())
    except (AttributeError, TypeError, OSError, ValueError):
        have = {{}}  # no fotools, or one that is not a build of this book's
    missing = [m for m in needs if importlib.util.find_spec(m) is None]
    if ours is not None and '"editable": true' in (ours.read_text("direct_url.json") or ""):
        print("fotools is installed for development (pip install -e): using it as it is")
        return
    if have == want and not missing:
        print(f"{{build}} is installed: nothing to do")
        return
    if unrelated is not None:
        print(f"removing the unrelated package 'fotools' {{unrelated.version}}, which installs a "
              f"folder of the same name, and installing {{build}} from this notebook")
        pip("uninstall", "-y", "fotools")
    elif have == want:
        print(f"installing the explorers' packages ({{', '.join(missing)}}) for {{build}}")
    elif ours is not None:
        print(f"replacing fotools {{ours.version}} (build {{have.get('build', 'unknown')[:12]}}) "
              f"with {{build}}, the one this notebook was made with")
    else:
        print(f"installing {{build}} from this notebook")
    with tempfile.TemporaryDirectory() as tmp:
        wheel = pathlib.Path(tmp, "{wheel_name}")
        wheel.write_bytes(base64.b64decode(wheel_base64))
        pip("install", "--force-reinstall", "--no-deps", str(wheel))
        pip("install", str(wheel) + ("[widgets]" if needs else ""))  # its dependencies
    importlib.invalidate_caches()
    if "fotools" in sys.modules:
        print("restart the kernel (Kernel > Restart) so that the new fotools is imported")


_set_up_fotools("""
{payload}
""")'''


def install_cell(install: Install, *, widgets: bool = False) -> nbformat.NotebookNode:
    """The first code cell: install the fotools build this notebook was made with.

    The cell holds the wheel itself (base64), so it works wherever the notebook is: opened
    from disk, from any mirror or path prefix, in Colab, offline but for the package
    registry (the wheel's dependencies come from there). Nothing happens when the
    installed ``fotools`` is this build (version and content hash, from its
    ``_build.json``) and, with ``widgets``, the explorers' packages import. Otherwise it
    installs the wheel, after removing the unrelated registry package ``fotools`` (which
    installs a folder of the same name) if present, and prints one sentence saying what it
    did. A development install (``pip install -e``) is left alone. The cell's source is
    collapsed (JupyterLab's ``source_hidden``; Colab's form view).
    """
    import base64
    import textwrap

    code = _INSTALL_CODE.format(
        dist=DIST_NAME, version=install.version, build=install.build, short=install.build[:12],
        with_widgets=", with its explorers" if widgets else "",
        needs=list(install.widget_modules) if widgets else [],
        wheel_name=install.wheel_name,
        payload="\n".join(textwrap.wrap(base64.b64encode(install.wheel).decode(), 100)))
    return nbformat.v4.new_code_cell(code, metadata={
        "tags": ["fotools-install"], "jupyter": {"source_hidden": True}, "cellView": "form"})


# ---- glue -------------------------------------------------------------------------------

_RECORD_PREFIX = "application/papermill.record/"
_MYST_NB_IMPORT = re.compile(r"^\s*(from\s+myst_nb[\s.]|import\s+myst_nb\b)", re.M)


def glue_values(nb) -> dict[str, dict]:
    """``{key: mime bundle}`` of the glue records in an executed notebook's outputs."""
    found = {}
    for cell in nb.cells:
        for out in cell.get("outputs", []) if cell.cell_type == "code" else []:
            meta = out.get("metadata", {}).get("scrapbook")
            if meta and "name" in meta:
                prefix = meta.get("mime_prefix", _RECORD_PREFIX)
                found[meta["name"]] = {k.removeprefix(prefix): v
                                       for k, v in out.get("data", {}).items()}
    return found


def format_plain_text(text: str, fmt_spec: str) -> str:
    """Format a glued ``text/plain`` value as myst-nb's ``{glue:text}`` does."""
    try:
        value = ast.literal_eval(text)
    except (SyntaxError, ValueError):
        value = text
    if fmt_spec == "":
        return str(value)
    kind = fmt_spec[-1]
    if kind == "s":
        value = str(value)
    elif kind in "bcdoxX":
        value = int(value)
    elif kind in "eEfFgGn%":
        value = float(value)
    return format(value, fmt_spec)


# ---- the converter ----------------------------------------------------------------------

_ROLE = re.compile(r"(?<!`)\{(?P<name>[A-Za-z][\w:.+-]*)\}`(?P<body>[^`]+)`")
_DIRECTIVE = re.compile(r"^(?P<indent>\s*)(?P<fence>`{3,}|:{3,})\s*\{(?P<name>[\w:.+-]+)\}"
                        r"\s*(?P<args>.*?)\s*$")
_PLAIN_FENCE = re.compile(r"^(?P<indent>\s*)(?P<fence>`{3,}|~{3,})(?P<info>[^`{]*)$")
_TARGET = re.compile(r"^\s*\((?P<label>[\w.:-]+)\)=\s*$")
_EQ_LABEL = re.compile(r"^(?P<head>.*)\$\$\s*\((?P<label>[\w.:-]+)\)\s*$")
_OPTION = re.compile(r"^\s*:(?P<key>[\w-]+):\s*(?P<value>.*)$")
_EXPLICIT = re.compile(r"^(?P<text>.*?)\s*<(?P<target>[^<>]+)>$", re.S)

_ADMONITIONS = {"note", "tip", "hint", "important", "warning", "caution", "attention",
                "danger", "error", "seealso", "admonition"}
_PY_ROLES = {"func", "meth", "class", "mod", "attr", "data", "exc", "obj", "const"}
_HTML_ROLES = {"sub": "sub", "sup": "sup", "kbd": "kbd"}
FIGURE_CHECK_MIME = "application/vnd.fotools.figure-check+json"
_WIDGET_MIME = "application/vnd.jupyter.widget-view+json"


def convert(executed_nb, *, links: Links, install: Install | None = None,
            glue: Mapping[str, Mapping] | None = None, solutions: bool = True,
            fold_solutions: bool = True,
            answer_cells: Callable[[str | None], list] | None = None,
            keep_outputs: bool = True) -> nbformat.NotebookNode:
    """A plain notebook from one executed MyST chapter notebook (see the module docstring).

    Parameters
    ----------
    executed_nb : nbformat.NotebookNode
        The executed notebook (not modified).
    links : Links
        Titles, numbers and addresses of the built book, and the site's address.
    install : Install, optional
        Where the first cell installs fotools from; ``None`` adds no install cell.
    glue : mapping, optional
        Extra glue values (``{key: mime bundle}``), e.g. myst-nb's ``.glue.json``;
        the notebook's own scrapbook outputs are always read.
    solutions : bool
        Keep the solutions; ``False`` drops their text and code cells and
        puts ``answer_cells(label)`` in their place (the student edition).
    fold_solutions : bool
        Fold the kept solutions (``<details>``, collapsed code cells); ``False`` shows
        them under a "Solution to Exercise N.M" heading (the lecturer's notebooks).
    keep_outputs : bool
        Keep the executed outputs (``False``: a notebook with no outputs).
    """
    values = {**(dict(glue) if glue else {}), **glue_values(executed_nb)}
    conv = _Converter(links, values, solutions=solutions, answer_cells=answer_cells,
                      fold=fold_solutions)
    meta = {k: v for k, v in executed_nb.metadata.items()
            if k not in ("jupytext", "source_map", "widgets", "execution")}
    meta.setdefault("kernelspec", {"display_name": "Python 3", "language": "python",
                                   "name": "python3"})
    meta["fotools"] = {"converted_by": "tools/notebooks.py"}
    if links.site_url:
        meta["fotools"]["page"] = links.url(links.docname)
    out = nbformat.v4.new_notebook(metadata=meta)
    if install is not None:
        out.cells.append(install_cell(install, widgets=uses_widgets(executed_nb)))
    for cell in executed_nb.cells:
        if cell.cell_type == "markdown":
            out.cells += conv.markdown_cell(cell.source)
        elif cell.cell_type == "code":
            out.cells += conv.code_cell(cell, keep_outputs=keep_outputs)
        else:
            out.cells.append(copy.deepcopy(cell))
    out.cells += conv.finish()
    out.cells += conv.references()
    for i, cell in enumerate(out.cells):  # nbformat 4.5 wants unique ids
        cell["id"] = f"cell-{i}"
    return out


_WIDGETS_USE = re.compile(r"\b(?:fo|fotools)\.widgets\b|\bfrom\s+fotools(?:\.widgets\b|"
                          r"\s+import\s+(?:.*,\s*)?widgets\b)")


def uses_widgets(nb) -> bool:
    """Whether a notebook's code uses the explorers (``fo.widgets``, ``fotools.widgets``)."""
    return any(c.cell_type == "code" and _WIDGETS_USE.search(c.source) for c in nb.cells)


KITS = {"student": "fotools-student.zip", "lecturer": "fotools-lecturer.zip"}
"""The kits the site offers under ``_downloads/`` (``{kit}`student```; tools/student.py)."""

REFERENCES_ANCHOR = "references"
"""The anchor of the reference list each notebook ends with (citations link to it)."""


class _Converter:
    def __init__(self, links, glue, *, solutions, answer_cells, fold=True):
        self.links, self.glue = links, glue
        self.cited: list[str] = []  # citation keys, in the order the text first cites them
        self.solutions, self.answer_cells, self.fold = solutions, answer_cells, fold
        self.solution = None  # label of the open gated solution, or None
        self.solution_shown = False  # has the open solution a <details> cell yet?
        self.pending: list = []

    # -- cells ------------------------------------------------------------------------
    def markdown_cell(self, source: str) -> list:
        cells, text = [], []

        def flush():
            body = re.sub(r"\n{3,}", "\n\n", "\n".join(text)).strip("\n")
            text.clear()
            if body.strip():
                if self.solution is not None:
                    if not self.solutions:
                        return
                    body = self._solution_box(body)
                    self.solution_shown = True
                cells.append(nbformat.v4.new_markdown_cell(body))

        lines = source.splitlines()
        i = 0
        while i < len(lines):
            m = _DIRECTIVE.match(lines[i])
            if m and m.group("name") in ("solution-start", "solution-end", "solution"):
                opts, j = _options(lines, i + 1)
                j = _skip_fence(lines, j, m.group("fence"))
                name = m.group("name")
                if name == "solution-start":
                    flush()
                    self.solution = m.group("args") or None
                    self.solution_shown = False
                    i = j
                    continue
                if name == "solution-end":
                    flush()
                    cells += self._close_solution()
                    i = j
                    continue
                # a plain {solution}: its body is inside the fence
                body, j = _body(lines, i + 1, m.group("fence"))
                flush()
                self.solution = m.group("args") or None
                self.solution_shown = False
                text += self._blocks([ln for ln in body if not _OPTION.match(ln)])
                flush()
                cells += self._close_solution()
                i = j
                continue
            k = i
            while k < len(lines):
                m2 = _DIRECTIVE.match(lines[k])
                if m2 and m2.group("name") in ("solution-start", "solution-end", "solution"):
                    break
                k += 1
            text += self._blocks(lines[i:k])
            i = k
        flush()
        return cells

    def code_cell(self, cell, *, keep_outputs: bool) -> list:
        if _MYST_NB_IMPORT.search(cell.source):
            raise ConversionError(f"{self.links.docname}: a code cell imports myst_nb, which a "
                                  "downloaded notebook does not have; glue with "
                                  "fotools.paper.book.glue")
        new = nbformat.v4.new_code_cell(cell.source)
        tags = list(cell.metadata.get("tags", []))
        new.metadata = {k: copy.deepcopy(v) for k, v in cell.metadata.items()
                        if k not in ("execution",)}
        hidden = {"hide-input", "remove-input", "remove-cell"} & set(tags)
        jup = {}
        if hidden:
            jup["source_hidden"] = True
        if {"remove-output", "remove-cell"} & set(tags):
            jup["outputs_hidden"] = True
        head = []
        if self.solution is not None:
            if not self.solutions:
                return []
            if self.fold:
                jup.update(source_hidden=True, outputs_hidden=True)
            new.metadata["tags"] = [*tags, "solution"]
            if not self.solution_shown:  # a solution that is code only: say where it is
                head = [nbformat.v4.new_markdown_cell(self._solution_box(
                    "The solution is the folded code cell below: expand it to read it."
                    if self.fold else "The solution is the code cell below."))]
                self.solution_shown = True
        if jup:
            new.metadata["jupyter"] = jup
        if keep_outputs:
            new.execution_count = cell.get("execution_count")
            new.outputs = [o for o in (self._output(o) for o in cell.get("outputs", []))
                           if o is not None]
        cells = [*head, new]
        fig = (cell.metadata.get("mystnb") or {}).get("figure") or {}
        if fig.get("caption"):
            name = fig.get("name")
            target = self.links.labels.get(name) if name else None
            head = (self.links.numfig_format.get("figure", "Fig. %s") % target.number
                    if target is not None and target.number else "Figure")
            caption = " ".join(self._inline(fig["caption"]).split())
            body = (self._anchor(name) if name else "") + f"**{head}.** {caption}"
            cells.append(nbformat.v4.new_markdown_cell(
                self._solution_box(body) if self.solution is not None else body))
        return cells

    def finish(self) -> list:
        return self._close_solution() if self.solution is not None else []

    def references(self) -> list:
        """A last Markdown cell listing the entries the notebook cites (none: no cell)."""
        if not self.cited:
            return []
        refs = self.links.references
        entries = [f'* <a id="ref-{key}"></a>'
                   + (refs.get(key) or _md(self.links.citations[key].title))
                   for key in self.cited]
        return [nbformat.v4.new_markdown_cell(
            f'<a id="{REFERENCES_ANCHOR}"></a>\n\n## References\n\n' + "\n".join(entries))]

    def _close_solution(self) -> list:
        label, self.solution = self.solution, None
        if self.solutions or self.answer_cells is None:
            return []
        return list(self.answer_cells(label))

    def _solution_box(self, body: str) -> str:
        title = self._solution_title(self.solution)
        return _details(title, body) if self.fold else f"**{title}.**\n\n{body}"

    def _solution_title(self, label):
        target = self.links.labels.get(label) if label else None
        return f"Solution to Exercise {target.number}" if target and target.number \
            else "Solution"

    def _output(self, out):
        out = copy.deepcopy(out)
        if out.get("metadata", {}).get("scrapbook"):
            return None  # a glue record: its value is in the text now
        data = out.get("data")
        if data is None:
            return out
        if FIGURE_CHECK_MIME in data:  # the build's figure check (book/_ext/fotools_figures.py)
            del data[FIGURE_CHECK_MIME]  # is not for readers; the figure it rides on is
            if not data:
                return None
        if _WIDGET_MIME in data:
            plain = str(data.get("text/plain", ""))
            m = re.search(r"(\w+) object at", plain) or re.match(r"\s*([\w.]+)\(", plain)
            name = m.group(1).rsplit(".", 1)[-1] if m else "This widget"
            note = (f"{name}: a live explorer. Run this cell to open it; its static figure "
                    "is below.")
            return nbformat.v4.new_output(
                "display_data", data={"text/plain": note,
                                      "text/html": f"<p><em>{html.escape(note)}</em></p>"})
        if "text/markdown" in data:
            data["text/markdown"] = "\n".join(self._blocks(data["text/markdown"].splitlines()))
        return out

    # -- Markdown ---------------------------------------------------------------------
    def _blocks(self, lines: list[str]) -> list[str]:
        out, i = [], 0
        while i < len(lines):
            line = lines[i]
            m = _DIRECTIVE.match(line)
            if m:
                out_lines, i = self._directive(lines, i, m)
                out += out_lines
                continue
            f = _PLAIN_FENCE.match(line)
            if f and f.group("fence")[0] in "`~":
                fence = f.group("fence")
                j = i + 1
                while j < len(lines) and not (lines[j].strip().startswith(fence)
                                              and set(lines[j].strip()) == {fence[0]}):
                    j += 1
                out += lines[i:j + 1]
                i = j + 1
                continue
            m = _TARGET.match(line)
            if m:  # an anchor where the page has one, so that links to it land here
                out += [self._anchor(m.group("label")), ""]
                i += 1
                continue
            e = _EQ_LABEL.match(line)
            if e:
                opened = next((k for k in range(len(out) - 1, -1, -1)
                               if out[k].lstrip().startswith("$$")), len(out))
                out[opened:opened] = [self._eq_anchor(e.group("label")), ""]
                tag = self._eq_number(e.group("label"))
                head = self._inline(e.group("head")) if e.group("head").strip() else ""
                out.append(f"{head} \\tag{{{tag}}} $$" if head.strip()
                           else f"\\tag{{{tag}}}\n$$")
                i += 1
                continue
            out.append(self._inline(line))
            i += 1
        return out

    def _directive(self, lines, i, m):
        name, args, fence = m.group("name"), m.group("args"), m.group("fence")
        opts, j = _options(lines, i + 1)
        if name in ("exercise-start", "exercise-end"):
            j = _skip_fence(lines, j, fence)
            if name == "exercise-end":
                return [], j
            return self._exercise_heading(opts.get("label"), args), j
        body, j = _body(lines, j, fence)
        if name == "exercise":
            return [*self._exercise_heading(opts.get("label"), args), "",
                    *self._blocks(body)], j
        if name in _ADMONITIONS:
            title = self._inline(args) if name == "admonition" and args else \
                ("See also" if name == "seealso" else name.capitalize())
            inner = self._blocks(body)
            quoted = [f"> **{title}**", ">"] + [f"> {ln}".rstrip() for ln in inner]
            return ["", *quoted, ""], j
        if name == "math":
            label = opts.get("label")
            tag = f" \\tag{{{self._eq_number(label)}}}" if label else ""
            anchor = [self._eq_anchor(label), ""] if label else []
            return [*anchor, "$$", *body, *([tag.strip()] if tag else []), "$$"], j
        if name in ("code-block", "code", "sourcecode"):
            return [f"```{args}", *body, "```"], j
        if name == "list-table":
            return self._list_table(body, opts), j
        if name == "dropdown":
            return ["", _details(self._inline(args) or "Details",
                                 "\n".join(self._blocks(body))), ""], j
        raise ConversionError(f"{self.links.docname}: the MyST directive {{{name}}} has no "
                              "plain-notebook form (tools/notebooks.py)")

    def _exercise_heading(self, label, title):
        target = self.links.labels.get(label) if label else None
        number = f" {target.number}" if target and target.number else ""
        extra = f": {self._inline(title)}" if title else ""
        return ["", *([self._anchor(label)] if label else []),
                f"#### Exercise{number}{extra}", ""]

    def _eq_anchor(self, label: str) -> str:
        target = self.links.equations.get(label)
        return f'<a id="{html.escape(target.anchor if target else "equation-" + label)}"></a>'

    def _anchor(self, label: str) -> str:
        target = self.links.labels.get(label)
        return f'<a id="{html.escape(target.anchor if target and target.anchor else label)}"></a>'

    def _list_table(self, body, opts):
        rows: list[list[list[str]]] = []
        for line in body:
            if line.startswith("* - "):
                rows.append([[line[4:]]])
            elif line.startswith("  - ") and rows:
                rows[-1].append([line[4:]])
            elif line.strip() and rows:
                rows[-1][-1].append(line.strip())
        if not rows:
            return []

        def cell(parts):
            items = []
            for p in parts:
                p = self._inline(p)
                items.append(("• " + p[2:]) if p.startswith("* ") else p)
            return "<br>".join(x for x in items if x).replace("|", "\\|")

        header = int(opts.get("header-rows", "0") or 0)
        table = [[cell(c) for c in r] for r in rows]
        width = max(len(r) for r in table)
        table = [r + [""] * (width - len(r)) for r in table]
        head = table[0] if header else [""] * width
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * width]
        lines += ["| " + " | ".join(r) + " |" for r in table[1 if header else 0:]]
        return ["", *lines, ""]

    def _inline(self, text: str) -> str:
        return _ROLE.sub(lambda m: self._role(m.group("name"), m.group("body")), text)

    def _role(self, name: str, body: str) -> str:
        links = self.links
        if name in ("glue:text", "glue", "glue:", "glue:any", "glue:md"):
            return self._glue(name, body)
        if name == "math":
            return f"${body}$"
        text, target = _explicit(body)
        if name == "doc":
            doc = _resolve_doc(links.docname, target)
            if doc not in links.docs:
                raise ConversionError(f"{links.docname}: {{doc}} to an unknown page {target!r}")
            return links.link(_md(text or links.docs[doc]), doc)
        if name in ("ref", "numref"):
            t = links.labels.get(target)
            if t is None:
                raise ConversionError(f"{links.docname}: {{{name}}} to an unknown label "
                                      f"{target!r}")
            if name == "ref":
                label = text or t.title or target
            else:
                fmt = text or links.numfig_format.get(t.kind, "%s")
                label = fmt.replace("%s", t.number).replace("{number}", t.number) \
                    .replace("{name}", t.title)
            return links.link(_md(label), t.docname, t.anchor)
        if name == "eq":
            t = links.equations.get(target)
            if t is None:
                raise ConversionError(f"{links.docname}: {{eq}} to an unknown equation "
                                      f"{target!r}")
            return links.link(f"({t.number})", t.docname, t.anchor)
        if name.startswith("cite"):
            keys = [k.strip() for k in body.split(",") if k.strip()]
            unknown = [k for k in keys if k not in links.citations]
            if unknown:
                raise ConversionError(f"{links.docname}: {{cite}} of unknown keys {unknown}")
            self.cited += [k for k in keys if k not in self.cited]
            refs = "; ".join(f"[{_md(links.citations[k].title)}](#ref-{k})" for k in keys)
            return f"({refs})"
        short = name.split(":", 1)[-1] if name.startswith("py:") else name
        if short in _PY_ROLES:
            shown = target.lstrip("~.")
            if target.startswith("~"):
                shown = shown.rsplit(".", 1)[-1]
            if short in ("func", "meth"):
                shown += "()"
            shown = text or shown
            t = _find_object(links.objects, target.lstrip("~."))
            return links.link(f"`{shown}`", t.docname, t.anchor) if t else f"`{shown}`"
        if name == "kit":
            if body not in KITS:
                raise ConversionError(f"{links.docname}: {{kit}} of an unknown kit {body!r}")
            if links.site_url:
                return f"[{KITS[body]}]({links.site_url.rstrip('/')}/_downloads/{KITS[body]})"
            return f"`{KITS[body]}` (on the book's site)"
        if name in _HTML_ROLES:
            tag = _HTML_ROLES[name]
            return f"<{tag}>{html.escape(body)}</{tag}>"
        if name in ("abbr", "term", "dfn", "file", "samp", "command", "program"):
            return f"*{text or target}*" if name in ("term", "dfn") else f"`{text or target}`"
        raise ConversionError(f"{links.docname}: the MyST role {{{name}}} has no "
                              "plain-notebook form (tools/notebooks.py)")

    def _glue(self, name, body):
        key, fmt = body, ""
        if ":" in body:
            key, fmt = body.rsplit(":", 1)
        if "::" in key:
            raise ConversionError(f"{self.links.docname}: glue from another page ({body!r}) "
                                  "is not supported")
        if key not in self.glue:
            raise ConversionError(f"{self.links.docname}: no glue value {key!r} in the "
                                  "executed notebook")
        data = self.glue[key]
        if name == "glue:md":
            return " ".join(self._blocks(str(data.get("text/markdown", "")).splitlines()))
        if name == "glue:text" or fmt:
            if "text/plain" not in data:
                raise ConversionError(f"{self.links.docname}: glue {key!r} has no text/plain")
            return format_plain_text(data["text/plain"], fmt)
        if "text/markdown" in data:
            return " ".join(self._blocks(str(data["text/markdown"]).splitlines()))
        if "image/png" in data:
            return f"![{key}](data:image/png;base64,{data['image/png'].strip()})"
        if "text/latex" in data:
            return str(data["text/latex"])
        return format_plain_text(data.get("text/plain", ""), "")

    def _eq_number(self, label):
        t = self.links.equations.get(label)
        if t is None:
            raise ConversionError(f"{self.links.docname}: unknown equation label {label!r}")
        return t.number


def _details(summary: str, body: str) -> str:
    return f"<details>\n<summary>{summary}</summary>\n\n{body}\n\n</details>"


def _md(text: str) -> str:
    return text.replace("[", "\\[").replace("]", "\\]")


def _explicit(body: str) -> tuple[str, str]:
    m = _EXPLICIT.match(body)
    return (m.group("text").strip(), m.group("target").strip()) if m else ("", body.strip())


def _resolve_doc(current: str, target: str) -> str:
    target = target.removesuffix(".md").removesuffix(".ipynb")
    if target.startswith("/"):
        return target.lstrip("/")
    return posixpath.normpath(posixpath.join(posixpath.dirname(current), target))


def _find_object(objects, name):
    if name in objects:
        return objects[name]
    tail = "." + name.rsplit(".", 1)[-1]
    head = name.split(".", 1)[0]
    hits = [k for k in objects if k.endswith(tail) and k.startswith(head + ".")]
    return objects[hits[0]] if len(hits) == 1 else None


def _options(lines, j):
    """Directive options (``:key: value`` lines or a ``---`` YAML block) from ``j``."""
    opts = {}
    if j < len(lines) and lines[j].strip() == "---":
        k = j + 1
        while k < len(lines) and lines[k].strip() != "---":
            key, _, value = lines[k].partition(":")
            opts[key.strip()] = value.strip()
            k += 1
        return opts, k + 1
    while j < len(lines):
        m = _OPTION.match(lines[j])
        if not m:
            break
        opts[m.group("key")] = m.group("value")
        j += 1
    return opts, j


def _is_close(line: str, fence: str) -> bool:
    s = line.strip()
    return bool(s) and set(s) == {fence[0]} and len(s) >= len(fence)


def _skip_fence(lines, j, fence):
    return j + 1 if j < len(lines) and _is_close(lines[j], fence) else j


def _body(lines, j, fence):
    body = []
    while j < len(lines) and not _is_close(lines[j], fence):
        body.append(lines[j])
        j += 1
    return body, j + 1


def raw_myst(text: str) -> list[str]:
    """The raw MyST constructs left in ``text`` (``MYST_PATTERNS`` matches), for tests."""
    found = []
    for kind, pattern in MYST_PATTERNS.items():
        found += [f"{kind}: {m.group(0).strip()!r}" for m in pattern.finditer(text)]
    return found


def markdown_texts(nb) -> list[str]:
    """Every Markdown text of a notebook: its Markdown cells and its text/markdown outputs."""
    texts = [c.source for c in nb.cells if c.cell_type == "markdown"]
    for c in nb.cells:
        for o in c.get("outputs", []) if c.cell_type == "code" else []:
            md = o.get("data", {}).get("text/markdown")
            if md:
                texts.append(md if isinstance(md, str) else "".join(md))
    return texts


# ---- the whole site: every chapter, from the facts the build saved ----------------------

BOOK_JSON = "book.json"  # under <build>/notebooks/: what links_data() collected
NOTEBOOK_BRANCH = "notebooks"
"""The branch the Pages workflow publishes the generated notebooks to (Colab opens them)."""


def colab_url(repository_url: str, docname: str, *, branch: str = NOTEBOOK_BRANCH) -> str | None:
    """The Colab address of a generated notebook on the published branch (GitHub only).

    >>> colab_url("https://github.com/owner/fotools", "book/carlson")
    'https://colab.research.google.com/github/owner/fotools/blob/notebooks/book/carlson.ipynb'
    >>> colab_url("https://gitlab.com/owner/fotools", "book/carlson") is None
    True
    """
    m = re.fullmatch(r"https://github\.com/([\w.-]+)/([\w.-]+?)(?:\.git)?/?", repository_url or "")
    if m is None:
        return None
    return (f"https://colab.research.google.com/github/{m.group(1)}/{m.group(2)}/blob/"
            f"{branch}/{docname}.ipynb")


def binder_url(repository_url: str, docname: str, *, binderhub: str = "https://mybinder.org",
               branch: str = NOTEBOOK_BRANCH) -> str | None:
    """The Binder address that opens a generated notebook from the published branch, in
    JupyterLab (GitHub only). The branch carries ``binder/`` and the wheel
    (:func:`publish_tree`), so Binder installs only what the notebooks run on.

    >>> binder_url("https://github.com/owner/fotools", "book/carlson")
    'https://mybinder.org/v2/gh/owner/fotools/notebooks?urlpath=lab/tree/book/carlson.ipynb'
    """
    m = re.fullmatch(r"https://github\.com/([\w.-]+)/([\w.-]+?)(?:\.git)?/?", repository_url or "")
    if m is None:
        return None
    return (f"{binderhub.rstrip('/')}/v2/gh/{m.group(1)}/{m.group(2)}/{branch}"
            f"?urlpath=lab/tree/{docname}.ipynb")


#: what the published branch holds beside the notebooks: Binder's environment
BINDER_FILES = ("binder/requirements.txt", "binder/postBuild", "binder/runtime.txt")


def branch_layout(book: Mapping) -> dict[str, str]:
    """``{path on the notebooks branch: path under <html>}``: one generated notebook per
    chapter, at ``<docname>.ipynb`` (where :func:`colab_url` points)."""
    return {f"{doc}.ipynb": f"{doc}.ipynb" for doc in book["executed"]}


def publish_tree(build_dir, dest) -> list:
    """Copy the generated notebooks into ``dest`` in :func:`branch_layout`, with Binder's
    environment (:data:`BINDER_FILES`), the wheel and a README: the tree the Pages
    workflow pushes to the ``notebooks`` branch, where Colab and Binder open them."""
    import json
    import shutil
    from pathlib import Path

    build_dir, dest = Path(build_dir), Path(dest)
    book = json.loads((build_dir / "notebooks" / BOOK_JSON).read_text())
    html_dir = build_dir / book.get("html", "html")
    written = []
    for rel, src in branch_layout(book).items():
        (dest / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(html_dir / src, dest / rel)
        written.append(dest / rel)
    root = Path(__file__).resolve().parents[1]
    for rel in BINDER_FILES:
        (dest / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(root / rel, dest / rel)  # copy2 keeps postBuild executable
        written.append(dest / rel)
    shutil.copy(html_dir / "_downloads" / book["wheel"], dest / book["wheel"])
    written.append(dest / book["wheel"])
    (dest / "README.md").write_text(
        "# Generated chapter notebooks\n\nWritten by the Pages workflow from the executed "
        "book (`tools/notebooks.py`); do not edit. The sources are the `.md` files of the "
        "main branch. Binder installs `binder/requirements.txt` and runs `binder/postBuild`, "
        "which installs the wheel beside this README.\n")
    return written


def links_for(book: Mapping, docname: str, site_url: str | None) -> Links:
    """The :class:`Links` of one page from the JSON-able ``book`` (see fotools_downloads)."""
    def targets(d):
        return {k: Target(*v) for k, v in d.items()}

    return Links(docname=docname, site_url=site_url or None, docs=book["docs"],
                 labels=targets(book["labels"]), equations=targets(book["equations"]),
                 citations=targets(book["citations"]), objects=targets(book["objects"]),
                 numfig_format={**Links(docname).numfig_format, **book.get("numfig_format", {})},
                 notebooks=frozenset(book.get("executed", ())),
                 references=book.get("references", {}))


def install_for(book: Mapping, build_dir) -> Install:
    """The fotools build the notebooks of this book carry: the site's wheel, read from
    ``<build>/<html>/_downloads/``."""
    from pathlib import Path

    wheel = Path(build_dir) / book.get("html", "html") / "_downloads" / book["wheel"]
    return Install(version=book["version"], build=book["build"], wheel_name=wheel.name,
                   wheel=wheel.read_bytes(),
                   widget_modules=tuple(book.get("widget_modules", Install.widget_modules)))


def read_executed(book: Mapping, build_dir, docname: str):
    """``(executed notebook, glue values)`` of one chapter of the build: the notebook
    ``book["executed"]`` names, and its ``.glue.json`` (myst-nb's) when present."""
    import json
    from pathlib import Path

    path = Path(build_dir) / book["executed"][docname]
    glue_path = path.with_suffix(".glue.json")
    glue = json.loads(glue_path.read_text()) if glue_path.exists() else {}
    return nbformat.read(path, as_version=4), {k: v.get("data", v) for k, v in glue.items()}


def write_site_notebooks(book: Mapping, *, build_dir, site_url: str | None,
                         html_dir=None) -> list:
    """Convert every chapter notebook of ``book`` and write it next to its page.

    ``book["executed"]`` maps each chapter to its executed notebook, relative to
    ``build_dir`` (fotools_downloads.executed_notebook decides where that is); its
    ``.glue.json`` is read when present. ``html_dir`` defaults to the build's own.
    Each notebook goes to ``<html>/<docname>.ipynb`` (next to the page) and to
    ``<html>/_sources/<docname>.ipynb`` (the page's download button).
    """
    from pathlib import Path

    html_dir = Path(html_dir or Path(build_dir) / book.get("html", "html"))
    install = install_for(book, build_dir)
    written = []
    for docname in book["executed"]:
        nb, glue = read_executed(book, build_dir, docname)
        out = convert(nb, links=links_for(book, docname, site_url),
                      install=install, glue=glue)
        for target in (html_dir / f"{docname}.ipynb", html_dir / "_sources" / f"{docname}.ipynb"):
            target.parent.mkdir(parents=True, exist_ok=True)
            nbformat.write(out, target)
        written.append(html_dir / f"{docname}.ipynb")
    return written


def main(argv=None) -> int:
    """Re-convert a built site's notebooks for another site address, or --publish them."""
    import argparse
    import json
    from pathlib import Path

    parser = argparse.ArgumentParser(description=main.__doc__)
    parser.add_argument("--build", type=Path, default=Path("_build"),
                        help="the build folder holding html/, jupyter_execute/, notebooks/")
    parser.add_argument("--site-url", default=None, help="the address the site is served at")
    parser.add_argument("--publish", type=Path, default=None, metavar="DIR",
                        help="instead, copy the notebooks into DIR as the notebooks branch")
    args = parser.parse_args(argv)
    if args.publish is not None:
        written = publish_tree(args.build, args.publish)
        print(f"copied {len(written)} notebooks into {args.publish}")
        return 0
    book = json.loads((args.build / "notebooks" / BOOK_JSON).read_text())
    written = write_site_notebooks(book, build_dir=args.build, site_url=args.site_url)
    print(f"wrote {len(written)} notebooks for {args.site_url or 'relative links'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
