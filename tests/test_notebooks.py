"""Every chapter of ``_toc.yml`` runs top to bottom, in the build and in a fresh kernel.

The checks on a chapter's outputs read the executed notebooks of the session's
book build (``built_site``: ``_build/jupyter_execute``), so no chapter is executed
again for them:

* no cell shows an error, and a solution cell that ends in
  ``fo.paper.exercises.check(...)`` shows a passed check;
* the notebook a reader downloads (the MyST source converted with jupytext) has
  exactly the code cells the build executed.

Execution itself is tested outside the build, in fresh kernels (conftest's
``all_fresh_runs``: the student kit's notebook at the book's pins, or the downloaded
notebook where the kit leaves the chapter out, all in parallel): it finishes without error, and
every glued number and every figure it shares with the book is identical to the
build's. So the parallel, cached build shows what a serial fresh execution shows.
Marked ``book`` so that ``pytest -m "not book"`` leaves it out.
"""

from __future__ import annotations

from pathlib import Path

import jupytext
import pytest
from conftest import executed_notebooks, figure_hashes, glue_values, load_script

pytestmark = pytest.mark.book

ROOT = Path(__file__).resolve().parents[1]
_execute = load_script(ROOT / "tools" / "execute.py")
PAGES = _execute.chapters(ROOT)


def _name(md: Path) -> str:
    return _execute.docname(md, ROOT)


@pytest.fixture(scope="module")
def built(built_site):
    proc, html = built_site
    assert proc.returncode == 0, "the book must build:\n" + (proc.stdout + proc.stderr)[-3000:]
    return html, executed_notebooks(html)


def _code(nb):
    return [c for c in nb.cells if c.cell_type == "code"]


@pytest.mark.parametrize("md", PAGES, ids=lambda p: p.stem)
def test_chapter_ran_without_error_in_the_build(built, md):
    _, notebooks = built
    nb = notebooks[_name(md)]
    errors = [o for c in _code(nb) for o in c.get("outputs", []) if o.output_type == "error"
              and "raises-exception" not in c.metadata.get("tags", [])]
    assert not errors, [f"{e.ename}: {e.evalue}" for e in errors]
    assert all(c.get("execution_count") for c in _code(nb)), "a code cell was not executed"
    if md.stem != "lecturer":  # the lecturer's page shows a wrong answer on purpose
        _worked_checks_pass(nb)


@pytest.mark.parametrize("md", PAGES, ids=lambda p: p.stem)
def test_the_downloaded_notebook_has_the_cells_the_build_ran(built, md):
    _, notebooks = built
    downloaded = [c.source.strip() for c in _code(jupytext.read(md))]
    assert downloaded == [c.source.strip() for c in _code(notebooks[_name(md)])]


@pytest.mark.parametrize("md", PAGES, ids=lambda p: p.stem)
def test_a_fresh_kernel_shows_the_books_numbers_and_figures(built, student_runs, fresh_runs,
                                                            md):
    html, notebooks = built
    name = _name(md)
    # the student kit's run, at the book's pins (its README's constraints); the lecturer's
    # notes, which the kit leaves out, as downloaded (their numbers are counts)
    fresh, seconds, error = student_runs.get(name) or fresh_runs[name]
    assert fresh is not None and not error, error
    book_nb = notebooks[name]
    book_glue = glue_values(book_nb, html.parent / "jupyter_execute" / f"{name}.glue.json")
    fresh_glue = glue_values(fresh)
    shared = sorted(set(book_glue) & set(fresh_glue))
    assert len(shared) >= 0.5 * len(book_glue), "too few glued values to compare"
    assert {k: fresh_glue[k] for k in shared} == {k: book_glue[k] for k in shared}
    # figures: the cells of the fresh run whose source is a cell of the book, in order
    book_cells = _code(book_nb)
    i, compared = 0, 0
    for cell in _code(fresh):
        j = next((j for j in range(i, len(book_cells))
                  if book_cells[j].source.strip() == cell.source.strip()), None)
        if j is None:
            continue  # an answer cell of the student edition
        assert figure_hashes(cell) == figure_hashes(book_cells[j]), cell.source[:200]
        compared += len(figure_hashes(cell))
        i = j + 1
    print(f"{name}: fresh run {seconds:.1f} s, {len(shared)} glued values and "
          f"{compared} figures identical to the book's")


def _worked_checks_pass(nb):
    """A solution cell ending in fo.paper.exercises.check(...) must show a passed check."""
    for c in _code(nb):
        lines = c.source.strip().splitlines()
        if not lines or not lines[-1].startswith("fo.paper.exercises.check("):
            continue
        shown = [o["data"].get("text/plain", "") for o in c.outputs
                 if o.output_type == "execute_result"]
        assert shown and ": correct." in shown[0], f"worked solution fails its check: {shown}"


@pytest.mark.parametrize("md", PAGES, ids=lambda p: p.stem)
def test_the_cells_hidden_on_the_page_stay_in_the_download_collapsed(site_html, md):
    """A cell tagged remove-input (the glue that hands numbers to the prose, a table's
    formatting) is off the page, but the downloaded notebook keeps it, folded
    (JupyterLab's ``source_hidden``), with its outputs: it runs, and a reader can open it."""
    import nbformat

    hidden = [c for c in _code(jupytext.read(md)) if "remove-input" in c.metadata.get("tags", [])]
    if not hidden:
        pytest.skip(f"{md.name} hides no cell")
    downloaded = nbformat.read(site_html / f"{_name(md)}.ipynb", as_version=4)
    by_source = {c.source.strip(): c for c in _code(downloaded)}
    for cell in hidden:
        got = by_source.get(cell.source.strip())
        assert got is not None, f"{md.name}: a hidden cell is missing from the download"
        assert got.metadata.get("jupyter", {}).get("source_hidden") is True, cell.source[:80]
        assert "remove-input" in got.metadata.get("tags", [])
        displays = [o for o in got.outputs if o.output_type in ("display_data", "execute_result")
                    and not any(k.startswith("application/papermill.record/") for k in o.data)]
        if cell.source.strip().splitlines()[-1].startswith(("Markdown(", "tf_math(", "Math(")):
            assert displays, f"{md.name}: the hidden cell's table or formula was dropped"
