"""Write the student edition of the book: ``make student``.

For every chapter in ``_toc.yml`` that is a notebook (except the lecturer's
notes), this writes ``_build/student/<chapter>.ipynb`` (via jupytext) with

* every sphinx-exercise solution block removed: its text, its code cells and
  so their outputs (the notebooks are written unexecuted, with no outputs);
* each exercise kept, as plain Markdown headed "Exercise <label>", and
  followed by an answer cell::

      answer = None  # your answer here: <what, as which type>
      fo.exercises.check("ex-carlson-1", answer)

and a zip, ``_build/student/fotools-student.zip``, that a lecturer can hand
out: the notebooks, a README, ``requirements.txt`` (with its
``constraints.txt``) and the ``fotools`` package
itself (so that ``import fotools`` works next to the notebooks).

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
import re
import shutil
import sys
import zipfile
from pathlib import Path

import jupytext
import nbformat
import yaml

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "_build" / "student"
ZIP_NAME = "fotools-student.zip"
EXCLUDE = {"book/lecturer"}  # never hand the lecturer's notes out
ANSWER_TAG = "raises-exception"

_FENCE = r"(?P<fence>`{3,}|:{3,})"
_SOL_START = re.compile(_FENCE + r"\{solution-start\}\s*(?P<label>\S+)?")
_SOL_END = re.compile(_FENCE + r"\{solution-end\}")
_SOL_PLAIN = re.compile(_FENCE + r"\{solution\}\s*(?P<label>\S+)?")
_EX_START = re.compile(_FENCE + r"\{exercise-start\}")
_EX_END = re.compile(_FENCE + r"\{exercise-end\}")
_EX_PLAIN = re.compile(_FENCE + r"\{exercise\}")
_LABEL = re.compile(r"^:label:\s*(\S+)")
_OPTION = re.compile(r"^:[\w-]+:")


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


def student_notebook(md: Path) -> nbformat.NotebookNode:
    """The student version of one chapter (see the module docstring)."""
    from fotools import exercises

    nb = jupytext.read(md)
    out = nbformat.v4.new_notebook(metadata={k: v for k, v in nb.metadata.items()
                                             if k != "jupytext"})
    state = {"mode": "text", "fence": None, "label": None, "ex_fence": None}
    pending: list[str] = []
    has_fo = any(c.cell_type == "code" and "import fotools as fo" in c.source for c in nb.cells)

    def flush():
        text = "\n".join(pending).strip("\n")
        pending.clear()
        if text.strip():
            out.cells.append(nbformat.v4.new_markdown_cell(text))

    def answer_cell(label):
        flush()
        if label in exercises.labels():
            ex = exercises.exercise(label)
            src = (("import fotools as fo\n" if not has_fo else "")
                   + f"answer = None  # your answer here: {ex.what}, as {ex.expected_type}\n"
                   f'fo.exercises.check("{label}", answer)')
            out.cells.append(nbformat.v4.new_code_cell(src, metadata={"tags": [ANSWER_TAG]}))
        else:
            out.cells.append(nbformat.v4.new_markdown_cell(
                f"*Exercise {label} has no automatic check: work in the cell below and "
                "compare with the book's solution.*"))
            out.cells.append(nbformat.v4.new_code_cell("# your work here"))

    for cell in nb.cells:
        if cell.cell_type == "code":
            if state["mode"] == "text":
                flush()
                out.cells.append(nbformat.v4.new_code_cell(cell.source,
                                                           metadata=dict(cell.metadata)))
            continue
        lines = cell.source.splitlines()
        i = 0
        while i < len(lines):
            line = lines[i]
            mode = state["mode"]
            if mode == "text":
                m_gated, m_plain = _SOL_START.match(line), _SOL_PLAIN.match(line)
                if m_gated or m_plain:
                    m = m_gated or m_plain
                    state.update(mode="solution", label=m.group("label"),
                                 fence="gated" if m_gated else m.group("fence"))
                elif _EX_START.match(line) or _EX_PLAIN.match(line):
                    fence = _fence_of(line)
                    label, j = _read_options(lines, i + 1)
                    pending.append(f"**Exercise {label}**" if label else "**Exercise**")
                    pending.append("")
                    if _EX_PLAIN.match(line):  # body inside the fence: keep it, drop the fence
                        state["ex_fence"] = fence
                    elif j < len(lines) and lines[j].strip() == fence:
                        j += 1  # the closing fence of the gated start directive
                    i = j
                    continue
                elif _EX_END.match(line):
                    j = i + 1
                    if j < len(lines) and lines[j].strip() == _fence_of(line):
                        j += 1
                    i = j
                    continue
                elif state["ex_fence"] and line.strip() == state["ex_fence"]:
                    state["ex_fence"] = None
                else:
                    pending.append(line)
            elif mode == "solution":
                if state["fence"] == "gated" and _SOL_END.match(line):
                    state["mode"] = "closing"
                    state["closing_fence"] = _fence_of(line)
                elif state["fence"] != "gated" and line.strip() == state["fence"]:
                    state["mode"] = "text"
                    answer_cell(state["label"])
            elif mode == "closing":
                state["mode"] = "text"
                answer_cell(state["label"])
                if line.strip() != state["closing_fence"]:
                    continue  # not a fence: handle this line as text
            i += 1
    if state["mode"] == "closing":
        state["mode"] = "text"
        answer_cell(state["label"])
    flush()
    return out


def build(out: Path = OUT, root: Path = ROOT) -> tuple[list[Path], Path]:
    """Write the student notebooks and the zip into ``out``; return (notebooks, zip)."""
    out.mkdir(parents=True, exist_ok=True)
    notebooks = []
    for md in student_chapters(root):
        path = out / f"{md.stem}.ipynb"
        nbformat.write(student_notebook(md), path)
        notebooks.append(path)
    readme = out / "README.md"
    readme.write_text(_README)
    pins = [out / name for name in ("requirements.txt", "constraints.txt")]
    for p in pins:  # requirements.txt reads its transitive pins from constraints.txt
        shutil.copy(root / p.name, p)
    zpath = out / ZIP_NAME
    with zipfile.ZipFile(zpath, "w", zipfile.ZIP_DEFLATED) as z:
        for p in [*notebooks, readme, *pins]:
            z.write(p, f"fotools-student/{p.name}")
        pkg = root / "src" / "fotools"
        for p in sorted(pkg.rglob("*")):
            if p.is_file() and "__pycache__" not in p.parts and p.suffix != ".pyc":
                z.write(p, f"fotools-student/fotools/{p.relative_to(pkg).as_posix()}")
    return notebooks, zpath


def _fence_of(line: str) -> str:
    return re.match(_FENCE, line).group("fence")


def _read_options(lines: list[str], j: int) -> tuple[str | None, int]:
    """Skip directive option lines from ``j``; return (the :label: value, next index)."""
    label = None
    while j < len(lines) and _OPTION.match(lines[j]):
        m = _LABEL.match(lines[j])
        if m:
            label = m.group(1)
        j += 1
    return label, j


_README = """\
# fotools: student notebooks

One notebook per chapter of the book "Iso-damped PID loops with fractional-order
phase shapers". The exercises are in the notebooks; each is followed by an answer
cell:

    answer = None  # your answer here
    fo.exercises.check("ex-carlson-1", answer)

Replace `None` with your answer (a number, an array, a `control.TransferFunction`
or a sympy expression, as the comment says) and run the cell: `check` tells you
whether it matches the worked solution and, if not, what to look at. While an
answer is still `None` the cell shows `NotAnsweredError: not answered yet`; that
is expected.

## Running the notebooks

    python3.11 -m venv .venv && . .venv/bin/activate
    pip install -r requirements.txt
    jupyter lab

The folder `fotools/` next to the notebooks is the course library; the notebooks
import it from here. In JupyterLab, "Run All" stops at the first empty answer
cell; use "Run Selected Cell and All Below" to carry on past it.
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
