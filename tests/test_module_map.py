"""The module map of the API page (tools/module_map.py) against what Python really imports.

The map is read from the source with ``ast``. The independent reference is the
interpreter itself: each module is imported in a fresh process under a bare
``fotools`` package (its ``__init__`` not run, so nothing is re-exported), and the
``fotools`` modules that land in ``sys.modules`` are exactly the ones that module
needs when it is imported. That must equal the map's closure over the imports
that run at import time (late imports inside functions run only when called).
"""

import json
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import load_script

ROOT = Path(__file__).resolve().parents[1]
MAP = load_script(ROOT / "tools" / "module_map.py")

_PROBE = r"""
import importlib, json, sys, types
found = {}
for module in sys.argv[2:]:
    for name in [n for n in sys.modules if n == "fotools" or n.startswith("fotools.")]:
        del sys.modules[name]  # numpy, scipy, control stay loaded: only fotools is re-run
    pkg = types.ModuleType("fotools")
    pkg.__path__ = [sys.argv[1]]
    sys.modules["fotools"] = pkg
    importlib.import_module("fotools." + module)
    found[module] = sorted({n.split(".")[1] for n in sys.modules if n.startswith("fotools.")})
print(json.dumps(found))
"""

MODULES = sorted(p.stem for p in (ROOT / "src" / "fotools").glob("*.py") if p.stem != "__init__")


@pytest.fixture(scope="module")
def loaded_by_interpreter():
    """For each module, the fotools modules importing it loads (one process, fotools
    re-imported from scratch for each)."""
    proc = subprocess.run([sys.executable, "-c", _PROBE, str(MAP.PACKAGE), *MODULES],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout)


@pytest.fixture(scope="module")
def mm():
    return MAP.module_map()


def _closure(arrows, start):
    seen, todo = set(), [start]
    while todo:
        m = todo.pop()
        for a, b in arrows:
            if a == m and b not in seen:
                seen.add(b)
                todo.append(b)
    return seen


def test_every_module_of_the_package_is_a_node(mm):
    on_disk = {p.stem for p in MAP.PACKAGE.glob("*.py") if p.stem != "__init__"}
    on_disk |= {p.parent.name for p in MAP.PACKAGE.glob("*/__init__.py")}
    assert set(mm.modules) == on_disk


def test_arrows_point_down_the_layers(mm):
    assert mm.arrows, "the map found no imports at all"
    for a, b in mm.arrows:
        assert mm.layers[a] > mm.layers[b], (a, b, mm.layers[a], mm.layers[b])
    # the layer is the longest chain below: some arrow reaches one layer down
    for m in mm.modules:
        below = [mm.layers[b] for b in mm.imports(m)]
        assert mm.layers[m] == (1 + max(below) if below else 0), m


@pytest.mark.parametrize("module", MODULES)
def test_eager_imports_match_the_interpreter(mm, loaded_by_interpreter, module):
    loaded = set(loaded_by_interpreter[module]) - {module}
    assert loaded == _closure(mm.eager_arrows, module)


def _package(tmp_path, files: dict[str, str]):
    """A throwaway ``fotools`` package made of ``files`` (path -> source)."""
    pkg = tmp_path / "fotools"
    for path, source in {"__init__.py": "", **files}.items():
        (pkg / path).parent.mkdir(parents=True, exist_ok=True)
        (pkg / path).write_text(source)
    return pkg


def test_a_cycle_is_refused(tmp_path):
    pkg = _package(tmp_path, {"a.py": "from .b import x\n",
                              "b.py": "def f():\n    from .a import y\n"})
    with pytest.raises(ValueError, match="cycle: a -> b -> a|cycle: b -> a -> b"):
        MAP.module_map(pkg)


def test_private_crossings_are_found(tmp_path):
    pkg = _package(tmp_path, {
        "_shared.py": "_ok = 1\n",
        "a.py": "from ._shared import _ok\n_hidden = 2\n",
        "sub/__init__.py": "",
        "sub/c.py": ("from ..a import _hidden\nfrom fotools import a\n"
                     "def f():\n    import fotools\n")})
    mm = MAP.module_map(pkg)
    assert mm.private_crossings == (("sub", "a", "_hidden"),)
    assert mm.arrows == {("a", "_shared"), ("sub", "a")}
    assert mm.layers == {"_shared": 0, "a": 1, "sub": 2}
    assert mm.uses_public_api == {"sub"}
    assert mm.eager_arrows == mm.arrows  # the late import is of the package, not an arrow


def test_no_private_name_crosses_a_module_boundary(mm):
    # what two modules share is public, or sits in a private module that both import
    assert mm.private_crossings == ()


def test_public_faces_are_drawn_and_helpers_are_not(tmp_path):
    # a private module that __init__ re-exports from (a public face, private only so that
    # its name does not clash with its function) is a public module: drawn, and a private
    # name taken from it is a crossing; a private helper module is neither
    pkg = _package(tmp_path, {
        "__init__.py": "from ._face import face\nfrom .a import g\n",
        "_face.py": "from ._helper import _y\ndef face(): pass\n_x = 1\n",
        "_helper.py": "_y = 2\n",
        "a.py": "from ._face import _x, face\nfrom ._helper import _y\ndef g(): pass\n"})
    mm = MAP.module_map(pkg)
    assert mm.faces == {"_face"}
    assert mm.drawn() == ["_face", "a"]
    assert mm.private_crossings == (("a", "_face", "_x"),)
    assert mm.layers == {"_helper": 0, "_face": 1, "a": 2}
    svg = MAP.svg(mm)
    assert ">_face</text>" in svg and ">a</text>" in svg and ">_helper</text>" not in svg
    assert svg.count('class="mm-edge"') == 1  # a -> _face; the arrows to _helper are not drawn


def test_the_real_map_draws_the_renamed_modules(mm):
    # carlson.py and oustaloup.py became _carlson.py and _oustaloup.py (their functions are
    # re-exported): still on the map; _validate and _statespace are helpers, left out
    assert {"_carlson", "_oustaloup"} <= mm.faces
    assert not {"_validate", "_statespace"} & mm.faces
    svg = MAP.svg(mm)
    for m in mm.drawn():
        assert f">{m}</text>" in svg, m
    assert ">_validate</text>" not in svg and ">_statespace</text>" not in svg
    # the realisation engine has its own module, below the metrics that simulate it
    assert "realisation" in mm.imports("isodamping") and "_carlson" in mm.imports("realisation")
    assert "isodamping" not in mm.imports("approximations")  # no private _carlson_zpk crossing
    assert not [c for c in mm.private_crossings if c[1] in ("realisation", "isodamping", "cases")
                and c[0] in ("approximations", "cases", "isodamping")]
