"""A reader's installs, each in a fresh virtual environment (marker ``venv``, slow; one
per purpose), from the built site served on 127.0.0.1 (issue 14):

* the wheel alone installs from the registry what it declares, imports and computes
  (Carlson's iteration against a hand-written one), and with ``[widgets]`` builds an
  explorer;
* a notebook downloaded from the served site, in an empty folder with a bare kernel,
  installs fotools from its first cell, and a second notebook finds it installed.

The student zip's venv and its chapter runs: tests/test_anywhere.py (``fresh_runs``).
These need only the book, so they run beside that chain in the other test process.
"""

from __future__ import annotations

import cmath
import math
import shutil
import sys
import urllib.request
from pathlib import Path

import nbformat
import pytest
from conftest import (
    _free_port,
    http_server,
    make_venv,
    pip_install,
    run_python,
    write_kernelspec,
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
def test_the_wheel_alone_installs_and_computes_then_the_extra_builds_an_explorer(
        tmp_path, served_site, book):
    url, _ = served_site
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
    pip_install(python, f"fotools-isodamped[widgets] @ {wheel_url}")
    out = run_python(python, ("import fotools\n"
                        "w = fotools.widgets.CarlsonExplorer(q=0.5, n=2)\n"
                        "print(w.q, w.n, *w.band())"), tmp_path)
    q, n, lo, hi = out.split()
    assert (float(q), int(n)) == (0.5, 2) and 0 < float(lo) < 1 < float(hi)


def _kernel(tmp_path: Path, python: Path, monkeypatch) -> str:
    """A kernelspec for ``python`` (found through JUPYTER_PATH); return its name."""
    monkeypatch.setenv("JUPYTER_PATH", str(tmp_path / "jupyter"))
    monkeypatch.delenv("PYTHONPATH", raising=False)
    return write_kernelspec(tmp_path / "jupyter", python, "fotools-fresh")


def _execute(nb: nbformat.NotebookNode, kernel: str, cwd: Path) -> nbformat.NotebookNode:
    from nbclient import NotebookClient

    NotebookClient(nb, timeout=300, kernel_name=kernel,
                   resources={"metadata": {"path": str(cwd)}}).execute()
    return nb


def _errors(nb) -> list:
    return [o for c in nb.cells if c.cell_type == "code" for o in c.outputs
            if o.output_type == "error"]


@pytest.mark.book
@pytest.mark.venv
def test_a_downloaded_notebook_sets_itself_up_in_a_bare_venv(tmp_path, served_site,
                                                             monkeypatch, book):
    """A notebook downloaded from the served site, in an empty folder, with a bare kernel.

    Its first cell installs fotools (with the explorers) from the site's wheel, its
    imports then resolve, and the library computes; a second notebook finds fotools
    installed. Only these cells run: the chapters themselves run twice in a test
    session, in the build and in ``fresh_runs`` (issue 20).
    """
    url, _ = served_site
    python = make_venv(tmp_path / "venv")
    pip_install(python, "ipykernel")  # a bare Jupyter kernel: fotools comes from the first cell
    kernel = _kernel(tmp_path, python, monkeypatch)
    work = tmp_path / "empty"
    work.mkdir()
    probe = nbformat.v4.new_code_cell(
        "import cmath, math\n"
        "H = fo.carlson(0.5, 2)\n"
        "print(repr(math.degrees(cmath.phase(complex(H(1j))))), fo.widgets.CarlsonExplorer)")
    for docname in ("book/dead_time", "book/carlson"):
        path = work / f"{Path(docname).name}.ipynb"
        urllib.request.urlretrieve(f"{url}{docname}.ipynb", path)
        full = nbformat.read(path, as_version=4)
        code = [c for c in full.cells if c.cell_type == "code"]
        assert "fotools-install" in code[0].metadata.get("tags", [])
        nb = nbformat.v4.new_notebook(cells=[code[0], code[1], probe],
                                      metadata=full.metadata)  # install, imports, probe
        _execute(nb, kernel, work)
        assert _errors(nb) == [], (docname, _errors(nb)[:1])
        first = "".join(o.get("text", "") for o in nb.cells[0].outputs)
        if docname == "book/dead_time":
            assert first == (f"installing fotools {book['version']} from the wheel on "
                             f"{url}_downloads/{book['wheel']}\n")
        else:
            assert first == f"fotools {book['version']} is installed: nothing to do\n"
        shown = "".join(o.get("text", "") for o in nb.cells[2].outputs).split()
        assert float(shown[0]) == pytest.approx(_carlson_by_hand_deg(), abs=1e-9)
        assert "CarlsonExplorer" in shown[-1]
