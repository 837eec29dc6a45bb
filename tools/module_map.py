"""The module map of ``fotools``, read from the imports of its source.

Used by the book's ``{module-map}`` directive (``book/_ext/fotools_modmap.py``)
on the API page, and by ``tests/test_module_map.py``. Nothing here is drawn by
hand: the modules, their layers and the arrows all come from parsing
``src/fotools`` with :mod:`ast`.

* A *module* is a top-level module of the package (``fotools.routh``) or a
  subpackage taken whole (``fotools.widgets``, ``fotools.paper.exercises``).
  ``__init__.py`` only re-exports, so it is not a node.
* An *arrow* ``a -> b`` means that ``a`` imports from ``b``, at the top of the
  file or inside a function (a late import is still a dependency).
* The *layer* of a module is the length of the longest chain of arrows below
  it: 0 for a module that imports no other ``fotools`` module. Data flows from
  the low layers (plants, operators) up to the high ones (design, figures,
  widgets). A cycle has no layering and raises :class:`ValueError`.
* A module that imports the package itself (``import fotools``, as the
  exercise registries do inside their functions) may call anything public; the
  map lists it in :attr:`ModuleMap.uses_public_api` rather than guess arrows.
* A private module (its own name starts with ``_``) is either a *public face*,
  whose names ``__init__`` re-exports (``_carlson``, ``_oustaloup``: private
  only so that the module name does not clash with the function ``carlson``), or
  a *helper* that only the package imports (``_validate``, ``_statespace``). The
  map draws the faces, under their file names, and leaves the helpers out.
* A *private crossing* is a name starting with ``_`` imported from another
  module: what two modules share should be public, or sit in one private
  helper module that both import (a public face counts as a public module).
"""

from __future__ import annotations

import ast
import html
import re
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "fotools"

__all__ = ["ModuleMap", "module_map", "svg"]


@dataclass(frozen=True)
class ModuleMap:
    """The package's modules, the arrows between them and their layers."""

    modules: tuple[str, ...]
    arrows: frozenset[tuple[str, str]]
    layers: dict[str, int] = field(hash=False)
    #: (importing module, imported module, private name), one per import
    private_crossings: tuple[tuple[str, str, str], ...] = ()
    #: the arrows made by imports that run when the module is imported (not inside a function)
    eager_arrows: frozenset[tuple[str, str]] = frozenset()
    #: modules that ``import fotools`` itself (the public face), so may call any of it
    uses_public_api: frozenset[str] = frozenset()
    #: private modules whose names ``__init__`` re-exports (drawn; the other private
    #: modules are helpers, not drawn)
    faces: frozenset[str] = frozenset()

    def drawn(self) -> list[str]:
        """The modules the map draws: the public ones and the private public faces."""
        return [m for m in self.modules if not m.startswith("_") or m in self.faces]

    def imports(self, module: str) -> list[str]:
        """The modules that ``module`` imports from, sorted."""
        return sorted(b for a, b in self.arrows if a == module)


def _node(parts: tuple[str, ...]) -> str | None:
    """The map node of a module path inside the package (``("widgets", "gain")`` -> widgets)."""
    if not parts or parts[0] == "__init__":
        return None
    return parts[0]


def _module_parts(path: Path, package: Path) -> tuple[str, ...]:
    rel = path.relative_to(package).with_suffix("")
    parts = rel.parts
    return parts[:-1] if parts[-1] == "__init__" else parts


def _resolve(current: tuple[str, ...], is_pkg: bool, level: int, module: str | None):
    """The package-relative parts of ``from <level dots><module> import ...``."""
    base = list(current if is_pkg else current[:-1])
    if level > 1:
        base = base[: len(base) - (level - 1)]
    return tuple(base + (module.split(".") if module else []))


def _faces(package: Path) -> frozenset[str]:
    """Private top-level modules whose names are public: those ``__init__.py`` re-exports
    names from, and those that declare an ``__all__`` (``_oustaloup``, whose names the
    package reaches through :mod:`fotools.approximations`)."""
    init = package / "__init__.py"
    if not init.exists():
        return frozenset()
    tree = ast.parse(init.read_text(encoding="utf-8"), filename=str(init))
    found = {stmt.module.split(".")[0] for stmt in ast.walk(tree)
             if isinstance(stmt, ast.ImportFrom) and stmt.level == 1 and stmt.module
             and stmt.module.startswith("_") and "." not in stmt.module}
    for path in package.glob("_*.py"):
        if path.name != "__init__.py" and re.search(r"^__all__\s*=", path.read_text(
                encoding="utf-8"), re.M):
            found.add(path.stem)
    return frozenset(found)


def module_map(package: Path = PACKAGE) -> ModuleMap:
    """Parse every ``.py`` file of ``package`` and return its :class:`ModuleMap`."""
    faces = _faces(package)
    arrows: set[tuple[str, str]] = set()
    modules: set[str] = set()
    eager: set[tuple[str, str]] = set()
    public: set[str] = set()
    private: list[tuple[str, str, str]] = []
    for path in sorted(package.rglob("*.py")):
        parts = _module_parts(path, package)
        src_node = _node(parts) if parts else None
        if src_node is not None:
            modules.add(src_node)
        is_pkg = path.name == "__init__.py"
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for stmt, late in _imports(tree):
            targets: list[tuple[tuple[str, ...], list[str]]] = []
            if isinstance(stmt, ast.ImportFrom):
                names = [a.name for a in stmt.names]
                if stmt.level:
                    base = _resolve(parts, is_pkg, stmt.level, stmt.module)
                elif stmt.module and stmt.module.split(".")[0] == "fotools":
                    base = tuple(stmt.module.split(".")[1:])
                else:
                    continue
                if base:
                    targets.append((base, names))
                else:  # from . import carlson, widgets: each name is a module
                    targets += [((n,), []) for n in names]
            elif isinstance(stmt, ast.Import):
                for alias in stmt.names:
                    bits = alias.name.split(".")
                    if bits[0] == "fotools" and len(bits) > 1:
                        targets.append((tuple(bits[1:]), []))
                    elif bits == ["fotools"] and src_node is not None:
                        public.add(src_node)
            for base, names in targets:
                dst = _node(base)
                if dst is None or src_node is None or dst == src_node:
                    continue
                arrows.add((src_node, dst))
                if not late:
                    eager.add((src_node, dst))
                helper = base[-1].startswith("_") and not (len(base) == 1 and base[0] in faces)
                private += [(src_node, ".".join(base), n) for n in names
                            if n.startswith("_") and not helper]
    return ModuleMap(tuple(sorted(modules)), frozenset(arrows), _layers(modules, arrows),
                     tuple(sorted(set(private))), frozenset(eager), frozenset(public),
                     faces & modules)


def _imports(tree: ast.Module):
    """Every import statement of a module, with True where it sits inside a function
    (a late import, run only when the function is called)."""
    found = []

    def visit(node, late):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.Import | ast.ImportFrom):
                found.append((child, late))
            visit(child, late or isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef))

    visit(tree, False)
    return found


def _layers(modules, arrows) -> dict[str, int]:
    below = {m: sorted(b for a, b in arrows if a == m) for m in modules}
    layer: dict[str, int] = {}
    visiting: list[str] = []

    def depth(m: str) -> int:
        if m in layer:
            return layer[m]
        if m in visiting:
            cycle = visiting[visiting.index(m):] + [m]
            raise ValueError("fotools has an import cycle: " + " -> ".join(cycle))
        visiting.append(m)
        layer[m] = 1 + max((depth(b) for b in below[m]), default=-1)
        visiting.pop()
        return layer[m]

    for m in sorted(modules):
        depth(m)
    return layer


# ---- drawing: one row of boxes a layer, the top row importing from the rows below -----

BOX_W, BOX_H, GAP_X, GAP_Y, PAD = 112, 30, 14, 58, 12


def svg(mm: ModuleMap) -> str:
    """The map as an inline SVG: a row per layer (layer 0 at the bottom), an arrow per import."""
    shown = mm.drawn()  # private helper modules (_validate, _statespace): not drawn
    arrows = sorted((a, b) for a, b in mm.arrows if a in shown and b in shown)
    helpers = [m for m in mm.modules if m not in shown]
    rows: dict[int, list[str]] = {}
    for m in shown:
        rows.setdefault(mm.layers[m], []).append(m)
    top = max(rows)
    _order_rows(rows, arrows)
    width = PAD * 2 + max(len(r) for r in rows.values()) * (BOX_W + GAP_X) - GAP_X
    height = PAD * 2 + (top + 1) * (BOX_H + GAP_Y) - GAP_Y
    pos = {}
    for lay, names in rows.items():
        row_w = len(names) * (BOX_W + GAP_X) - GAP_X
        x0 = (width - row_w) / 2
        y = PAD + (top - lay) * (BOX_H + GAP_Y)
        for i, m in enumerate(names):
            pos[m] = (x0 + i * (BOX_W + GAP_X), y)
    out = [f'<svg class="fotools-module-map" xmlns="http://www.w3.org/2000/svg" '
           f'viewBox="0 0 {width:.0f} {height:.0f}" role="img" '
           f'aria-labelledby="module-map-title">',
           '<title id="module-map-title">Module map of fotools: each arrow points from a module '
           'to a module it imports; layer 0 is at the bottom. The table below lists the same '
           'arrows. Private modules whose functions the package re-exports are drawn under '
           'their file names (' + html.escape(", ".join(sorted(mm.faces)) or "none") + '); '
           'the private helper modules (' + html.escape(", ".join(helpers) or "none") + '), '
           'which many modules import, are not drawn.</title>',
           '<defs><marker id="mm-arrow" viewBox="0 0 10 10" refX="10" refY="5" markerWidth="7" '
           'markerHeight="7" orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" '
           'class="mm-head"/></marker></defs>']
    for a, b in arrows:
        (xa, ya), (xb, yb) = pos[a], pos[b]
        out.append(f'<line class="mm-edge" x1="{xa + BOX_W / 2:.1f}" y1="{ya + BOX_H:.1f}" '
                   f'x2="{xb + BOX_W / 2:.1f}" y2="{yb:.1f}" marker-end="url(#mm-arrow)"/>')
    for m, (x, y) in pos.items():
        out.append(f'<g class="mm-node"><rect x="{x:.1f}" y="{y:.1f}" width="{BOX_W}" '
                   f'height="{BOX_H}" rx="5"/><text x="{x + BOX_W / 2:.1f}" '
                   f'y="{y + BOX_H / 2 + 5:.1f}" text-anchor="middle">{html.escape(m)}</text></g>')
    out.append("</svg>")
    return "\n".join(out)


def _order_rows(rows: dict[int, list[str]], arrows) -> None:
    """Order each row by the mean position of its neighbours (a few barycentre sweeps),
    so that fewer arrows cross; ties keep alphabetical order."""
    nbrs: dict[str, list[str]] = {}
    for a, b in arrows:
        nbrs.setdefault(a, []).append(b)
        nbrs.setdefault(b, []).append(a)
    for _ in range(4):
        for names in (rows[k] for k in sorted(rows)):
            index = {m: i / max(len(r) - 1, 1) for r in rows.values() for i, m in enumerate(r)}
            names.sort(key=lambda m: (sum(index[n] for n in nbrs.get(m, [])) /
                                      max(len(nbrs.get(m, [])), 1), m))
