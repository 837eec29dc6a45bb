"""Every chapter of ``_toc.yml`` runs top to bottom in a fresh kernel, outside the book build.

This is what a reader does who downloads a chapter's notebook and runs it with
only ``requirements.txt`` installed: the MyST source is converted with jupytext
into a temporary ``.ipynb`` and executed with nbclient, working directory
``book/``, solutions included; a solution cell that ends in
``fo.exercises.check(...)`` must show a passed check. One test per chapter, each bounded by a
120 s wall-clock limit (and 120 s per cell). Marked ``book`` so that
``pytest -m "not book"`` leaves it out.
"""

from __future__ import annotations

import signal
import time
from pathlib import Path

import jupytext
import nbformat
import pytest
from conftest import load_script
from nbclient import NotebookClient

pytestmark = pytest.mark.book

ROOT = Path(__file__).resolve().parents[1]
LIMIT_S = 120


_student = load_script(ROOT / "tools" / "student.py")
PAGES = _student.toc_chapters()


class _WallClock(Exception):
    pass


def _alarm(signum, frame):
    raise _WallClock(f"chapter did not finish within {LIMIT_S} s")


@pytest.mark.parametrize("md", PAGES, ids=lambda p: p.stem)
def test_chapter_runs_in_a_fresh_kernel(md, tmp_path):
    if not _student.is_notebook(md):
        pytest.skip(f"{md.name} is a plain page (no kernelspec), nothing to execute")
    nb = jupytext.read(md)
    path = tmp_path / f"{md.stem}.ipynb"
    nbformat.write(nb, path)
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(nb, timeout=LIMIT_S, kernel_name="python3", allow_errors=False,
                            resources={"metadata": {"path": str(ROOT / "book")}})
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(LIMIT_S)
    start = time.perf_counter()
    try:
        client.execute()
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    elapsed = time.perf_counter() - start
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
              if o.output_type == "error"]
    assert not errors, [f"{e.ename}: {e.evalue}" for e in errors]
    if md.stem != "lecturer":  # the lecturer's page shows a wrong answer on purpose
        _worked_checks_pass(nb)
    print(f"{md.stem}: executed in {elapsed:.1f} s")


def _worked_checks_pass(nb):
    """A solution cell ending in fo.exercises.check(...) must show a passed check."""
    for c in nb.cells:
        lines = c.source.strip().splitlines() if c.cell_type == "code" else []
        if not lines or not lines[-1].startswith("fo.exercises.check("):
            continue
        shown = [o["data"].get("text/plain", "") for o in c.outputs
                 if o.output_type == "execute_result"]
        assert shown and ": correct." in shown[0], f"worked solution fails its check: {shown}"
