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


def test_a_cycle_is_refused(tmp_path):
    pkg = tmp_path / "fotools"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from .b import x\n")
    (pkg / "b.py").write_text("def f():\n    from .a import y\n")
    with pytest.raises(ValueError, match="cycle: a -> b -> a|cycle: b -> a -> b"):
        MAP.module_map(pkg)


def test_private_crossings_are_found(tmp_path):
    pkg = tmp_path / "fotools"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "_shared.py").write_text("_ok = 1\n")
    (pkg / "a.py").write_text("from ._shared import _ok\n_hidden = 2\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "c.py").write_text("from ..a import _hidden\nfrom fotools import a\n"
                                      "def f():\n    import fotools\n")
    mm = MAP.module_map(pkg)
    assert mm.private_crossings == (("sub", "a", "_hidden"),)
    assert mm.arrows == {("a", "_shared"), ("sub", "a")}
    assert mm.layers == {"_shared": 0, "a": 1, "sub": 2}
    assert mm.uses_public_api == {"sub"}
    assert mm.eager_arrows == mm.arrows  # the late import is of the package, not an arrow


#: Private crossings still allowed: approximations takes Carlson's zpk from isodamping until
#: the realisation engine moves into its own module (the "realise" branch removes it; then
#: this set is empty and the assertion below is the whole rule).
_PENDING = {("approximations", "isodamping", "_carlson_zpk")}


def test_no_private_name_crosses_a_module_boundary(mm):
    # what two modules share is public, or sits in a private module that both import
    assert tuple(c for c in mm.private_crossings if c not in _PENDING) == ()
