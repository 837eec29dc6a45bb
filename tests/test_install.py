"""A reader's installs, each in a fresh virtual environment (marker ``venv``, slow; one
per purpose), from the built site served on 127.0.0.1 (issue 14):

* the wheel alone installs from the registry what it declares, imports and computes
  (Carlson's iteration against a hand-written one), and with ``[widgets]`` builds an
  explorer;
* a notebook's first cell, run where another build of the same version is installed
  without the explorers' packages, replaces it with its own and installs them.

Every downloaded notebook and the student kit, each run whole in a fresh venv:
tests/test_anywhere.py (conftest's ``all_fresh_runs``).
These need only the book, so they run beside that chain in the other test process.
"""

from __future__ import annotations

import cmath
import json
import math
import shutil
import sys
from pathlib import Path

import nbformat
import pytest
from conftest import (
    _free_port,
    http_server,
    make_venv,
    pip_install,
    run_python,
)

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))  # tools/notebooks.py
import notebooks as nbconv  # noqa: E402


def _carlson_by_hand_deg() -> float:
    """Phase in degrees at s = j of two steps of Carlson's iteration for s^(1/2), by hand:
    H <- H (H^2 + 3s) / (3H^2 + s) from H = 1 (what fotools.carlson(0.5, 2) must give)."""
    s, h = 1j, 1.0
    for _ in range(2):
        h = h * (h**2 + 3 * s) / (3 * h**2 + s)
    return math.degrees(cmath.phase(h))


@pytest.fixture(scope="module")
def served_site(tmp_path_factory, build_dir, book):
    """A copy of the built site, its notebooks converted for the address it is served at
    (http://127.0.0.1:<port>/), served by http.server; yields (url, html folder)."""
    port = _free_port()
    url = f"http://127.0.0.1:{port}/"
    html = tmp_path_factory.mktemp("served") / "html"
    shutil.copytree(build_dir / book.get("html", "html"), html)
    nbconv.write_site_notebooks(book, build_dir=build_dir, site_url=url, html_dir=html)
    with http_server(html, port):
        yield url, html


@pytest.mark.book
@pytest.mark.venv
def test_the_wheel_alone_installs_and_computes_then_a_notebook_replaces_another_build(
        tmp_path, served_site, book):
    """The wheel alone, installed from the site, imports and computes without the widget
    stack. An explorers notebook's first cell then finds another build of the same version
    (its ``_build.json`` changed) without the explorers' packages: it says so, installs
    its own build with them, and the explorer is built; run again, it does nothing."""
    url, html = served_site
    wheel_url = f"{url}_downloads/{book['wheel']}"
    python = make_venv(tmp_path / "venv")
    pip_install(python, wheel_url)  # pip resolves the declared dependencies from the registry
    out = run_python(python, (
        "import sys, fotools\n"
        "H = fotools.carlson(0.5, 2)\n"
        "assert 'traitlets' not in sys.modules\n"
        "import numpy as np\n"
        "print(float(np.degrees(np.angle(H(1j)))))\n"
        "try:\n    fotools.widgets\nexcept ModuleNotFoundError as e:\n    print(e)\n"), tmp_path)
    phase, missing = out.splitlines()
    assert float(phase) == pytest.approx(_carlson_by_hand_deg(), abs=1e-9)
    assert "fotools-isodamped[widgets]" in missing
    build_file = Path(run_python(python, "import fotools, pathlib; print(pathlib.Path("
                                 "fotools.__file__).with_name('_build.json'))", tmp_path).strip())
    assert json.loads(build_file.read_text()) == {"version": book["version"],
                                                  "build": book["build"]}
    build_file.write_text(json.dumps({"version": book["version"], "build": "0" * 64}))
    cell = nbformat.read(html / "book" / "explorers.ipynb", as_version=4).cells[0]
    assert "fotools-install" in cell.metadata["tags"]
    (tmp_path / "cell.py").write_text(cell.source)
    ours = f"fotools {book['version']} (build {book['build'][:12]})"
    said = run_python(python, "exec(open('cell.py').read())", tmp_path)
    assert said == (f"replacing fotools {book['version']} (build 000000000000) with {ours}, "
                    "the one this notebook was made with\n")
    assert run_python(python, "exec(open('cell.py').read())", tmp_path) == \
        f"{ours} is installed: nothing to do\n"
    out = run_python(python, ("import fotools\n"
                              "w = fotools.widgets.CarlsonExplorer(q=0.5, n=2)\n"
                              "print(w.q, w.n, *w.band())"), tmp_path)
    q, n, lo, hi = out.split()
    assert (float(q), int(n)) == (0.5, 2) and 0 < float(lo) < 1 < float(hi)
