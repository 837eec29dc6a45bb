"""Bundle a widget's ES module with the shared modules it imports, into one ``_esm``.

anywidget loads ``_esm`` from a Blob URL inside the page, where relative imports
cannot resolve (and the static site has no server to resolve them against). The
front ends are written as ordinary ES modules that import shared modules (the
evaluator in ``fomath.js``, the plotting in ``ui.js``, the gain explorer's
``simulate.js`` and ``linalg.js``), so node can test them as they are. The
bundler follows the imports, shared modules importing shared modules too, and
inlines each module once, dependencies first, as a namespace object built by an
immediately-invoked function. It understands the two import forms the front
ends use, each on a line of its own::

    import * as ui from "./ui.js";
    import { dot, expm } from "./linalg.js";

and turns them into ``const ui = <namespace>;`` and
``const { dot, expm } = <namespace>;``. Whole-line comments are dropped,
since ``_esm`` travels in every widget's saved state.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from functools import cache
from importlib.resources import files

__all__ = ["bundle", "source"]

_IMPORT = re.compile(
    r'^import (?:\* as (?P<alias>\w+)|\{(?P<names>[\w\s,]+)\})'
    r' from "\./(?P<dep>[\w-]+\.js)";[ \t]*$', re.MULTILINE)
_ANY_IMPORT = re.compile(r"^import\b", re.MULTILINE)
_EXPORT = re.compile(r"^export (?:async )?(?:function\*?|const|let|class) (\w+)", re.MULTILINE)
_EXPORT_KEYWORD = re.compile(r"^export (?=(?:async )?(?:function|const|let|class) )", re.MULTILINE)
_ANY_EXPORT = re.compile(r"^export\b.*$", re.MULTILINE)
_NAMED = re.compile(r"^(\w+)(?:\s+as\s+(\w+))?$")
# whole-line comments and /** doc blocks */: they travel in every widget's state otherwise
_COMMENT_LINES = re.compile(r"^[ \t]*(?://[^\n]*|/\*\*.*?\*/[ \t]*)\n", re.MULTILINE | re.DOTALL)


def source(name: str) -> str:
    """Text of one of the package's ``.js`` files."""
    return files("fotools.widgets").joinpath(name).read_text(encoding="utf-8")


def _namespace(dep: str) -> str:
    """The bundle's variable for the namespace of the shared module ``dep``."""
    return "_fo_" + dep.removesuffix(".js").replace("-", "_")


def _imports(name: str, text: str) -> list[re.Match]:
    """The import lines of ``text``; any other ``import`` line is an error."""
    found = list(_IMPORT.finditer(text))
    if len(found) != len(_ANY_IMPORT.findall(text)):
        raise ValueError(f"{name}: only `import * as NAME from \"./file.js\";` and "
                         f"`import {{ a, b }} from \"./file.js\";` lines can be bundled")
    return found


def _binding(name: str, match: re.Match, exports: dict[str, list[str]]) -> str:
    """The ``const`` line that replaces one import line."""
    dep = match["dep"]
    if match["alias"]:
        return f"const {match['alias']} = {_namespace(dep)};"
    parts = []
    for item in (s.strip() for s in match["names"].split(",")):
        if not item:
            continue
        named = _NAMED.match(item)
        if not named:
            raise ValueError(f"{name}: cannot bundle the import item {item!r} from {dep}")
        imported, local = named.groups()
        if imported not in exports[dep]:
            raise ValueError(f"{name} imports {imported!r} from {dep}, which exports only "
                             f"{', '.join(exports[dep]) or 'nothing'}")
        parts.append(imported if local is None else f"{imported}: {local}")
    return f"const {{ {', '.join(parts)} }} = {_namespace(dep)};"


@cache
def bundle(name: str, *, read: Callable[[str], str] = source) -> str:
    """The self-contained ES module for the front end ``name`` (no imports left).

    Every shared module that ``name`` imports, directly or through another shared
    module, is inlined once, before the modules that import it. ``read(file)``
    gives the text of a ``.js`` file (default: the package's own, :func:`source`).
    A circular import, an import of a name the module does not export, and a
    shared module with a default export or an ``export`` form the bundler cannot
    rewrite are errors (``ValueError``).

    Examples
    --------
    >>> js = bundle("carlson.js")
    >>> "import " in js.replace("// ", ""), "export default" in js
    (False, True)
    >>> js = bundle("gain.js")  # gain.js -> simulate.js -> linalg.js, and ui.js
    >>> [js.index(f"const _fo_{m} =") < js.index("const _fo_simulate =") for m in ("ui", "linalg")]
    [True, True]
    """
    texts: dict[str, str] = {}
    exports: dict[str, list[str]] = {}
    order: list[str] = []  # shared modules, each after the modules it imports

    def load(module: str) -> str:
        text = read(module)
        if re.search(r"\b_fo_\w", text):
            raise ValueError(f"{module}: names beginning with _fo_ are the bundler's own")
        return text

    def visit(dep: str, chain: tuple[str, ...]) -> None:
        if dep in chain:
            raise ValueError("circular import: " + " -> ".join((*chain[chain.index(dep):], dep)))
        if dep in texts:
            return
        text = texts[dep] = load(dep)
        if re.search(r"^export default\b", text, re.MULTILINE):
            raise ValueError(f"shared module {dep} must not have a default export")
        names = _EXPORT.findall(text)
        rest = _ANY_EXPORT.findall(_EXPORT_KEYWORD.sub("", text))
        if rest:
            raise ValueError(f"shared module {dep}: cannot bundle {rest[0]!r} "
                             "(export function/const/let/class declarations only)")
        exports[dep] = names
        for match in _imports(dep, text):
            visit(match["dep"], (*chain, dep))
        order.append(dep)

    main = load(name)
    for match in _imports(name, main):
        visit(match["dep"], (name,))

    def rewrite(module: str, text: str) -> str:
        return _IMPORT.sub(lambda match: _binding(module, match, exports), text)

    blocks = []
    for dep in order:
        body = _EXPORT_KEYWORD.sub("", rewrite(dep, texts[dep]))
        blocks.append(f"const {_namespace(dep)} = (() => {{\n// ---- {dep} ----\n{body}\n"
                      f"return {{ {', '.join(exports[dep])} }};\n}})();\n")
    return _COMMENT_LINES.sub("", "".join(blocks) + rewrite(name, main))
