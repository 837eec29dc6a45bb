"""Write the student edition of the book: ``make student``.

For every chapter in ``_toc.yml`` that is a notebook (except the lecturer's
notes), this writes ``_build/student/<chapter>.ipynb``. It is made by the same
converter as the book's downloadable notebooks (``tools/notebooks.py``, from the
executed chapter that ``make book`` left, so every glued number is filled in and
no raw MyST remains), with

* every sphinx-exercise solution block removed: its text, its code cells and
  so their outputs (the notebooks carry no outputs at all);
* each exercise kept, under a plain "Exercise N.M" heading, and followed by an
  answer cell::

      answer = None  # your answer here: <what, as which type>
      fo.paper.exercises.check("ex-carlson-1", answer)

and a zip, ``_build/student/fotools-student.zip``, that a lecturer can hand
out: the notebooks, a README, the fotools wheel and a ``requirements.txt``
(with ``constraints.txt``) that installs it with JupyterLab: the README's one
install step is ``pip install -r requirements.txt``.

Design of the empty answers: ``fotools.paper.exercises.check`` raises
``NotAnsweredError("not answered yet")`` while the answer is ``None``. Each
answer cell is tagged ``raises-exception``, so a notebook runner (nbclient,
nbconvert, jupyter-book) executes the whole notebook top to bottom with the
answers left empty, and the only exception it records is that one
(tests/test_student.py asserts exactly this). In JupyterLab, "Run All" stops
at the first empty answer cell, which marks where the student is; "Run
Selected Cell and All Below" continues past it.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import sys
import zipfile
from pathlib import Path

import nbformat
import yaml

ROOT = Path(__file__).resolve().parents[1]
BUILD = ROOT / "_build"
OUT = BUILD / "student"
EXCLUDE = {"book/lecturer"}  # never hand the lecturer's notes out
ANSWER_TAG = "raises-exception"

_FENCE = r"(?P<fence>`{3,}|:{3,})"
_SOL_START = re.compile(_FENCE + r"\{solution-start\}\s*(?P<label>\S+)?")
_SOL_END = re.compile(_FENCE + r"\{solution-end\}")
_SOL_PLAIN = re.compile(_FENCE + r"\{solution\}\s*(?P<label>\S+)?")


def toc_chapters(root: Path = ROOT) -> list[Path]:
    """The ``.md`` files of ``_toc.yml`` (root first, then the parts, in order)."""
    toc = yaml.safe_load((root / "_toc.yml").read_text())
    files = [toc["root"]]
    for part in toc.get("parts", []):
        files += [c["file"] for c in part.get("chapters", [])]
    return [root / f"{f}.md" for f in files if (root / f"{f}.md").exists()]


def is_notebook(md: Path) -> bool:
    """A MyST notebook: a jupytext header with a kernelspec."""
    head = md.read_text().split("\n---", 1)[0]
    return md.read_text().startswith("---") and "kernelspec:" in head


def student_chapters(root: Path = ROOT) -> list[Path]:
    """The chapters that get a student notebook."""
    return [md for md in toc_chapters(root)
            if is_notebook(md) and md.relative_to(root).with_suffix("").as_posix() not in EXCLUDE]


def solution_blocks(md_text: str) -> list[tuple[str, str]]:
    """(label, text) of every solution block in a chapter source, text between the markers."""
    blocks, label, body, fence = [], None, [], None
    for line in md_text.splitlines():
        if fence is None:
            m = _SOL_START.match(line) or _SOL_PLAIN.match(line)
            if m:
                label, body = m.group("label"), []
                fence = "gated" if _SOL_START.match(line) else m.group("fence")
            continue
        if (fence == "gated" and _SOL_END.match(line)) or line.strip() == fence:
            blocks.append((label, "\n".join(body)))
            fence = None
            continue
        body.append(line)
    return blocks


def _converter():
    """tools/notebooks.py, the converter the book's downloads use."""
    here = str(Path(__file__).resolve().parent)
    if here not in sys.path:
        sys.path.insert(0, here)
    import notebooks

    return notebooks


ZIP_NAME, LECTURER_ZIP = _converter().KITS["student"], _converter().KITS["lecturer"]
"""The kits' zip names: the converter's ``KITS``, which the book's ``{kit}`` role links."""


def book_data(build_dir: Path = BUILD) -> dict:
    """What the book build saved for the notebook converter (``<build>/notebooks/book.json``)."""
    path = Path(build_dir) / "notebooks" / "book.json"
    if not path.exists():
        raise FileNotFoundError(f"{path} is missing: the student edition is made from the "
                                "executed book, so build it first (make book)")
    return json.loads(path.read_text())


def _answer_cells(label: str | None, *, has_fo: bool) -> list:
    from fotools.paper import exercises

    if label in exercises.labels():
        ex = exercises.exercise(label)
        src = (("import fotools as fo\n" if not has_fo else "")
               + f"answer = None  # your answer here: {ex.what}, as {ex.expected_type}\n"
               f'fo.paper.exercises.check("{label}", answer)')
        return [nbformat.v4.new_code_cell(src, metadata={"tags": [ANSWER_TAG]})]
    return [nbformat.v4.new_markdown_cell(
                f"*Exercise {label} has no automatic check: work in the cell below and "
                "compare with the book's solution.*"),
            nbformat.v4.new_code_cell("# your work here")]


def student_notebook(docname: str, book: dict, build_dir: Path = BUILD, *,
                     install=None, kit: frozenset | None = None) -> nbformat.NotebookNode:
    """The student version of one chapter: the book's converter (tools/notebooks.py) on
    the executed chapter, without solutions and without outputs (module docstring).

    Its links go to the other notebooks of the kit (``kit``: their docnames; default every
    chapter but the lecturer's notes), which sit beside it in the zip, never to a site.
    """
    import dataclasses

    conv = _converter()
    nb, glue = conv.read_executed(book, build_dir, docname)
    has_fo = any(c.cell_type == "code" and "import fotools as fo" in c.source for c in nb.cells)
    kit = frozenset(book["executed"]) - EXCLUDE if kit is None else kit
    links = dataclasses.replace(conv.links_for(book, docname, None), notebooks=kit)
    return conv.convert(nb, links=links, install=install or conv.install_for(book, build_dir),
                        glue=glue, solutions=False, keep_outputs=False,
                        answer_cells=lambda label: _answer_cells(label, has_fo=has_fo))


def build(out: Path = OUT, root: Path = ROOT, build_dir: Path = BUILD) -> tuple[list[Path], Path]:
    """Write the student notebooks and the zip into ``out``; return (notebooks, zip)."""
    book = book_data(build_dir)
    out.mkdir(parents=True, exist_ok=True)
    install = _converter().install_for(book, build_dir)
    docnames = [md.relative_to(root).with_suffix("").as_posix() for md in student_chapters(root)]
    notebooks = []
    for docname in docnames:
        path = out / f"{Path(docname).name}.ipynb"
        nbformat.write(student_notebook(docname, book, build_dir, install=install,
                                        kit=frozenset(docnames)), path)
        notebooks.append(path)
    return notebooks, _write_kit(out, notebooks, book, root, build_dir, zip_name=ZIP_NAME,
                                 readme=_README)


def build_lecturer(out: Path, root: Path = ROOT,
                   build_dir: Path = BUILD) -> tuple[list[Path], Path]:
    """The lecturer's kit in ``out``: every chapter's notebook (the lecturer's notes too)
    with the solutions shown, unfolded, beside the same wheel, README and requirements as
    the student kit; return (notebooks, zip)."""
    import dataclasses

    conv = _converter()
    book = book_data(build_dir)
    out.mkdir(parents=True, exist_ok=True)
    install = conv.install_for(book, build_dir)
    docnames = [md.relative_to(root).with_suffix("").as_posix() for md in toc_chapters(root)
                if is_notebook(md)]
    notebooks = []
    for docname in docnames:
        nb, glue = conv.read_executed(book, build_dir, docname)
        links = dataclasses.replace(conv.links_for(book, docname, None),
                                    notebooks=frozenset(docnames))
        nb = conv.convert(nb, links=links, install=install, glue=glue, fold_solutions=False)
        target = out / f"{Path(docname).name}.ipynb"
        nbformat.write(nb, target)
        notebooks.append(target)
    return notebooks, _write_kit(out, notebooks, book, root, build_dir, zip_name=LECTURER_ZIP,
                                 readme=_LECTURER_README)


def _write_kit(out: Path, notebooks: list[Path], book: dict, root: Path, build_dir: Path, *,
               zip_name: str, readme: str) -> Path:
    """The wheel, README, requirements and constraints beside ``notebooks``, and the zip of
    them all under one folder named after the zip."""
    wheel = Path(build_dir) / book.get("html", "html") / "_downloads" / book["wheel"]
    shutil.copy(wheel, out / wheel.name)
    (out / "README.md").write_text(readme.format(wheel=wheel.name))
    (out / "requirements.txt").write_text(_REQUIREMENTS.format(wheel=wheel.name))
    shutil.copy(root / "constraints.txt", out / "constraints.txt")
    extras = [out / "README.md", out / "requirements.txt", out / "constraints.txt",
              out / wheel.name]
    zpath = out / zip_name
    folder = zip_name.removesuffix(".zip")
    with zipfile.ZipFile(zpath, "w", zipfile.ZIP_DEFLATED) as z:
        for p in [*notebooks, *extras]:
            z.write(p, f"{folder}/{p.name}")
    return zpath


_REQUIREMENTS = """\
# fotools (distribution "fotools-isodamped") with its explorers, from the wheel in this
# folder, and JupyterLab to run the notebooks; constraints.txt pins the versions the
# book was built with
-c constraints.txt
./{wheel}[widgets]
jupyterlab
"""

_SET_UP = """\
## Setting up (once)

You need Python 3.11 or newer. In a terminal, in this folder:

macOS and Linux:

    python3 -m venv .venv
    . .venv/bin/activate
    pip install -r requirements.txt
    jupyter lab

Windows (PowerShell or the Command Prompt):

    py -m venv .venv
    .venv\\Scripts\\activate
    pip install -r requirements.txt
    jupyter lab

`pip install -r requirements.txt` installs the course library `fotools` from the wheel
in this folder ({wheel}), its dependencies and JupyterLab, at the versions the book
was built with. Next time, activate the environment again (the second line) and run
`jupyter lab`. Each notebook's first cell checks that this very build of `fotools` is
installed and installs it from the notebook itself if not, so a notebook also runs on
its own, in Colab or in any other Jupyter.
"""

_README = """\
# fotools: student notebooks

One notebook per chapter of the book "Iso-damped PID loops with fractional-order
phase shapers", with every number of the text filled in. The exercises are in the
notebooks; each is followed by an answer cell:

    answer = None  # your answer here
    fo.paper.exercises.check("ex-carlson-1", answer)

Replace `None` with your answer (a number, an array, a `control.TransferFunction`
or a sympy expression, as the comment says) and run the cell: `check` tells you
whether it matches the worked solution and, if not, what to look at. While an
answer is still `None` the cell shows `NotAnsweredError: not answered yet`; that
is expected. The label in the call names the exercise: `ex-dc-3` is Exercise 3 of
the DC-motor chapter.

""" + _SET_UP + """
In JupyterLab, "Run All" stops at the first empty answer cell; use "Run Selected Cell
and All Below" to carry on past it.
"""

_LECTURER_README = """\
# fotools: the lecturer's notebooks

One notebook per chapter of the book "Iso-damped PID loops with fractional-order
phase shapers", and the notes for the lecturer (`lecturer.ipynb`), with every
number filled in and every exercise's worked solution shown under it. The student
kit (`fotools-student.zip`, on the same site) holds the same notebooks without the
solutions, with an answer cell after each exercise that `fo.paper.exercises.check` marks.

""" + _SET_UP


def main() -> int:
    parser = argparse.ArgumentParser(description="Write the student notebooks and zip.")
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args()
    notebooks, zpath = build(args.out)
    for p in notebooks:
        print(f"wrote {p}")
    print(f"student edition: {zpath}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
