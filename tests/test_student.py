"""The student edition (tools/student.py, ``make student``).

* No solution text and no solution output leaks into the student notebooks:
  every line of every solution block of the sources (that does not also occur
  outside the solutions) is absent, and the notebooks carry no outputs.
* Every exercise is kept, with an answer cell calling ``fo.paper.exercises.check``.
* Every student notebook, taken from the zip a lecturer hands out, executes top
  to bottom with nbclient with the answer cells left empty, and the only
  exception raised is ``NotAnsweredError`` ("not answered yet"), once per
  answer cell (the cells are tagged ``raises-exception``, see tools/student.py).
  These runs are the session's one fresh-kernel run of each chapter (the
  ``fresh_runs`` fixture of conftest, in parallel), which tests/test_notebooks.py
  also compares with the book's outputs.
"""

from __future__ import annotations

import re
import zipfile
from pathlib import Path

import nbformat
import pytest
from conftest import load_script

ROOT = Path(__file__).resolve().parents[1]


student = load_script(ROOT / "tools" / "student.py")
CHAPTERS = student.student_chapters()


@pytest.fixture(scope="module")
def edition(student_edition):
    """The session's edition: (out dir, notebooks, folder the zip was extracted to)."""
    return student_edition


def _solution_lines(md: Path) -> list[str]:
    """Distinctive lines of the solution blocks: not fences, not in the rest of the source."""
    text = md.read_text()
    blocks = student.solution_blocks(text)
    rest = text
    for _, body in blocks:
        rest = rest.replace(body, "")
    outside = {ln.strip() for ln in rest.splitlines()}
    lines = []
    for _, body in blocks:
        for ln in body.splitlines():
            s = ln.strip()
            if len(s) >= 8 and s not in outside and not re.fullmatch(r"[`:~-]+.*", s):
                lines.append(s)
    return lines


def _labels(md: Path) -> list[str]:
    return re.findall(r"^:label:\s*(ex-[\w-]+)", md.read_text(), flags=re.M)


def test_every_notebook_chapter_gets_a_student_notebook(edition):
    out, notebooks, _ = edition
    assert [p.stem for p in notebooks] == [md.stem for md in CHAPTERS]
    assert "lecturer" not in {p.stem for p in notebooks}
    for p in notebooks:
        nb = nbformat.read(p, as_version=4)
        nbformat.validate(nb)
        assert nb.metadata["kernelspec"]["name"] == "python3"


@pytest.mark.parametrize("md", CHAPTERS, ids=lambda p: p.stem)
def test_no_solution_text_or_output_leaks(edition, md):
    out, _, _ = edition
    nb = nbformat.read(out / f"{md.stem}.ipynb", as_version=4)
    text = "\n".join(c.source for c in nb.cells)
    assert "{solution" not in text and "solution-end" not in text
    leaked = [ln for ln in _solution_lines(md) if ln in text]
    assert not leaked, f"solution lines in the student notebook: {leaked[:5]}"
    for c in nb.cells:
        if c.cell_type == "code":
            assert c.outputs == [] and c.execution_count is None


@pytest.mark.parametrize("md", CHAPTERS, ids=lambda p: p.stem)
def test_every_exercise_has_an_answer_cell(edition, md, site_html):
    out, _, _ = edition
    labels = student.book_data(site_html.parent)["labels"]
    nb = nbformat.read(out / f"{md.stem}.ipynb", as_version=4)
    answers = [c for c in nb.cells if c.cell_type == "code"
               and "fo.paper.exercises.check(" in c.source]
    assert [re.search(r'check\("([^"]+)"', c.source).group(1) for c in answers] == _labels(md)
    for c in answers:
        assert c.source.startswith("answer = None  # your answer here") or \
            c.source.startswith("import fotools as fo\nanswer = None  # your answer here")
        assert student.ANSWER_TAG in c.metadata["tags"]
    text = "\n".join(c.source for c in nb.cells)
    for label in _labels(md):  # under its number in the book: "#### Exercise 2.1"
        number = labels[label][3]
        assert re.match(r"^\d+\.\d+$", number), (label, number)
        assert re.search(rf"^#### Exercise {re.escape(number)}$", text, flags=re.M), label


def test_solution_blocks_are_found_in_a_sample():
    sample = "a\n```{solution-start} ex-x-1\n:class: dropdown\n```\nsecret line here\n" \
             "```{solution-end}\n```\nb\n"
    blocks = student.solution_blocks(sample)
    assert blocks == [("ex-x-1", ":class: dropdown\n```\nsecret line here")]


def test_zip_holds_notebooks_readme_and_the_library(edition):
    out, notebooks, unpacked = edition
    for p in notebooks:
        assert (unpacked / p.name).read_bytes() == p.read_bytes()
    for name in ("README.md", "requirements.txt", "constraints.txt"):
        assert (unpacked / name).exists(), name
    (wheel,) = unpacked.glob("fotools_isodamped-*-py3-none-any.whl")
    with zipfile.ZipFile(wheel) as w:
        assert "fotools/paper/exercises/__init__.py" in w.namelist()
    # the README's install step installs that wheel (with the explorers) and JupyterLab
    assert f"./{wheel.name}[widgets]" in (unpacked / "requirements.txt").read_text()
    assert "pip install -r requirements.txt" in (unpacked / "README.md").read_text()
    assert not list(unpacked.rglob("__pycache__"))


@pytest.mark.book  # executes every chapter: deselect with -m "not book" for a quick run
@pytest.mark.parametrize("md", CHAPTERS, ids=lambda p: p.stem)
def test_student_notebook_runs_raising_only_not_answered(student_runs, md):
    nb, _, error = student_runs[md.relative_to(ROOT).with_suffix("").as_posix()]
    assert nb is not None and not error, error
    for c in nb.cells:
        if c.cell_type != "code":
            continue
        errors = [o for o in c.outputs if o.output_type == "error"]
        if "fo.paper.exercises.check(" in c.source:
            assert [e.ename for e in errors] == ["NotAnsweredError"], c.source
            assert "not answered yet" in errors[0].evalue
        else:
            assert not errors, f"{c.source[:200]!r} raised {[e.ename for e in errors]}"
