"""The content-addressed execution cache of the book (tools/execute.py).

The cache must never serve a stale output. Its key covers the library
(``src/fotools``), the pins and the chapter's own code cells; the lecturer's page
also depends on the exercise labels of every chapter.

The quick tests check the keys on a temporary copy of the repository's inputs.
The ``book`` tests build a small book of two chapters in a temporary copy of the
repository's tools, with ``MPLBACKEND=Agg`` in the environment throughout (issue 15):

* the first build executes both chapters, and a figure label resolves (``-W``);
* a changed library constant re-executes both, and the page shows the new number;
* a changed code cell in one chapter re-executes that chapter only;
* a changed sentence re-executes nothing, and the page shows the new sentence;
* a plain ``jupyter-book build`` that executes the chapters itself (myst-nb's
  ``force`` mode, no pre-step) still shows the figure.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import chapter_code_cells, chapter_of, load_script

ROOT = Path(__file__).resolve().parents[1]
ex = load_script(ROOT / "tools" / "execute.py")


def _copy_inputs(dest: Path) -> Path:
    """The parts of the repository that the keys read: src/fotools, the pins, the book."""
    shutil.copytree(ROOT / "src" / "fotools", dest / "src" / "fotools",
                    ignore=shutil.ignore_patterns("__pycache__"))
    for name in ("requirements.txt", "constraints.txt", "_config.yml", "_toc.yml"):
        shutil.copy(ROOT / name, dest / name)
    shutil.copytree(ROOT / "book", dest / "book", ignore=shutil.ignore_patterns("_ext"))
    # the kernels' figure check is part of the environment key
    (dest / "book" / "_ext").mkdir()
    shutil.copy(ROOT / "book" / "_ext" / "fotools_figures.py", dest / "book" / "_ext")
    return dest


def test_the_environment_key_follows_the_library_and_the_pins(tmp_path):
    repo = _copy_inputs(tmp_path)
    key = ex.env_key(repo)
    assert key == ex.env_key(ROOT)  # the same bytes, the same key
    init = repo / "src" / "fotools" / "__init__.py"
    init.write_text(init.read_text() + "\n_PROBE = 1\n")
    changed = ex.env_key(repo)
    assert changed != key
    (repo / "constraints.txt").write_text((repo / "constraints.txt").read_text() + "\n# x\n")
    assert ex.env_key(repo) not in (key, changed)
    assert ex.cache_dir(repo, base=tmp_path / "c").parent == tmp_path / "c"
    # a chapter's text is not part of it; bytecode is not either
    (repo / "book" / "carlson.md").write_text("changed")
    (repo / "src" / "fotools" / "__pycache__").mkdir()
    (repo / "src" / "fotools" / "__pycache__" / "x.pyc").write_bytes(b"\0")
    assert ex.env_key(repo) == ex.env_key(repo)


def test_a_chapters_key_follows_its_code_not_its_prose(tmp_path):
    repo = _copy_inputs(tmp_path)
    md = repo / "book" / "routh.md"
    key = ex.chapter_key(md, repo)
    text = md.read_text()
    md.write_text(text.replace("\n# ", "\n# A changed title: ", 1))
    assert ex.chapter_key(md, repo) == key  # prose: the cached outputs still hold
    md.write_text(text.replace("```{code-cell} ipython3\n", "```{code-cell} ipython3\n# x\n", 1))
    assert ex.chapter_key(md, repo) != key  # code: executed again
    md.write_text(text)
    init = repo / "src" / "fotools" / "__init__.py"
    init.write_text(init.read_text() + "\n_PROBE = 1\n")
    assert ex.chapter_key(md, repo) != key  # the library: executed again


def test_the_lecturers_key_follows_every_chapters_exercise_labels(tmp_path):
    repo = _copy_inputs(tmp_path)
    lecturer, routh = repo / "book" / "lecturer.md", repo / "book" / "routh.md"
    keys = ex.chapter_key(lecturer, repo), ex.chapter_key(routh, repo)
    routh.write_text(routh.read_text() + "\n```{exercise}\n:label: ex-routh-99\nNew.\n```\n")
    assert ex.chapter_key(lecturer, repo) != keys[0]  # it lists the printed labels
    assert ex.chapter_key(routh, repo) == keys[1]  # a new exercise in prose only


def test_the_book_reads_its_chapters_like_sphinx_and_they_are_all_found():
    names = [ex.docname(md) for md in ex.chapters()]
    assert "book/dead_time" in names and "book/api" not in names  # api.md is a plain page
    nb = ex.read_notebook(ROOT / "book" / "routh.md")
    assert nb.metadata["kernelspec"]["name"] == "python3"
    assert any(c.cell_type == "code" for c in nb.cells)
    assert ex.executed_notebook("book/routh", ROOT / "_build") == \
        ROOT / "_build" / "jupyter_execute" / "book" / "routh.ipynb"


# ---- a small book, built for real ---------------------------------------------------------

CONFIG = """\
title: probe
only_build_toc_files: true
exclude_patterns: [_build, src, tools, "**/.ipynb_checkpoints"]
execute:
  execute_notebooks: cache
  timeout: 120
  allow_errors: false
sphinx:
  local_extensions:
    fotools_execute: book/_ext
  config:
    nb_execution_raise_on_error: true
    # every figure's output carries the figure check's record, as in _config.yml
    suppress_warnings: ["mystnb.unknown_mime_type"]
"""

TOC = """\
format: jb-book
root: book/index
chapters:
  - file: book/a
  - file: book/b
"""

HEADER = """\
---
jupytext:
  text_representation:
    extension: .md
    format_name: myst
    format_version: 0.13
kernelspec:
  display_name: Python 3
  language: python
  name: python3
---
"""

CHAPTER_A = HEADER + """
# A

The probe constant is {glue:text}`probe:.3f`.

```{code-cell} ipython3
import fotools as fo
from fotools.paper.book import glue

glue("probe", fo._PROBE)
```
"""

CHAPTER_B = HEADER + """
# B

{numref}`fig-probe` is a line.

```{code-cell} ipython3
---
mystnb:
  figure:
    caption: A line.
    name: fig-probe
---
import matplotlib.pyplot as plt

plt.plot([0, 1], [0, 1]);
plt.xlabel("t (s)"); plt.ylabel("y");
```
"""


@pytest.fixture
def probe_book(tmp_path):
    """A two-chapter book beside a copy of the repository's tools and library."""
    repo = tmp_path / "repo"
    (repo / "book" / "_ext").mkdir(parents=True)
    for ext in ("fotools_execute.py", "fotools_figures.py"):  # the kernels load the check
        shutil.copy(ROOT / "book" / "_ext" / ext, repo / "book" / "_ext")
    shutil.copytree(ROOT / "tools", repo / "tools",
                    ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "src" / "fotools", repo / "src" / "fotools",
                    ignore=shutil.ignore_patterns("__pycache__"))
    for name in ("requirements.txt", "constraints.txt", "package-lock.json"):
        shutil.copy(ROOT / name, repo / name)
    (repo / "_config.yml").write_text(CONFIG)
    (repo / "_toc.yml").write_text(TOC)
    (repo / "book" / "index.md").write_text("# Probe\n\nTwo chapters.\n")
    (repo / "book" / "a.md").write_text(CHAPTER_A)
    (repo / "book" / "b.md").write_text(CHAPTER_B)
    _set_probe(repo, 1.25)
    (repo / "node_modules").mkdir()  # no npm for this book: its pages load nothing
    (repo / "node_modules" / ".package-lock.json").write_text("{}")
    return repo


def _set_probe(repo: Path, value: float):
    init = repo / "src" / "fotools" / "__init__.py"
    text = re.sub(r"\n_PROBE = .*\n", "\n", init.read_text())
    init.write_text(text + f"\n_PROBE = {value!r}\n")


def _agg_env(repo: Path) -> dict:
    # the kernels import the copy of the library, as a reader's would import theirs
    return {"MPLBACKEND": "Agg",
            "PYTHONPATH": os.pathsep.join([str(repo / "src"), os.environ.get("PYTHONPATH", "")])}


def _build(repo: Path, monkeypatch):
    for k, v in _agg_env(repo).items():
        monkeypatch.setenv(k, v)
    mod = load_script(repo / "tools" / "build_book.py")
    proc = mod.build(root=repo, cache_base=repo / "_build" / ".jupyter_cache")
    log = proc.stdout + proc.stderr
    assert proc.returncode == 0, log[-4000:]
    warnings = [ln for ln in log.splitlines()  # the kernel's TCP notice is not the book's
                if "WARNING" in ln and not ln.startswith("[IPKernelApp]")]
    assert not warnings, log[-4000:]
    status = {o.docname: o.status for o in proc.execution.outcomes}
    return status, log


def _page(repo: Path, name: str) -> str:
    return (repo / "_build" / "html" / "book" / f"{name}.html").read_text()


def _shown(html: str) -> str:
    """The sentence of chapter A as the page shows it, glued number included."""
    m = re.search(r"The probe (\w+) is <span[^>]*>([^<]*)</span>", html)
    assert m, "the glued sentence is missing"
    return f"The probe {m[1]} is {m[2]}"


@pytest.mark.book
def test_the_cache_never_serves_a_stale_output(probe_book, monkeypatch):
    repo = probe_book
    status, log = _build(repo, monkeypatch)
    assert status == {"book/a": "executed", "book/b": "executed"}
    assert "Executing notebook" not in log  # Sphinx took both from the cache
    assert _shown(_page(repo, "a")) == "The probe constant is 1.250"
    page_b = _page(repo, "b")
    assert 'id="fig-probe"' in page_b and "<img" in page_b  # Agg did not hide the figure

    _set_probe(repo, 2.5)  # a library constant changes: every chapter runs again
    status, _ = _build(repo, monkeypatch)
    assert status == {"book/a": "executed", "book/b": "executed"}
    assert _shown(_page(repo, "a")) == "The probe constant is 2.500"

    b = repo / "book" / "b.md"  # one chapter's code changes: only it runs again
    b.write_text(b.read_text().replace("plt.plot([0, 1], [0, 1]);", "plt.plot([0, 1], [1, 0]);"))
    status, _ = _build(repo, monkeypatch)
    assert status == {"book/a": "cached", "book/b": "executed"}

    a = repo / "book" / "a.md"  # one chapter's prose changes: nothing runs, the page follows
    a.write_text(a.read_text().replace("The probe constant is", "The probe value is"))
    status, _ = _build(repo, monkeypatch)
    assert status == {"book/a": "cached", "book/b": "cached"}
    assert _shown(_page(repo, "a")) == "The probe value is 2.500"


@pytest.mark.book
def test_a_plain_jupyter_book_build_with_agg_shows_the_figures(probe_book, tmp_path):
    """No pre-step: myst-nb executes the chapters itself; the extension forces inline."""
    repo = probe_book
    env = {**os.environ, **_agg_env(repo), "FOTOOLS_EXECUTE_MODE": "force"}
    jb = Path(sys.executable).with_name("jupyter-book")
    proc = subprocess.run([str(jb), "build", str(repo), "-W", "--keep-going",
                           "--path-output", str(tmp_path / "out")],
                          cwd=repo, env=env, capture_output=True, text=True)
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-4000:]
    page = (tmp_path / "out" / "_build" / "html" / "book" / "b.html").read_text()
    assert 'id="fig-probe"' in page and "<img" in page
    assert _shown((tmp_path / "out" / "_build" / "html" / "book" / "a.html").read_text()) == \
        "The probe constant is 1.250"


def test_the_execution_count_knows_a_chapter_by_its_code_cells():
    """conftest counts chapter executions (at most 2 a session): a chapter's notebook, or
    the converter's version of it (code cells copied as they are) with answer cells in
    place of 40 % of its cells, is
    that chapter; a notebook of a few of its cells (JupyterLab's two explorers) is none."""
    import jupytext

    chapters = chapter_code_cells()
    for md in ex.chapters(ROOT):
        nb = jupytext.read(md)
        assert chapter_of(nb, chapters) == ex.docname(md, ROOT)
        code = [c for c in nb.cells if c.cell_type == "code"]
        for c in code[len(code) - len(code) * 2 // 5:]:  # a student edition: 40 % answers
            c.source = "# your answer here"
        assert chapter_of(nb, chapters) == ex.docname(md, ROOT)
    nb = jupytext.read(ROOT / "book" / "explorers.md")
    nb.cells = [c for c in nb.cells if c.cell_type == "code"
                and ("CarlsonExplorer(" in c.source or "LoopExplorer(fo.dc_motor()" in c.source)]
    assert len(nb.cells) == 2 and chapter_of(nb, chapters) is None


def test_every_notebook_execution_is_counted(monkeypatch):
    """conftest wraps NotebookClient when nbclient is first imported: an execution is
    counted before it starts (here it stops at once, on a kernel that does not exist)."""
    import conftest
    import nbclient
    import nbformat
    from jupyter_client.kernelspec import NoSuchKernel

    monkeypatch.setattr(conftest, "chapter_code_cells", dict)
    monkeypatch.setattr(conftest, "chapter_of", lambda nb, chapters: "probe/chapter")
    monkeypatch.setitem(conftest._EXECUTIONS, "probe/chapter", 0)
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("1 + 1")])
    with pytest.raises(NoSuchKernel):
        nbclient.NotebookClient(nb, kernel_name="fotools-no-such-kernel").execute()
    assert conftest._EXECUTIONS["probe/chapter"] == 1


def _ask_once(shared, log, out, ready):
    """One 'xdist worker' of the test below: ask for the shared value after ``ready``."""
    import os
    import time

    from conftest import once_per_run

    class Factory:  # the worker's tmp_path_factory: its base is under the run's folder
        def getbasetemp(self):
            return shared / f"popen-gw{os.getpid()}"

    def compute():
        with open(log, "a") as f:
            f.write(f"{os.getpid()}\n")
        time.sleep(0.5)  # long enough for the other process to be waiting on the lock
        return {"pid": os.getpid(), "value": [1.5, 2.5]}

    ready.wait()
    os.environ["PYTEST_XDIST_WORKER"] = "gw"
    out.put(once_per_run(Factory(), "probe", compute))


def test_a_session_value_is_computed_once_for_both_test_processes(tmp_path):
    """``make test`` runs two pytest processes (conftest ``once_per_run``): two processes
    that ask for the book at the same moment get one build, the first's, and the second
    waits for it instead of building again."""
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    log, out, ready = tmp_path / "computed", ctx.Queue(), ctx.Event()
    procs = [ctx.Process(target=_ask_once, args=(tmp_path, log, out, ready)) for _ in range(2)]
    for p in procs:
        p.start()
    ready.set()
    results = [out.get(timeout=60) for _ in procs]
    for p in procs:
        p.join(timeout=60)
        assert p.exitcode == 0
    computed = log.read_text().split()
    assert len(computed) == 1  # one process computed
    assert results[0] == results[1] == {"pid": int(computed[0]), "value": [1.5, 2.5]}
