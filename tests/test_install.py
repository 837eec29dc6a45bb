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


@pytest.mark.book
@pytest.mark.venv
def test_binder_builds_in_a_bare_python_and_opens_a_generated_notebook(tmp_path, build_dir,
                                                                      book):
    """What repo2docker does on the published branch, in a fresh venv (a bare Python 3.11
    image): ``pip install -r binder/requirements.txt``, then ``binder/postBuild``; then
    its Jupyter server serves a generated notebook, whose first cell finds its own build
    installed, and the chapter's imports and an explorer work."""
    import json as _json
    import os
    import subprocess
    import time
    import urllib.error
    import urllib.request

    branch = tmp_path / "branch"
    nbconv.publish_tree(build_dir, branch)
    python = make_venv(tmp_path / "venv")
    pip_install(python, "-r", "binder/requirements.txt", cwd=branch)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "MPLBACKEND")}
    env["PATH"] = f"{python.parent}{os.pathsep}{env['PATH']}"  # repo2docker's pip is the venv's
    proc = subprocess.run(["bash", "binder/postBuild"], cwd=branch, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    check = subprocess.run([str(python), "-m", "pip", "check"], capture_output=True, text=True)
    assert check.returncode == 0, check.stdout
    port = _free_port()
    server = subprocess.Popen(
        [str(python.parent / "jupyter"), "server", "--no-browser", "--ip=127.0.0.1",
         f"--port={port}", "--IdentityProvider.token=t", f"--ServerApp.root_dir={branch}",
         "--allow-root"],  # CI runs as root
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        url = f"http://127.0.0.1:{port}/api/contents/book/carlson.ipynb?token=t"
        deadline = time.monotonic() + 120
        while True:  # until the server answers (or gives up)
            try:
                with urllib.request.urlopen(url, timeout=5) as r:
                    served = _json.loads(r.read())
                break
            except (urllib.error.URLError, ConnectionError):
                assert server.poll() is None and time.monotonic() < deadline, "no server"
                time.sleep(0.2)
        lab = f"http://127.0.0.1:{port}/lab/tree/book/carlson.ipynb?token=t"  # Binder's urlpath
        with urllib.request.urlopen(lab, timeout=30) as r:
            assert r.status == 200 and b"JupyterLab" in r.read()
    finally:
        server.terminate()
        server.wait(timeout=30)
    assert served["type"] == "notebook"
    cells = served["content"]["cells"]
    assert "fotools-install" in cells[0]["metadata"]["tags"]
    (tmp_path / "cell.py").write_text(cells[0]["source"])
    out = run_python(python, "exec(open('cell.py').read())\nimport fotools as fo\n"
                     "print(type(fo.widgets.CarlsonExplorer(q=0.5, n=2)).__name__)", tmp_path)
    assert out.splitlines() == [
        f"fotools {book['version']} (build {book['build'][:12]}) is installed: nothing to do",
        "CarlsonExplorer"]
