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
      fo.exercises.check("ex-carlson-1", answer)

and a zip, ``_build/student/fotools-student.zip``, that a lecturer can hand
out: the notebooks, a README, the fotools wheel and a ``requirements.txt``
(with ``constraints.txt``) that installs it with JupyterLab: the README's one
install step is ``pip install -r requirements.txt``.

Design of the empty answers: ``fotools.exercises.check`` raises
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
ZIP_NAME = "fotools-student.zip"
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


def book_data(build_dir: Path = BUILD) -> dict:
    """What the book build saved for the notebook converter (``<build>/notebooks/book.json``)."""
    path = Path(build_dir) / "notebooks" / "book.json"
    if not path.exists():
        raise FileNotFoundError(f"{path} is missing: the student edition is made from the "
                                "executed book, so build it first (make book)")
    return json.loads(path.read_text())


def _answer_cells(label: str | None, *, has_fo: bool) -> list:
    from fotools import exercises

    if label in exercises.labels():
        ex = exercises.exercise(label)
        src = (("import fotools as fo\n" if not has_fo else "")
               + f"answer = None  # your answer here: {ex.what}, as {ex.expected_type}\n"
               f'fo.exercises.check("{label}", answer)')
        return [nbformat.v4.new_code_cell(src, metadata={"tags": [ANSWER_TAG]})]
    return [nbformat.v4.new_markdown_cell(
                f"*Exercise {label} has no automatic check: work in the cell below and "
                "compare with the book's solution.*"),
            nbformat.v4.new_code_cell("# your work here")]


def student_notebook(docname: str, book: dict, build_dir: Path = BUILD) -> nbformat.NotebookNode:
    """The student version of one chapter: the book's converter (tools/notebooks.py) on
    the executed chapter, without solutions and without outputs (module docstring)."""
    conv = _converter()
    path = Path(build_dir) / book["executed"][docname]
    nb = nbformat.read(path, as_version=4)
    glue_path = path.with_suffix(".glue.json")
    glue = {k: v.get("data", v) for k, v in json.loads(glue_path.read_text()).items()} \
        if glue_path.exists() else None
    has_fo = any(c.cell_type == "code" and "import fotools as fo" in c.source for c in nb.cells)
    site_url = book.get("site_url")
    return conv.convert(nb, links=conv.links_for(book, docname, site_url),
                        install=conv.install_for(book, site_url), glue=glue,
                        solutions=False, keep_outputs=False,
                        answer_cells=lambda label: _answer_cells(label, has_fo=has_fo))


def build(out: Path = OUT, root: Path = ROOT, build_dir: Path = BUILD) -> tuple[list[Path], Path]:
    """Write the student notebooks and the zip into ``out``; return (notebooks, zip)."""
    book = book_data(build_dir)
    out.mkdir(parents=True, exist_ok=True)
    notebooks = []
    for md in student_chapters(root):
        docname = md.relative_to(root).with_suffix("").as_posix()
        path = out / f"{md.stem}.ipynb"
        nbformat.write(student_notebook(docname, book, build_dir), path)
        notebooks.append(path)
    wheel = Path(build_dir) / book.get("html", "html") / "_downloads" / book["wheel"]
    shutil.copy(wheel, out / wheel.name)
    readme = out / "README.md"
    readme.write_text(_README.format(wheel=wheel.name))
    (out / "requirements.txt").write_text(_REQUIREMENTS.format(wheel=wheel.name))
    shutil.copy(root / "constraints.txt", out / "constraints.txt")
    extras = [readme, out / "requirements.txt", out / "constraints.txt", out / wheel.name]
    zpath = out / ZIP_NAME
    with zipfile.ZipFile(zpath, "w", zipfile.ZIP_DEFLATED) as z:
        for p in [*notebooks, *extras]:
            z.write(p, f"fotools-student/{p.name}")
    return notebooks, zpath


_REQUIREMENTS = """\
# fotools (distribution "fotools-isodamped") with its explorers, from the wheel in this
# folder, and JupyterLab to run the notebooks; constraints.txt pins the versions the
# book was built with
-c constraints.txt
./{wheel}[widgets]
jupyterlab
"""

_README = """\
# fotools: student notebooks

One notebook per chapter of the book "Iso-damped PID loops with fractional-order
phase shapers", with every number of the text filled in. The exercises are in the
notebooks; each is followed by an answer cell:

    answer = None  # your answer here
    fo.exercises.check("ex-carlson-1", answer)

Replace `None` with your answer (a number, an array, a `control.TransferFunction`
or a sympy expression, as the comment says) and run the cell: `check` tells you
whether it matches the worked solution and, if not, what to look at. While an
answer is still `None` the cell shows `NotAnsweredError: not answered yet`; that
is expected.

## Running the notebooks

In this folder, with Python 3.11 or newer:

    python3 -m venv .venv && . .venv/bin/activate
    pip install -r requirements.txt
    jupyter lab

`requirements.txt` installs the course library `fotools` from the wheel in this
folder ({wheel}) and JupyterLab. In JupyterLab, "Run All" stops at the first empty
answer cell; use "Run Selected Cell and All Below" to carry on past it.
"""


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
