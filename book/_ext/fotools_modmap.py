"""The ``{module-map}`` directive: the package's module map, drawn from its imports.

A local Sphinx extension (``_config.yml``, ``sphinx: local_extensions``), used on
the API page. It calls ``tools/module_map.py``, which parses ``src/fotools`` with
:mod:`ast`, and emits two things that say the same: an inline SVG (a row of
modules per layer, an arrow from each module to each module it imports), and a
table of every module with its layer, what it imports, and any private name it
takes from another module. Nothing in the map is typed by hand, so it cannot
drift from the code; an import cycle fails the build.

The API reference has one page per module, ``book/api/<module>.md``, generated
from the package by :func:`api_pages` (run ``python book/_ext/fotools_modmap.py``
to write them, ``--check`` to compare): a module has a page when it defines a
name of ``fotools.__all__`` (a function or class by its ``__module__``, a constant
by the module that assigns it; a private module inside a subpackage counts as that
subpackage), when ``fotools.__all__`` exports the module itself, or when
:data:`EXTRA_MODULES` names it. The ``{api-modules}`` directive lists the pages that
``_toc.yml`` gives as sections of the API page, in that order, one line each (the
module docstring's first sentence), and the build warns (so ``-W`` fails it) when
a page is stale, missing from ``_toc.yml``, or listed there without a module.
"""

from __future__ import annotations

import ast
import importlib
import importlib.util
import inspect
import re
import sys
import types
from dataclasses import dataclass
from pathlib import Path

from docutils import nodes
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

ROOT = Path(__file__).resolve().parents[2]
_TOOLS = ROOT / "tools" / "module_map.py"
API_DIR = "book/api"
"""Folder of the per-module API pages (docnames ``book/api/<page>``)."""

EXTRA_MODULES = ("fotools.paper.book",)
"""Modules documented although ``fotools.__all__`` exports nothing of theirs (the
chapters' glue helper is imported as ``fotools.paper.book.glue``)."""

MEMBERS = {"fotools.widgets": ("CarlsonExplorer", "ShaperExplorer", "LoopExplorer",
                               "GainExplorer", "Stage")}
"""Modules whose page documents only these members, not their whole ``__all__``."""

GENERATED = ("% Generated from the package by book/_ext/fotools_modmap.py "
             "(python book/_ext/fotools_modmap.py); edit the module, not this page.")
"""The first line of every generated page."""

_logger = logging.getLogger(__name__)


def _tool():
    spec = importlib.util.spec_from_file_location("fotools_module_map", _TOOLS)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look their module up by name
    spec.loader.exec_module(mod)
    return mod


def _table(rows: list[list[str]], header: list[str]) -> nodes.table:
    table = nodes.table(classes=["fotools-module-table"])
    group = nodes.tgroup(cols=len(header))
    table += group
    group += [nodes.colspec(colwidth=1) for _ in header]

    def row(cells, head=False):
        r = nodes.row()
        for text in cells:
            entry = nodes.entry()
            para = nodes.paragraph()
            para += nodes.literal(text=text) if (text and not head and text[0].isalpha()
                                                 or text.startswith("_")) else nodes.Text(text)
            entry += para
            r += entry
        return r

    thead = nodes.thead()
    thead += row(header, head=True)
    tbody = nodes.tbody()
    tbody += [row(r) for r in rows]
    group += [thead, tbody]
    return table


class ModuleMapDirective(SphinxDirective):
    """``{module-map}``: the SVG map and its table."""

    has_content = False

    def run(self):
        tool = _tool()
        self.env.note_dependency(str(_TOOLS))
        for path in sorted(tool.PACKAGE.rglob("*.py")):
            self.env.note_dependency(str(path))
        mm = tool.module_map()
        # on a phone the map scrolls sideways in its box, which keyboard users must reach
        figure = nodes.raw("", '<div class="fotools-module-map-wrap" tabindex="0" role="region" '
                           f'aria-label="Module map">{tool.svg(mm)}</div>', format="html")
        private = {}
        for a, b, name in mm.private_crossings:
            private.setdefault(a, []).append(f"{b}.{name}")
        order = sorted(mm.modules, key=lambda m: (-mm.layers[m], m))
        def imports(m):
            names = mm.imports(m) + (["fotools (the public API, at call time)"]
                                     if m in mm.uses_public_api else [])
            return ", ".join(names) or "(none)"

        rows = [[m, str(mm.layers[m]), imports(m),
                 ", ".join(private.get(m, [])) or "-"] for m in order]
        table = _table(rows, ["module", "layer", "imports from", "private names it takes"])
        return [figure, table]


@dataclass(frozen=True)
class ApiPage:
    """One page of the API reference: the module it documents and where it lives."""

    module: str
    """The module, ``fotools.loops``."""
    members: tuple[str, ...] | None = None
    """What the page documents: ``None`` for the module's whole ``__all__``."""

    @property
    def docname(self) -> str:
        """``book/api/loops``; a leading underscore is dropped (``fotools._carlson`` ->
        ``book/api/carlson``), a subpackage's module joins with ``_`` (``paper_cases``)."""
        return f"{API_DIR}/" + "_".join(p.lstrip("_") for p in self.module.split(".")[1:])

    @property
    def path(self) -> Path:
        return ROOT / f"{self.docname}.md"

    @property
    def title(self) -> str:
        """The module's name inside its package (``approximations``, ``_carlson``, and
        ``robustness`` for ``fotools.paper.robustness``, whose page says the full name):
        the page's title, short enough for a phone (``fotools.approximations`` and
        ``paper.robustness`` are wider than a 390 px screen at the title's size)."""
        return self.module.rsplit(".", 1)[1] if self.module.count(".") > 1 else \
            self.module.split(".", 1)[1]

    def text(self) -> str:
        """The page's MyST source."""
        members = ":members:" + (f" {', '.join(self.members)}" if self.members else "")
        return (f"{GENERATED}\n# {self.title}\n\n```{{eval-rst}}\n"
                f".. automodule:: {self.module}\n   {members}\n```\n")

    def summary(self) -> str:
        """The first sentence of the module's docstring, in MyST (roles as ``{role}``; a
        name the module's docstring gives bare, ``:class:`Loop```, qualified with it)."""
        doc = inspect.getdoc(importlib.import_module(self.module)) or ""
        para = " ".join(doc.split("\n\n", 1)[0].split())
        sentence = re.split(r"(?<=[.!?])\s+(?=[A-Z(])", para, maxsplit=1)[0]

        def role(m):
            name, target = m.group(1), m.group(2)
            if name in _PY_ROLES and re.fullmatch(r"\w+", target):
                target = f"~{self.module}.{target}"
            return f"{{{name}}}`{target}`"

        return re.sub(r":(\w+(?::\w+)?):`([^`]+)`", role, sentence).replace("|", "\\|")


_PY_ROLES = {"func", "class", "meth", "obj", "data", "attr", "exc", "mod"}


def _assigned_in(name: str, package: types.ModuleType) -> str:
    """The module of ``package`` whose top level assigns ``name`` (a constant)."""
    root = Path(package.__file__).parent
    found = []
    for path in sorted(root.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        targets = [t for stmt in tree.body if isinstance(stmt, (ast.Assign, ast.AnnAssign))
                   for t in (stmt.targets if isinstance(stmt, ast.Assign) else [stmt.target])]
        if any(isinstance(t, ast.Name) and t.id == name for t in targets):
            parts = path.relative_to(root).with_suffix("").parts
            parts = parts[:-1] if parts[-1] == "__init__" else parts
            found.append(".".join((package.__name__, *parts)))
    if len(found) != 1:
        raise ValueError(f"{package.__name__}.{name}: assigned in {found or 'no module'}, "
                         "so its API page cannot be told")
    return found[0]


def home_module(name: str, obj, package: types.ModuleType) -> str:
    """The module whose page documents ``package.name``: where it is defined.

    A module is its own home; a function or class is documented in its
    ``__module__``, a constant in the module that assigns it. A private module inside
    a subpackage (``fotools.paper.exercises._core``) is documented as that subpackage; a
    private module directly under the package (``fotools._carlson``, private only so
    that its name does not clash with its function) as itself.
    """
    if isinstance(obj, types.ModuleType):
        return obj.__name__
    if inspect.isclass(obj) or inspect.isroutine(obj):
        module = obj.__module__
    else:
        module = _assigned_in(name, package)
    parts = module.split(".")
    while len(parts) > 2 and parts[-1].startswith("_"):
        parts.pop()
    return ".".join(parts)


def public_names(package: types.ModuleType) -> list[tuple[str, object]]:
    """Every public name of the package with its object: the core (``__all__``) and the
    names that left it for their home module (``fotools._retired.public_names``)."""
    retired = importlib.import_module(f"{package.__name__}._retired")
    return list(retired.public_names().items())


def api_pages(package: types.ModuleType | None = None) -> list[ApiPage]:
    """The API pages the package calls for, sorted by module (see the module docstring).

    Raises ``ValueError`` when a module that must document a name does not list it in
    its ``__all__`` (``automodule :members:`` documents exactly that list), or when two
    modules would get the same page.
    """
    package = package or importlib.import_module("fotools")
    modules = set(EXTRA_MODULES)
    for name, obj in public_names(package):
        home = home_module(name, obj, package)
        modules.add(home)
        mod = importlib.import_module(home)
        if not isinstance(obj, types.ModuleType) and name not in getattr(mod, "__all__", ()):
            raise ValueError(f"{package.__name__}.{name} is defined in {home}, whose __all__ "
                             "does not list it: its API page would leave it out")
    pages = [ApiPage(m, MEMBERS.get(m)) for m in sorted(modules)]
    docnames = [p.docname for p in pages]
    clash = sorted({d for d in docnames if docnames.count(d) > 1})
    if clash:
        raise ValueError(f"two modules would share the API page {clash}")
    return pages


def toc_sections(docname: str = "book/api", toc: Path = ROOT / "_toc.yml") -> list[str]:
    """The docnames ``_toc.yml`` lists as sections of ``docname``, in order."""
    import yaml

    def walk(entries):
        for entry in entries or ():
            if entry.get("file") == docname:
                return [s["file"] for s in entry.get("sections", ())]
            for key in ("parts", "chapters", "sections"):
                found = walk(entry.get(key))
                if found is not None:
                    return found
        return None

    data = yaml.safe_load(toc.read_text(encoding="utf-8"))
    return walk([data]) or []


def problems(root: Path = ROOT) -> list[str]:
    """What is out of date between the package, the pages and ``_toc.yml`` (empty if
    nothing is)."""
    pages = api_pages()
    found = []
    for page in pages:
        path = root / f"{page.docname}.md"
        if not path.exists():
            found.append(f"{page.docname}.md is missing (the page of {page.module})")
        elif path.read_text(encoding="utf-8") != page.text():
            found.append(f"{page.docname}.md is not the page of {page.module} as generated")
    wanted = {p.docname for p in pages}
    for path in sorted((root / API_DIR).glob("*.md")):
        doc = path.relative_to(root).with_suffix("").as_posix()
        if doc not in wanted and path.read_text(encoding="utf-8").startswith(GENERATED):
            found.append(f"{doc}.md documents no module of the package any more")
    listed = toc_sections(toc=root / "_toc.yml")
    found += [f"_toc.yml does not list {d} under book/api" for d in sorted(wanted - set(listed))]
    found += [f"_toc.yml lists {d} under book/api, which is no module's page"
              for d in listed if d not in wanted]
    return found


def write_pages(root: Path = ROOT) -> list[str]:
    """Write every page that is missing or stale, delete the generated pages of modules
    that are gone; return what changed. ``_toc.yml`` is left to the reader's order."""
    pages = api_pages()
    changed = []
    for page in pages:
        path = root / f"{page.docname}.md"
        if not path.exists() or path.read_text(encoding="utf-8") != page.text():
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(page.text(), encoding="utf-8")
            changed.append(f"wrote {page.docname}.md")
    wanted = {p.docname for p in pages}
    for path in sorted((root / API_DIR).glob("*.md")):
        doc = path.relative_to(root).with_suffix("").as_posix()
        if doc not in wanted and path.read_text(encoding="utf-8").startswith(GENERATED):
            path.unlink()
            changed.append(f"deleted {doc}.md")
    return changed


class ApiModulesDirective(SphinxDirective):
    """``{api-modules}``: one line per API page of ``_toc.yml``, linked to it."""

    has_content = False

    def run(self):
        self.env.note_dependency(str(ROOT / "_toc.yml"))
        by_doc = {p.docname: p for p in api_pages()}
        rows = ["| module | what it holds |", "| --- | --- |"]
        for doc in toc_sections(self.env.docname, Path(self.env.srcdir) / "_toc.yml"):
            page = by_doc.get(doc)
            if page is None:
                continue  # reported once by _check_pages
            self.env.note_dependency(inspect.getsourcefile(importlib.import_module(page.module)))
            rows.append(f"| {{doc}}`{page.module} </{doc}>` | {page.summary()} |")
        return self.parse_text_to_nodes("\n".join(rows) + "\n")


def _check_pages(app):
    try:
        found = problems(Path(app.srcdir))
    except (ImportError, ValueError) as err:
        found = [str(err)]
    for line in found:
        _logger.warning(f"fotools_modmap: {line}; run `python book/_ext/fotools_modmap.py`"
                        " and list the pages in _toc.yml")


def setup(app):
    app.add_directive("module-map", ModuleMapDirective)
    app.add_directive("api-modules", ApiModulesDirective)
    app.connect("builder-inited", _check_pages)
    return {"parallel_read_safe": True, "parallel_write_safe": True}


def main(argv=None) -> int:
    import argparse

    parser = argparse.ArgumentParser(description="Write the API reference's pages.")
    parser.add_argument("--check", action="store_true",
                        help="only report what is out of date (exit 1 if anything is)")
    args = parser.parse_args(argv)
    if args.check:
        found = problems()
        print("\n".join(found) or "the API pages are up to date")
        return 1 if found else 0
    for line in write_pages() or ["the API pages are up to date"]:
        print(line)
    for line in problems():
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
