"""The public API: every public name (the core, ``fotools.__all__``, and the names that live
in their modules) is what it says it is.

Modules whose names would clash with a function they define (``carlson``,
``oustaloup``) are private (``fotools._carlson``) and re-exported from
``__init__``, as harold does; the tests below check that no public function or
class shares its name with a submodule, so none can shadow the other.
"""

import importlib
import inspect
import pkgutil
import re
import types
from pathlib import Path

import pytest
from conftest import load_script, public_names

import fotools as fo

MODULES = {"exercises", "widgets", "cases", "ledger", "paper"}
SUBMODULES = {m.name for m in pkgutil.iter_modules(fo.__path__)}
PUBLIC = public_names()


@pytest.mark.parametrize("name", sorted(PUBLIC))
def test_exported_name_resolves(name):
    obj = PUBLIC[name]
    if name in MODULES:
        assert isinstance(obj, types.ModuleType), name
    else:
        assert not isinstance(obj, types.ModuleType), f"fo.{name} is a module, not the function"


def test_no_public_function_or_class_shares_a_submodule_name():
    assert {"_carlson", "_oustaloup", "realisation", "isodamping"} <= SUBMODULES  # the probe works
    objects = {n for n, obj in PUBLIC.items() if inspect.isfunction(obj) or inspect.isclass(obj)}
    assert {"carlson", "oustaloup", "realise", "Realisation"} <= objects
    assert not objects & SUBMODULES, sorted(objects & SUBMODULES)


def test_public_functions_have_examples():
    # numpydoc house style: every public function documents an example that runs as a doctest
    missing = [
        name for name, obj in PUBLIC.items()
        if inspect.isfunction(obj) and ">>>" not in (obj.__doc__ or "")
    ]
    assert not missing, f"public functions without a doctested example: {missing}"


# ---- the API pages: one per module, generated from the package ----------------------

ROOT = Path(__file__).resolve().parents[1]
MODMAP = load_script(ROOT / "book" / "_ext" / "fotools_modmap.py")
_AUTOMODULE = re.compile(r"^\.\. automodule:: (\S+)\n((?:[ \t]+:.*\n?)*)", re.M)


def _api_sources() -> dict[str, str]:
    """docname -> MyST source of the API landing page and every page under book/api/."""
    files = [ROOT / "book" / "api.md", *sorted((ROOT / "book" / "api").glob("*.md"))]
    return {p.relative_to(ROOT).with_suffix("").as_posix(): p.read_text() for p in files}


def _documented(sources: dict[str, str]) -> dict[str, list[tuple[str, str, str]]]:
    """Read the automodule directives of the pages: for each top-level name of
    ``fotools`` that a page documents, [(docname, module, name), ...]. What a page
    documents is what autodoc does with ``:members:``: the module's ``__all__``, or the
    names the option lists; a module is documented by its own directive."""
    top = {}
    for name, obj in PUBLIC.items():
        top.setdefault(id(obj), []).append(name)
    found = {}
    for doc, text in sources.items():
        for module_name, options in _AUTOMODULE.findall(text):
            module = importlib.import_module(module_name)
            for n in top.get(id(module), []):
                found.setdefault(n, []).append((doc, module_name, n))
            members = re.search(r":members:(.*)", options)
            assert members, f"{doc}: automodule {module_name} has no :members:"
            names = ([m.strip() for m in members.group(1).split(",") if m.strip()]
                     or list(module.__all__))
            for name in names:
                if isinstance(getattr(module, name), types.ModuleType):
                    continue  # autodoc does not document a submodule as a member
                for n in top.get(id(getattr(module, name)), []):
                    if n == name:
                        found.setdefault(n, []).append((doc, module_name, name))
    return found


def _expected_module(name: str) -> str:
    """The module whose page must document ``fo.<name>``: the module itself, where a
    function or class is defined (a private module of a subpackage counts as the
    subpackage), or the module whose source assigns a constant."""
    obj = PUBLIC[name]
    if isinstance(obj, types.ModuleType):
        return obj.__name__
    if inspect.isclass(obj) or inspect.isroutine(obj):
        parts = obj.__module__.split(".")
        while len(parts) > 2 and parts[-1].startswith("_"):
            parts.pop()
        return ".".join(parts)
    pattern = re.compile(rf"^{re.escape(name)}\s*(?::[^=]+)?=", re.M)
    homes = [p for p in SRC.rglob("*.py") if pattern.search(p.read_text())]
    assert len(homes) == 1, f"{name} is assigned in {homes}"
    parts = homes[0].relative_to(SRC.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


SRC = Path(fo.__file__).parent


@pytest.mark.parametrize("name", sorted(PUBLIC))
def test_every_exported_name_is_documented_on_exactly_its_modules_page(name):
    found = _documented(_api_sources()).get(name, [])
    assert len(found) == 1, f"fo.{name} is documented on {len(found)} pages: {found}"
    doc, module, _ = found[0]
    assert module == _expected_module(name), (name, found)
    assert doc == f"book/api/{module.split('.', 1)[1].lstrip('_').replace('.', '_')}", doc


def test_the_documentation_reader_sees_a_name_twice_and_a_name_missing():
    # the reader above can fail: a name on two pages, a page that lists members
    twice = {"book/api/a": ".. automodule:: fotools.routh\n   :members:\n",
             "book/api/b": ".. automodule:: fotools.routh\n   :members: routh_array\n"}
    found = _documented(twice)
    assert [d for d, _, _ in found["routh_array"]] == ["book/api/a", "book/api/b"]
    assert [d for d, _, _ in found["RouthArray"]] == ["book/api/a"]
    assert "carlson" not in found
    assert _expected_module("carlson") == "fotools._carlson"
    assert _expected_module("APPROXIMATION_METHODS") == "fotools.approximations"
    assert _expected_module("widgets") == "fotools.widgets"


def test_the_api_pages_and_the_toc_match_the_package():
    # the generated pages are as book/_ext/fotools_modmap.py writes them today, and
    # _toc.yml lists each under the API page; the build warns (and -W fails) otherwise
    assert MODMAP.problems() == [], "run `python book/_ext/fotools_modmap.py`"
    sections = MODMAP.toc_sections()
    assert len(sections) == len(set(sections)) == len(MODMAP.api_pages()) >= 20
    assert all(s.startswith("book/api/") for s in sections)


def test_a_stale_page_and_a_toc_gap_are_reported(tmp_path):
    (tmp_path / "book" / "api").mkdir(parents=True)
    toc = re.sub(r"^ *- file: book/api/routh\n", "", (ROOT / "_toc.yml").read_text(), flags=re.M)
    (tmp_path / "_toc.yml").write_text(toc)
    pages = MODMAP.api_pages()
    for page in pages:
        (tmp_path / f"{page.docname}.md").write_text(page.text())
    assert MODMAP.problems(tmp_path) == ["_toc.yml does not list book/api/routh under book/api"]
    (tmp_path / "book" / "api" / "loops.md").write_text(pages[0].text())  # another module's
    (tmp_path / "book" / "api" / "gone.md").write_text(MODMAP.GENERATED + "\n# fotools.gone\n")
    (tmp_path / "book" / "api" / "mine.md").write_text("# a page of its own\n")  # not generated
    problems = MODMAP.problems(tmp_path)
    assert "book/api/loops.md is not the page of fotools.loops as generated" in problems
    assert "book/api/gone.md documents no module of the package any more" in problems
    assert not [p for p in problems if "mine" in p]
    assert MODMAP.write_pages(tmp_path) == ["wrote book/api/loops.md", "deleted book/api/gone.md"]
    assert (tmp_path / "book" / "api" / "mine.md").exists()


def test_a_module_page_documents_its_module_and_says_so():
    page = next(p for p in MODMAP.api_pages() if p.module == "fotools._carlson")
    assert page.docname == "book/api/carlson"
    text = page.text()
    assert text.startswith(MODMAP.GENERATED) and "\n# _carlson\n" in text
    assert ".. automodule:: fotools._carlson\n   :members:\n" in text
    # the landing page's line: the docstring's first sentence, its roles in MyST
    summary = page.summary()
    assert summary.startswith("Carlson's Newton iteration") and ":math:" not in summary
    report = next(p for p in MODMAP.api_pages() if p.module == "fotools.report")
    assert "{func}`~fotools.report.measure`" in report.summary()


# ---- the glossary of the landing page, and the docstrings that use its words ---------

GLOSSARY = ("band", "centre", "order", "loop", "K", "delay")


def _glossary() -> dict[str, str]:
    """term -> definition (one line) of the ``{glossary}`` block of book/api.md."""
    text = (ROOT / "book" / "api.md").read_text()
    block = re.search(r"^```\{glossary\}\n(.*?)^```", text, re.M | re.S)
    assert block, "book/api.md has no {glossary} block"
    terms, current = {}, None
    for line in block.group(1).splitlines():
        if line and not line[0].isspace():
            current = terms.setdefault(line.strip(), [])
        elif line.strip() and current is not None:
            current.append(line.strip())
    return {t: " ".join(d) for t, d in terms.items()}


@pytest.mark.parametrize("word", GLOSSARY)
def test_the_glossary_defines_the_word_in_one_or_two_sentences(word):
    definition = _glossary().get(word)
    assert definition, f"the glossary of book/api.md does not define {word!r}"
    # sentence ends: a full stop, then a capital or the end (not "e.g." or "fo.x")
    sentences = re.findall(r"[.!?](?=\s+[A-Z]|\s*$)", definition)
    assert 1 <= len(sentences) <= 2 and 40 <= len(definition) <= 400, definition


_SECTION = re.compile(r"^(Parameters|Other Parameters|Attributes)\n-+\n(.*?)(?=^\S[^\n]*\n-+\n|\Z)",
                      re.M | re.S)
_AS_IN = re.compile(r"^As in :(?:func|meth|class):`~?([\w.]+)`")


def _entries(obj) -> dict[str, tuple[str, str]]:
    """name -> (type, description) of a numpydoc docstring's Parameters, Other
    Parameters and Attributes (``a, b : type`` heads give both names the entry)."""
    entries = {}
    for _, body in _SECTION.findall(inspect.getdoc(obj) or ""):
        head = None
        for line in body.splitlines():
            if line and not line[0].isspace():
                names, _, typ = line.partition(" : ")
                head = [typ.strip(), []]
                for n in names.split(","):
                    entries.setdefault(n.strip().lstrip("*"), head)
            elif head is not None and line.strip():
                head[1].append(line.strip())
    return {n: (t, " ".join(d)) for n, (t, d) in entries.items()}


def _resolve(name: str, home: str):
    for where in (home, "fotools"):
        obj = importlib.import_module(where)
        for part in name.removeprefix("fotools.").split("."):
            obj = getattr(obj, part, None)
        if obj is not None:
            return obj
    return None


def described(obj, param: str, depth: int = 0) -> tuple[str, str] | None:
    """(type, description) of ``param`` in ``obj``'s docstring, following "As in
    :func:`f`" to ``f``'s entry (the referring entry's own words kept too)."""
    entry = _entries(obj).get(param)
    if entry is None:
        return None
    m = _AS_IN.match(entry[1])
    if m and depth < 4:
        target = _resolve(m.group(1), obj.__module__)
        if target is not None and (base := described(target, param, depth + 1)):
            return (entry[0] or base[0], base[1] + " " + entry[1])
    return entry


def _takes_a_loop(obj) -> bool:
    """Whether ``obj`` takes an open loop: a parameter ``loop``, or an ``L`` that is a
    system (dc_motor's ``L`` is an inductance)."""
    params = inspect.signature(obj).parameters
    if "loop" in params:
        return True
    if "L" not in params:
        return False
    typ = (described(obj, "L") or ("", ""))[0] + str(params["L"].annotation)
    return bool(re.search(r"Loop|TransferFunction|StateSpace", typ))


def _is_pair_in_rad_s(typ, desc):
    return "rad/s" in desc and bool(re.search(r"\(float, float\)", typ)
                                    or re.search(r"\((w_)?low, (w_)?high\)", desc))


def _is_dead_time_in_s(typ, desc):
    return (re.search(r"dead time", desc, re.I) is not None
            and re.search(r"\bin s\b|\bseconds?\b|\(s\)", desc) is not None)


def _is_loop_gain(typ, desc):
    return "gain" in desc.lower() and re.search(r">= 0|> 0|not 0", desc) is not None


def _is_centre_in_rad_s(typ, desc):
    return re.search(r"centre", desc, re.I) is not None and "rad/s" in desc


def _is_open_loop(typ, desc):
    return re.search(r"\bloop\b", desc, re.I) is not None


#: parameter name -> (what its description must say, the check, which callables): the
#: glossary's words as the docstrings spell them (``about`` is the centre)
WORD_RULES = {
    "band": ("a (low, high) pair in rad/s", _is_pair_in_rad_s, None),
    "delay": ("a dead time in s", _is_dead_time_in_s, None),
    "K": ("the loop gain, with its range", _is_loop_gain, _takes_a_loop),
    "about": ("the centre frequency in rad/s", _is_centre_in_rad_s, None),
    "loop": ("the open loop", _is_open_loop, None),
}
#: (callable, parameter) -> why its docstring does not yet say what the glossary says; a
#: test below fails when an entry has been fixed, so the list can only shrink
KNOWN_GAPS: dict = {}


def _word_uses():
    """(callable name, parameter) for each public function, and each class whose
    docstring documents the parameter, that has a parameter named by WORD_RULES."""
    uses = []
    for name in sorted(PUBLIC):
        obj = PUBLIC[name]
        if not (inspect.isfunction(obj) or inspect.isclass(obj)):
            continue
        try:
            params = inspect.signature(obj).parameters
        except (TypeError, ValueError):
            continue
        for param in params:
            if param not in WORD_RULES:
                continue
            applies = WORD_RULES[param][2]
            if applies is not None and not applies(obj):
                continue
            if inspect.isclass(obj) and param not in _entries(obj):
                continue  # a record's fields: documented by their own docstrings
            uses.append((name, param))
    return uses


WORD_USES = _word_uses()


@pytest.mark.parametrize(("name", "param"), WORD_USES, ids=[f"{n}.{p}" for n, p in WORD_USES])
def test_a_glossary_word_means_the_same_in_every_docstring(name, param):
    obj = PUBLIC[name]
    meaning, check, _ = WORD_RULES[param]
    entry = described(obj, param)
    if (name, param) in KNOWN_GAPS:
        assert entry is None or not check(*entry), (
            f"fo.{name}'s {param!r} now says {meaning}: drop it from KNOWN_GAPS")
        pytest.skip(f"known gap: {KNOWN_GAPS[(name, param)]}")
    assert entry is not None, f"fo.{name} does not document its parameter {param!r}"
    assert check(*entry), f"fo.{name}'s {param!r} is not documented as {meaning}: {entry}"


def test_every_glossary_rule_is_exercised_and_can_fail():
    assert {p for _, p in WORD_USES} == set(WORD_RULES)
    assert len(WORD_USES) >= 30
    assert not set(KNOWN_GAPS) - set(WORD_USES), "a known gap names no use"
    # each check refuses a description that says something else
    assert not _is_pair_in_rad_s("tuple of float", "Band of both approximants, rad/s.")
    assert _is_pair_in_rad_s("(float, float)", "Band in rad/s.")
    assert not _is_dead_time_in_s("float", "Delay in samples.")
    assert not _is_loop_gain("float", "Motor constant in N m/A, > 0.")
    assert not _is_centre_in_rad_s("float", "Centre frequency in Hz.")
    assert not _is_open_loop("Loop", "The plant.")
    # dc_motor's K and L are the motor's own: no loop, so its K is not checked
    assert "dc_motor" not in {n for n, p in WORD_USES if p == "K"}
    # "As in :func:`f`" is followed to f's entry
    typ, desc = described(fo.simulate.closed_loop_steps, "delay")
    assert "Dead time in s" in desc and desc.endswith("As in :func:`closed_loop_step`.")


def test_the_order_table_covers_every_approximation_method():
    """The glossary's order is each method's own, read off one table: the one in
    :mod:`fotools.approximations`, which must name every method the package has."""
    assert "{mod}`fotools.approximations`" in _glossary()["order"]
    doc = importlib.import_module("fotools.approximations").__doc__
    rows = re.findall(r'^``"([\w-]+)"``\s+\S', doc, re.M)
    assert sorted(rows) == sorted(fo.APPROXIMATION_METHODS), rows


# ---- the core and the book apart (issue: one loop, one measure, item 5) ---------------


def test_the_core_has_at_most_50_names_and_the_api_page_lists_exactly_them():
    assert 30 <= len(fo.__all__) <= 50 and len(set(fo.__all__)) == len(fo.__all__)
    text = (ROOT / "book" / "api.md").read_text()
    table = text[text.index("## The core"):text.index("## Words the library uses")]
    listed = re.findall(r"\{(?:func|class|data|mod)\}`~?fotools\.(\w+)`", table)
    assert sorted(listed) == sorted(fo.__all__)


def test_every_name_that_left_the_core_warns_and_names_its_home():
    from fotools._retired import MOVED

    assert len(MOVED) >= 80
    for name, home in MOVED.items():
        assert name not in fo.__all__, name
        # (a moved module is an attribute once imported by its old path, as any submodule)
        assert name in ("cases", "ledger", "exercises") or name not in dir(fo), name
        with pytest.warns(DeprecationWarning, match=rf"use {re.escape(home)}\.{name}\b"):
            obj = getattr(fo, name)
        assert obj is PUBLIC[name], name
    # a core replacement is named where there is one
    with pytest.warns(DeprecationWarning, match=r"fotools\.step\(loop, K=K, t=t\)"):
        fo.closed_loop_step  # noqa: B018
    with pytest.raises(AttributeError, match="no attribute 'not_a_name'"):
        fo.not_a_name  # noqa: B018


def test_a_module_that_moved_to_the_paper_subpackage_still_imports_with_a_warning():
    import subprocess
    import sys

    code = ("import warnings; warnings.simplefilter('error', DeprecationWarning)\n"
            "try:\n    import fotools.cases\nexcept DeprecationWarning as w:\n    print(w)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert "fotools.cases moved to fotools.paper.cases" in out
    code = ("import warnings; warnings.simplefilter('ignore')\nimport fotools.cases, "
            "fotools.paper.cases\nprint(fotools.cases is fotools.paper.cases)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "True"


def _imports_of(path: Path) -> set[str]:
    """The absolute modules a source file of the package imports (relative ones resolved)."""
    import ast

    parts = path.relative_to(SRC.parent).with_suffix("").parts
    package = parts[:-1] if parts[-1] != "__init__" else parts[:-1]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = list(package[:len(package) - node.level + 1]) if node.level else []
            mod = ".".join(base + ([node.module] if node.module else []))
            found.add(mod)
            found |= {f"{mod}.{a.name}" for a in node.names}
    return found


def test_the_core_never_imports_the_paper_subpackage():
    core = [p for p in SRC.rglob("*.py") if "paper" not in p.relative_to(SRC).parts]
    assert len(core) >= 25
    offenders = {p.relative_to(SRC).as_posix(): sorted(m for m in _imports_of(p)
                                                         if m.startswith("fotools.paper"))
                 for p in core}
    assert not {k: v for k, v in offenders.items() if v}, offenders
    # the probe sees an import of the paper subpackage where there is one
    assert "fotools.paper.cases" in _imports_of(SRC / "paper" / "robustness.py")
