"""The ``{module-map}`` directive: the package's module map, drawn from its imports.

A local Sphinx extension (``_config.yml``, ``sphinx: local_extensions``), used on
the API page. It calls ``tools/module_map.py``, which parses ``src/fotools`` with
:mod:`ast`, and emits two things that say the same: an inline SVG (a row of
modules per layer, an arrow from each module to each module it imports), and a
table of every module with its layer, what it imports, and any private name it
takes from another module. Nothing in the map is typed by hand, so it cannot
drift from the code; an import cycle fails the build.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

from docutils import nodes
from sphinx.util.docutils import SphinxDirective

_TOOLS = Path(__file__).resolve().parents[2] / "tools" / "module_map.py"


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


def setup(app):
    app.add_directive("module-map", ModuleMapDirective)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
