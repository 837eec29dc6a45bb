"""Bundle a widget's ES module with the shared modules it imports, into one ``_esm``.

anywidget loads ``_esm`` from a Blob URL inside the page, where relative imports
cannot resolve (and the static site has no server to resolve them against). The
front ends are written as ordinary ES modules that import the shared math
(``fomath.js``) and plotting (``ui.js``) modules, so node can test them as they
are; this bundler inlines each ``import * as NAME from "./file.js";`` as a
namespace object built by an immediately-invoked function. Whole-line
comments are dropped, since ``_esm`` travels in every widget's saved state.
"""

from __future__ import annotations

import re
from functools import cache
from importlib.resources import files

__all__ = ["bundle", "source"]

_IMPORT = re.compile(r'^import \* as (\w+) from "\./([\w-]+\.js)";[ \t]*$', re.MULTILINE)
_EXPORT = re.compile(r"^export (?:async )?(?:function\*?|const|let|class) (\w+)", re.MULTILINE)
_EXPORT_KEYWORD = re.compile(r"^export (?=(?:async )?(?:function|const|let|class) )", re.MULTILINE)
# whole-line comments and /** doc blocks */: they travel in every widget's state otherwise
_COMMENT_LINES = re.compile(r"^[ \t]*(?://[^\n]*|/\*\*.*?\*/[ \t]*)\n", re.MULTILINE | re.DOTALL)


def source(name: str) -> str:
    """Text of one of the package's ``.js`` files."""
    return files("fotools.widgets").joinpath(name).read_text(encoding="utf-8")


@cache
def bundle(name: str) -> str:
    """The self-contained ES module for the front end ``name`` (no imports left).

    Examples
    --------
    >>> js = bundle("carlson.js")
    >>> "import " in js.replace("// ", ""), "export default" in js
    (False, True)
    """
    def inline(match: re.Match) -> str:
        alias, dep = match.group(1), match.group(2)
        body = source(dep)
        if _IMPORT.search(body):
            raise ValueError(f"shared module {dep} must not import other modules")
        names = _EXPORT.findall(body)
        body = _EXPORT_KEYWORD.sub("", body)
        return (f"const {alias} = (() => {{\n// ---- {dep} ----\n{body}\n"
                f"return {{ {', '.join(names)} }};\n}})();")

    return _COMMENT_LINES.sub("", _IMPORT.sub(inline, source(name)))
