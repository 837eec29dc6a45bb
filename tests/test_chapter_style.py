"""The chapters' house style, read from the sources (book/*.md) without building.

* Every number a chapter glues goes through :func:`fotools.paper.book.glue` (no myst-nb
  import, no ``display=`` plumbing), so a downloaded notebook runs without myst-nb.
* One syntax for code-cell options: ``:tags: [...]`` when a cell has only tags, else
  one ``---`` YAML block.
* A cell that glues numbers does not end by displaying them again (a dict, tuple or
  list of them, or a variable it just glued).
* Captions carry no hand-typed degrees, percentages or decibels: those are computed
  and glued like the prose's numbers.
* No paragraph is a wall of glued numbers: at most ``MAX_ROLES_PER_PARAGRAPH`` roles.
* Code that teaches: across the book at most ``MAX_GLUE_SHARE`` of the code lines a
  reader sees are ``glue(...)`` calls; the glue lives in cells hidden from the page
  (``remove-input``), which the downloaded notebook keeps, collapsed.
* The index's map of the book lists every chapter of the table of contents.
"""

from __future__ import annotations

import ast
import re
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
CHAPTERS = sorted((ROOT / "book").glob("*.md"))
MAX_ROLES_PER_PARAGRAPH = 3
MAX_GLUE_SHARE = 0.05
#: tags that keep a cell's code off the page (hide-*: folded behind a button)
HIDDEN_INPUT = {"remove-input", "remove-cell", "hide-input", "hide-cell"}

_ROLE = re.compile(r"\{[\w:.+-]+\}`[^`]*`")
_GLUE_ROLE = re.compile(r"\{glue(?::\w*)?\}`[^`]*`")
_MATH = re.compile(r"\$[^$]*\$")


@dataclass
class CodeCell:
    line: int            # 1-based line of the ```{code-cell} fence
    header: list[str]    # the option lines between the fence and the code
    code: str


def code_cells(text: str) -> list[CodeCell]:
    """The code cells of a MyST notebook: their option lines and their code."""
    lines, cells, i = text.split("\n"), [], 0
    while i < len(lines):
        if lines[i].startswith("```{code-cell}"):
            start, j = i, i + 1
            if j < len(lines) and lines[j] == "---":
                j = lines.index("---", j + 1) + 1
            else:
                while j < len(lines) and lines[j].startswith(":"):
                    j += 1
            end = j
            while not lines[end].startswith("```"):
                end += 1
            cells.append(CodeCell(start + 1, lines[start + 1:j], "\n".join(lines[j:end])))
            i = end
        i += 1
    return cells


def markdown_paragraphs(text: str) -> list[tuple[int, str]]:
    """(first line, text) of every Markdown paragraph outside code cells and front matter."""
    out, para, start, in_code = [], [], 0, False
    lines = text.split("\n")
    if lines and lines[0] == "---":
        lines = [""] * (lines.index("---", 1) + 1) + lines[lines.index("---", 1) + 1:]
    for n, line in enumerate(lines, 1):
        if line.startswith("```{code-cell}"):
            in_code = True
        elif in_code and line.startswith("```"):
            in_code = False
            continue
        if in_code or not line.strip():
            if para:
                out.append((start, " ".join(para)))
            para = []
            continue
        if not para:
            start = n
        para.append(line)
    if para:
        out.append((start, " ".join(para)))
    return out


def _options(cell: CodeCell) -> dict:
    if not cell.header:
        return {}
    if cell.header[0] == "---":
        return yaml.safe_load("\n".join(cell.header[1:-1])) or {}
    return yaml.safe_load("\n".join(h[1:] for h in cell.header)) or {}


def _glue_calls(tree) -> list[ast.Call]:
    return [n for n in ast.walk(tree) if isinstance(n, ast.Call)
            and isinstance(n.func, ast.Name) and n.func.id == "glue"]


@pytest.fixture(scope="module", params=[p.name for p in CHAPTERS])
def chapter(request):
    path = ROOT / "book" / request.param
    return path.name, path.read_text()


def test_glue_goes_through_the_one_helper(chapter):
    name, text = chapter
    cells = code_cells(text)
    assert "myst_nb" not in "\n".join(c.code for c in cells), \
        f"{name}: import glue from fotools.paper.book, not myst_nb"
    calls = [call for c in cells for call in _glue_calls(ast.parse(c.code))]
    if calls:
        assert any("from fotools.paper.book import glue" in c.code for c in cells), name
    for call in calls:
        assert not call.keywords and len(call.args) == 2, \
            f"{name}: glue(key, value) takes no options, got {ast.unparse(call)[:80]}"


def test_one_syntax_for_cell_options(chapter):
    name, text = chapter
    for cell in code_cells(text):
        if not cell.header:
            continue
        options = _options(cell)
        where = f"{name}:{cell.line}"
        if cell.header[0] == "---":
            assert set(options) - {"tags"}, f"{where}: only tags, so use `:tags: [...]`"
        else:
            assert len(cell.header) == 1 and set(options) == {"tags"}, \
                f"{where}: options other than tags go in one `---` YAML block"


_DISPLAYS = (ast.Dict, ast.DictComp, ast.Tuple, ast.List, ast.ListComp, ast.Set, ast.SetComp)


def redisplay(code: str) -> str | None:
    """The last expression of a cell that glues, if it shows numbers again: a dict, tuple,
    list or set display, a ``dict(...)`` or ``print(...)`` call, or a variable the cell
    built as one of those and glued from. A table, a figure or an object stays."""
    tree = ast.parse(code)
    calls = _glue_calls(tree)
    if not calls or not tree.body or not isinstance(tree.body[-1], ast.Expr):
        return None
    last = tree.body[-1].value
    glued = {n.id for call in calls for n in ast.walk(call.args[-1]) if isinstance(n, ast.Name)}
    built = {t.id for n in ast.walk(tree) if isinstance(n, ast.Assign)
             and isinstance(n.value, _DISPLAYS) for t in n.targets if isinstance(t, ast.Name)}
    if isinstance(last, _DISPLAYS) \
            or (isinstance(last, ast.Call) and isinstance(last.func, ast.Name)
                and last.func.id in ("dict", "print")) \
            or (isinstance(last, ast.Name) and last.id in glued & built):
        return ast.unparse(last)
    return None


def test_no_cell_redisplays_what_it_glued(chapter):
    name, text = chapter
    for cell in code_cells(text):
        shown = redisplay(cell.code)
        assert shown is None, f"{name}:{cell.line}: the cell glues, then displays {shown[:60]!r}"


_TYPED_MEASURE = re.compile(r"\d\s*(?:°|%|dB\b|degrees?\b|per\s?cent)")


def test_caption_measures_are_glued(chapter):
    name, text = chapter
    for cell in code_cells(text):
        caption = _options(cell).get("mystnb", {}).get("figure", {}).get("caption", "")
        bare = _MATH.sub("", _ROLE.sub("", caption))
        typed = _TYPED_MEASURE.findall(bare)
        assert not typed, f"{name}:{cell.line}: the caption types {typed}; glue them"


def test_paragraphs_are_not_walls_of_numbers(chapter):
    name, text = chapter
    ceiling = MAX_ROLES_PER_PARAGRAPH
    densest = max((len(_GLUE_ROLE.findall(p)), line) for line, p in markdown_paragraphs(text))
    assert densest[0] <= ceiling, \
        f"{name}:{densest[1]}: {densest[0]} glued numbers in one paragraph (at most " \
        f"{ceiling}); keep those that carry a claim, or make a table"


def test_the_parsers_see_what_they_check():
    """The checks above would pass vacuously on a parser that finds nothing."""
    text = ("---\njupytext: x\n---\n\nA {glue:text}`a:.1f` and\n{glue:text}`b`.\n\n"
            "```{code-cell} ipython3\n---\ntags: [hide-input]\nmystnb:\n  figure:\n"
            "    caption: At ±5°.\n---\nglue('a', x)\n{'a': x}\n```\n\n"
            "```{code-cell} ipython3\n:tags: [remove-cell]\ny = 1\n```\n")
    cells = code_cells(text)
    assert [c.line for c in cells] == [8, 19]
    assert _options(cells[0])["mystnb"]["figure"]["caption"] == "At ±5°."
    assert _options(cells[1]) == {"tags": ["remove-cell"]}
    assert cells[1].code == "y = 1"
    assert markdown_paragraphs(text) == [(5, "A {glue:text}`a:.1f` and {glue:text}`b`.")]
    assert _TYPED_MEASURE.findall("At ±5°.") == ["5°"]
    assert redisplay(cells[0].code) == "{'a': x}"
    assert redisplay("e = {}\ne[1] = 2.0\nglue('e1', e[1])\ne") == "e"
    assert redisplay("glue('n', len(t))\nt") is None  # a table the reader needs
    assert redisplay("print(x)") is None                # glues nothing


def visible_code(cell: CodeCell) -> bool:
    """Whether the page shows a cell's code (no ``remove-input``, ``hide-input``, ...)."""
    return not HIDDEN_INPUT & set(_options(cell).get("tags") or [])


def code_and_glue_lines(code: str) -> tuple[int, int]:
    """(code lines, of which lines of ``glue(...)`` calls): blank and comment lines out."""
    lines = [ln for ln in code.split("\n") if ln.strip() and not ln.strip().startswith("#")]
    spans = {n for call in _glue_calls(ast.parse(code))
             for n in range(call.lineno, call.end_lineno + 1)}
    glue = sum(1 for n in spans if code.split("\n")[n - 1].strip()
               and not code.split("\n")[n - 1].strip().startswith("#"))
    return len(lines), glue


def test_the_code_a_reader_sees_teaches():
    """Across the book at most MAX_GLUE_SHARE of the visible code lines glue (issue 30:
    272 of 975 lines did); a cell that only hands numbers to the prose is hidden."""
    seen = glue = 0
    worst = []
    for path in CHAPTERS:
        counts = [code_and_glue_lines(c.code) for c in code_cells(path.read_text())
                  if visible_code(c)]
        lines, glued = sum(n for n, _ in counts), sum(g for _, g in counts)
        seen, glue = seen + lines, glue + glued
        if glued:
            worst.append(f"{path.name}: {glued} of {lines}")
    assert seen > 500, f"only {seen} visible code lines: the parser lost the chapters"
    assert glue <= MAX_GLUE_SHARE * seen, \
        f"{glue} of {seen} visible code lines are glue calls ({', '.join(worst)}); " \
        "move them into a `:tags: [remove-input]` cell"


def test_the_map_of_the_book_lists_every_chapter():
    """index.md's "Map of the book" table names every page of _toc.yml (issue 30: it left
    out the approximation and alternatives chapters)."""
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    pages = [c["file"].removeprefix("book/") for part in toc["parts"] for c in part["chapters"]]
    index = (ROOT / "book" / "index.md").read_text()
    section = index.split("## Map of the book", 1)[1].split("\n## ", 1)[0]
    rows = [ln for ln in section.splitlines() if ln.startswith("| {doc}")]
    mapped = [re.match(r"\| \{doc\}`([^`<]+)`", ln).group(1) for ln in rows]
    assert len(pages) >= 10 and mapped, "the table of contents or the map was not found"
    assert sorted(set(pages) - set(mapped)) == [], f"the map leaves out {set(pages) - set(mapped)}"
    assert mapped == [p for p in pages if p in mapped], "the map is not in reading order"


def test_the_line_counts_see_what_they_check():
    """The glue share above would pass vacuously if nothing counted as visible or as glue."""
    text = ("```{code-cell} ipython3\nx = 1  # a value\n# a comment\n\nglue('a',\n     x)\n```\n\n"
            "```{code-cell} ipython3\n:tags: [remove-input]\nglue('b', 2)\n```\n\n"
            "```{code-cell} ipython3\n---\ntags: [hide-input]\nmystnb:\n  figure:\n"
            "    name: f\n---\nglue('c', 3)\n```\n")
    cells = code_cells(text)
    assert [visible_code(c) for c in cells] == [True, False, False]
    assert code_and_glue_lines(cells[0].code) == (3, 2)


#: the chapters written as lessons (issue 30): the rest (the API, the bibliography, the
#: preface and the lecturer's notes) are reference pages, not lessons
LESSONS = ("fractional", "carlson", "shaping", "routh", "dc_motor", "dead_time", "explorers",
           "single_stage", "comparison", "approximation", "alternatives", "ledger")
MAX_NUMBERS_PER_PARAGRAPH = 3


@pytest.mark.parametrize("name", LESSONS)
def test_a_chapter_is_a_lesson(name):
    """It opens with the question it answers and what the reader will be able to do, ends
    with what was learned before its exercises, and no paragraph carries more than
    MAX_NUMBERS_PER_PARAGRAPH computed numbers (a table carries the rest)."""
    text = (ROOT / "book" / f"{name}.md").read_text()
    overview = text.split("## Overview", 1)[1].split("\n## ", 1)[0]
    assert "**The question.**" in overview, f"{name}: the overview does not ask its question"
    assert "**What you will be able to do.**" in overview, \
        f"{name}: the overview does not say what the reader will be able to do"
    headings = re.findall(r"^## (.+)$", text, re.M)
    if "Exercises" in headings:
        before = headings[:headings.index("Exercises")]
        assert before and before[-1] in ("Summary", "Conclusion"), \
            f"{name}: the last section before the exercises is {before[-1]!r}, not a summary"
    densest = max((len(_GLUE_ROLE.findall(p)), line) for line, p in markdown_paragraphs(text))
    assert densest[0] <= MAX_NUMBERS_PER_PARAGRAPH, \
        f"{name}.md:{densest[1]}: {densest[0]} computed numbers in one paragraph; make a table"
