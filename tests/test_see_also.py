"""numpydoc "See Also" sections: every public function links its neighbours, and every link works.

The API reference documents each module on its own page (``book/api/<module>.md``) with
``automodule :members:``, so Sphinx knows an object as ``fotools.<module>.<name>``, in the
module that defines it, wherever its page is.
napoleon turns each "See Also" entry into ``:obj:`entry``` inside that module; the link
resolves only when the entry is a name of the same module or the full dotted name of an
object documented in another one. This test asks exactly that, for the modules listed
in ``MODULES`` (the others are being reorganised, and join the list when settled).
"""

import importlib
import inspect
import re
from pathlib import Path

import pytest
from conftest import public_names

MODULES = ("alphasearch", "bodeideal", "controllers", "design", "firstorder", "fopid",
           "fractional", "paper.ledger", "plants", "paper.robustness", "routh", "shapers",
           "stability")
BOOK = Path(__file__).resolve().parents[1] / "book"
API_PAGES = [BOOK / "api.md", *sorted((BOOK / "api").glob("*.md"))]
_NAME = re.compile(r"^(?::\w+:`~?)?([A-Za-z_][\w.]*)`?$")  # name, or :role:`name`


def _public_functions():
    """(module, name) of every function a listed module exports and defines."""
    found = []
    for mod_name in MODULES:
        mod = importlib.import_module(f"fotools.{mod_name}")
        for name in mod.__all__:
            obj = getattr(mod, name)
            if inspect.isfunction(obj) and obj.__module__ == mod.__name__:
                found.append((mod_name, name))
    return found


FUNCTIONS = _public_functions()


def see_also(doc: str) -> list[str]:
    """The names a numpydoc docstring lists under "See Also" (empty if there is none).

    Entries are ``name : description`` lines (description possibly continued on
    indented lines) or bare lines of comma-separated names. numpydoc also allows
    ``f, g : description``, but napoleon splits that line at every comma, description
    included; such a head is returned whole, and is then not a name.

    Examples
    --------
    >>> see_also("Sum.\\n\\nSee Also\\n--------\\nf : one.\\n    more.\\ng, h\\n\\n"
    ...          "Notes\\n-----\\nx")
    ['f', 'g', 'h']
    """
    lines = inspect.cleandoc(doc).splitlines()
    try:
        start = next(i for i in range(len(lines) - 1)
                     if lines[i] == "See Also" and lines[i + 1] == "--------")
    except StopIteration:
        return []
    names = []
    for i in range(start + 2, len(lines)):
        line = lines[i]
        nxt = lines[i + 1] if i + 1 < len(lines) else ""
        if line and nxt and set(nxt) == {"-"} and len(nxt) == len(line):
            break  # the next section's heading
        if not line.strip() or line.startswith(" "):
            continue  # blank, or a description's continuation
        if " : " in line:  # one name per described entry: napoleon splits "f, g : x" wrongly
            names.append(line.split(" : ", 1)[0].strip())
        else:
            names += [part.strip() for part in line.split(",") if part.strip()]
    return names


def _documented_modules() -> set[str]:
    """The modules an ``automodule`` directive documents, on any page of the reference."""
    return {m for page in API_PAGES
            for m in re.findall(r"^\.\. automodule:: (fotools[\w.]*)$", page.read_text(), re.M)}


def _link_target(entry: str, home: str):
    """The object a See Also entry of a function in ``fotools.<home>`` links to, or why not."""
    m = _NAME.match(entry)
    if not m:
        return None, f"{entry!r} is not a name"
    name = m.group(1)
    if "." not in name:
        mod_name, attr = f"fotools.{home}", name
    else:
        mod_name, _, attr = name.rpartition(".")
    if mod_name not in _documented_modules():
        return None, f"{name!r}: {mod_name} is not documented in the API pages (book/api/)"
    mod = importlib.import_module(mod_name)
    if attr not in getattr(mod, "__all__", ()):
        return None, f"{name!r}: {mod_name} does not export {attr!r}"
    obj = getattr(mod, attr)
    if getattr(obj, "__module__", mod_name) != mod_name:
        return None, (f"{name!r} is documented as {obj.__module__}.{attr}, "
                      f"not in {mod_name}: the link would not resolve")
    return obj, None


def test_every_top_level_function_of_these_modules_is_checked():
    # the walk covers every public name (the core and the modules' own), not only the
    # modules' own lists
    top = {(fn.__module__.removeprefix("fotools."), name) for name, fn in public_names().items()
           if inspect.isfunction(fn) and fn.__module__.removeprefix("fotools.") in MODULES}
    assert top and top <= set(FUNCTIONS), sorted(top - set(FUNCTIONS))


@pytest.mark.parametrize(("home", "name"), FUNCTIONS, ids=[f"{m}.{n}" for m, n in FUNCTIONS])
def test_see_also_links_related_functions(home, name):
    func = getattr(importlib.import_module(f"fotools.{home}"), name)
    entries = see_also(func.__doc__ or "")
    assert entries, f"fotools.{home}.{name} has no See Also section (or it is empty)"
    problems = []
    for entry in entries:
        obj, why = _link_target(entry, home)
        if why:
            problems.append(why)
        elif obj is func:
            problems.append(f"{entry!r} links the function to itself")
    assert not problems, f"fotools.{home}.{name}: " + "; ".join(problems)


def test_the_checker_rejects_broken_links():
    # the checker itself can fail: a misspelt name, an undocumented module, a re-export
    # documented elsewhere (fotools.flat_phase is fotools.design.flat_phase to Sphinx)
    assert _link_target("flat_phase", "design")[1] is None
    assert "does not export" in _link_target("flat_phas", "design")[1]
    assert "not documented" in _link_target("fotools.flat_phase", "design")[1]
    assert "not documented" in _link_target("fotools._validate.real_scalar", "design")[1]
    assert "not a name" in _link_target("flat_phase()", "design")[1]
    assert "not a name" in _link_target(see_also("See Also\n--------\nf, g : x")[0], "design")[1]
    assert see_also("No sections.") == []
    # the modules are read off their own pages: the landing page documents none
    assert {f"fotools.{m}" for m in MODULES} <= _documented_modules()
    assert "automodule" not in (BOOK / "api.md").read_text()


def test_every_public_function_links_its_relatives():
    """Every public function (the core and every module's, not only the ones checked
    entry by entry above) has a numpydoc See Also section."""
    missing = [f"{obj.__module__}.{name}" for name, obj in public_names().items()
               if inspect.isfunction(obj)
               and "See Also\n--------" not in (inspect.getdoc(obj) or "")]
    assert missing == []
